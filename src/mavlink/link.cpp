#include "tgboa/mavlink/link.hpp"
