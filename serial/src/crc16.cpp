#include "ik6r/dxl/crc16.hpp"

#include <array>

namespace ik6r::dxl {
namespace {

constexpr std::array<std::uint16_t, 256> makeTable() noexcept {
  std::array<std::uint16_t, 256> table{};
  for (unsigned i = 0; i < 256; ++i) {
    unsigned crc = i << 8;
    for (int bit = 0; bit < 8; ++bit) crc = (crc & 0x8000u) ? ((crc << 1) ^ 0x8005u) : (crc << 1);
    table[i] = static_cast<std::uint16_t>(crc & 0xFFFFu);
  }
  return table;
}

constexpr std::array<std::uint16_t, 256> kTable = makeTable();

}  // namespace

std::uint16_t crc16(const std::uint8_t* data, std::size_t size, std::uint16_t crc) noexcept {
  for (std::size_t k = 0; k < size; ++k) {
    const unsigned index = ((crc >> 8) ^ data[k]) & 0xFFu;
    crc = static_cast<std::uint16_t>(((unsigned(crc) << 8) ^ kTable[index]) & 0xFFFFu);
  }
  return crc;
}

}  // namespace ik6r::dxl
