#pragma once
// Arbitrary tty rates through termios2 (BOTHER). Kept in its own translation unit because the
// kernel's <asm/termbits.h> cannot be included together with <termios.h>.
namespace ik6r::dxl::detail {

// Sets input and output speed of an open tty to `baud`; false with errno set on failure.
bool setCustomBaud(int fd, int baud) noexcept;

}  // namespace ik6r::dxl::detail
