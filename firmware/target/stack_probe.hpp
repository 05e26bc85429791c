#pragma once
// Stack high-water mark of one call: the free stack below the caller is painted with a
// pattern, the call runs, and the lowest word that no longer holds the pattern marks how deep
// it went. The figure includes the small frame of `call` itself.
#include <cstddef>

namespace ik6r::firmware {

std::size_t stackBytesUsed(void (*call)(void* context), void* context) noexcept;

template <class F>
std::size_t stackBytesUsed(F& f) noexcept {
  return stackBytesUsed([](void* c) { (*static_cast<F*>(c))(); }, &f);
}

}  // namespace ik6r::firmware
