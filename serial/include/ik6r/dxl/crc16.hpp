#pragma once
// CRC-16 of Dynamixel Protocol 2.0 (CRC-16/BUYPASS: polynomial 0x8005, init 0, MSB first,
// no final XOR). It covers the stuffed frame from the first header byte to the last parameter.
#include <cstddef>
#include <cstdint>

namespace ik6r::dxl {

std::uint16_t crc16(const std::uint8_t* data, std::size_t size, std::uint16_t crc = 0) noexcept;

}  // namespace ik6r::dxl
