#include "shared.hpp"

#include <random>

namespace ik6r::server {

std::string randomHex(std::size_t bytes) {
  std::random_device rd;
  std::string out;
  static const char* const digits = "0123456789abcdef";
  for (std::size_t i = 0; i < bytes; ++i) {
    const auto b = static_cast<unsigned>(rd() & 0xffu);
    out.push_back(digits[b >> 4]);
    out.push_back(digits[b & 15u]);
  }
  return out;
}

ConnectionSlot::~ConnectionSlot() {
  if (shared_ != nullptr) shared_->release(address_, reserved_);
}

void Shared::broadcastControl() {
  for (auto& s : liveSessions()) s->postControl(std::make_shared<const std::string>(toWire(controlMessage(s->id()))));
}

}  // namespace ik6r::server
