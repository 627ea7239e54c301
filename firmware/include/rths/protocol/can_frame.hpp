#pragma once
// The protocol speaks the HAL's frame type (hal/include/rths/hal/can_frame.hpp): one definition.

#include "rths/hal/can_frame.hpp"

namespace rths::protocol {

using hal::CanFrame;
using hal::is_valid_length;
using hal::kClassicMaxLen;
using hal::kFdMaxLen;
using hal::kMaxStandardId;

}  // namespace rths::protocol
