#include "tgboa/mavlink/messages.hpp"
