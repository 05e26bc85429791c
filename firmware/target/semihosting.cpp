#include "semihosting.hpp"

#include <cstdint>
#include <cstring>

namespace ik6r::firmware {
namespace {

enum Operation : std::uint32_t {
  kSysOpen = 0x01,
  kSysWrite = 0x05,
  kSysGetCmdline = 0x15,
  kSysExitExtended = 0x20,
};
constexpr std::uint32_t kOpenModeWrite = 4;  // "w": ":tt" opened this way is the host's stdout
constexpr std::uint32_t kApplicationExit = 0x20026;  // ADP_Stopped_ApplicationExit

std::uint32_t semihostCall(std::uint32_t operation, const void* argument) noexcept {
  register std::uint32_t r0 asm("r0") = operation;
  register const void* r1 asm("r1") = argument;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

// The console handle, opened on first use (-1: the host refused it).
std::uint32_t stdoutHandle() noexcept {
  static std::int64_t handle = -2;
  if (handle == -2) {
    static const char kConsole[] = ":tt";
    const std::uint32_t block[3] = {reinterpret_cast<std::uint32_t>(kConsole), kOpenModeWrite, sizeof kConsole - 1};
    handle = static_cast<std::int32_t>(semihostCall(kSysOpen, block));
  }
  return static_cast<std::uint32_t>(handle);
}

}  // namespace

void semihostWrite(const char* data, std::size_t size) noexcept {
  const std::uint32_t block[3] = {stdoutHandle(), reinterpret_cast<std::uint32_t>(data),
                                  static_cast<std::uint32_t>(size)};
  semihostCall(kSysWrite, block);
}

void semihostWrite(const char* text) noexcept { semihostWrite(text, std::strlen(text)); }

bool semihostCommandLine(char* buffer, std::size_t size) noexcept {
  if (size == 0) return false;
  std::uint32_t block[2] = {reinterpret_cast<std::uint32_t>(buffer), static_cast<std::uint32_t>(size)};
  if (semihostCall(kSysGetCmdline, block) != 0) return false;
  buffer[block[1] < size ? block[1] : size - 1] = '\0';
  return true;
}

void semihostExit(int status) noexcept {
  const std::uint32_t block[2] = {kApplicationExit, static_cast<std::uint32_t>(status)};
  semihostCall(kSysExitExtended, block);
  for (;;) asm volatile("wfi");
}

}  // namespace ik6r::firmware
