#include "tgboa/mavlink/codec.hpp"
