#pragma once
// The serial layer's result shape is the arm port's (backend/motion/include/ik6r/motion/
// port_status.hpp, which documents it and says how it differs from the protocol's own codes):
// what the driver returns through the port and what its own parts return are one type.
#include "ik6r/motion/port_status.hpp"

namespace ik6r::dxl {

using motion::PortCode;
using motion::PortStatus;

}  // namespace ik6r::dxl
