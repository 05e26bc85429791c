#include "stack_probe.hpp"

#include <cstdint>

extern "C" std::uint32_t __stack_limit__[];

namespace ik6r::firmware {
namespace {
constexpr std::uint32_t kPaint = 0xC5A3E11Fu;
}

__attribute__((noinline)) std::size_t stackBytesUsed(void (*call)(void* context), void* context) noexcept {
  std::uint32_t* sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  // A volatile store per word: the compiler must not turn this into a memset call, whose own
  // frame would sit in the region being painted.
  for (volatile std::uint32_t* w = __stack_limit__; w < sp; ++w) *w = kPaint;
  call(context);
  const std::uint32_t* lowest = __stack_limit__;
  while (lowest < sp && *lowest == kPaint) ++lowest;
  return static_cast<std::size_t>(reinterpret_cast<std::uintptr_t>(sp) - reinterpret_cast<std::uintptr_t>(lowest));
}

}  // namespace ik6r::firmware
