#pragma once
// ARM semihosting (the debugger/emulator services behind `bkpt 0xAB`): console output,
// the command line QEMU was given, and the exit status. QEMU must run with
// -semihosting-config enable=on,target=native.
#include <cstddef>

namespace ik6r::firmware {

void semihostWrite(const char* text) noexcept;                 // NUL-terminated, to stdout
void semihostWrite(const char* data, std::size_t size) noexcept;

// Copies the command line (program name first, like argv joined by spaces) into buffer.
// Returns false if the host gives none or it does not fit.
bool semihostCommandLine(char* buffer, std::size_t size) noexcept;

// Ends the emulation; QEMU exits with `status` (SYS_EXIT_EXTENDED).
[[noreturn]] void semihostExit(int status) noexcept;

}  // namespace ik6r::firmware
