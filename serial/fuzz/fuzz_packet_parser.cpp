// libFuzzer entry for the packet parser: arbitrary bytes in arbitrary chunks must never crash,
// hang or grow the buffer past its bound, and every packet it returns must re-encode to a
// frame that decodes to the same packet.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "ik6r/dxl/packet.hpp"
#include "ik6r/dxl/packet_parser.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ik6r::dxl;
  PacketParser parser;
  std::size_t offset = 0;
  while (offset < size) {
    // The first byte of each chunk picks the chunk length, so split frames get exercised.
    const std::size_t chunk = 1 + (data[offset] % 64);
    const std::size_t n = chunk < size - offset ? chunk : size - offset;
    parser.feed(data + offset, n);
    offset += n;
    if (parser.buffered() > PacketParser::kCapacity) std::abort();
    Packet packet;
    for (int guard = 0; guard < 100000; ++guard) {
      const ParseResult r = parser.next(packet);
      if (r == ParseResult::need_more) break;
      if (r != ParseResult::packet) continue;
      std::vector<std::uint8_t> frame;
      if (encode(packet, frame) != EncodeStatus::ok) std::abort();
      Packet again;
      if (decodeFrame(frame, again) != ParseResult::packet || !(again == packet)) std::abort();
    }
  }
  return 0;
}
