#include "instruction_clock.hpp"

namespace ik6r::firmware {
namespace {

// CMSDK APB dual timer, timer 1 (ARM DDI 0479, section 4.3).
constexpr std::uintptr_t kTimer1Load = 0x40002000;
constexpr std::uintptr_t kTimer1Value = 0x40002004;
constexpr std::uintptr_t kTimer1Control = 0x40002008;
constexpr std::uint32_t kControlEnable = 1u << 7;  // free-running mode (bit 6 clear), no interrupt
constexpr std::uint32_t kControl32Bit = 1u << 1;   // prescale /1 (bits 3:2 clear)

volatile std::uint32_t& reg(std::uintptr_t address) noexcept {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}

constexpr std::uint32_t kCalibrationIterations = 500000;

// Exactly 1 + 2 * iterations instructions: one mov, then a subs/bne pair per iteration.
__attribute__((noinline)) void knownLengthLoop() noexcept {
  asm volatile(
      "ldr r0, =%c0\n\t"
      "1: subs r0, r0, #1\n\t"
      "bne 1b\n\t" ::"i"(kCalibrationIterations)
      : "r0", "cc");
}

}  // namespace

double InstructionClock::instructions_per_tick_ = 0;
std::uint32_t InstructionClock::calibration_instructions_ = 0;
std::uint32_t InstructionClock::calibration_ticks_ = 0;

void InstructionClock::start() noexcept {
  reg(kTimer1Control) = 0;
  reg(kTimer1Load) = 0xFFFFFFFFu;
  reg(kTimer1Control) = kControlEnable | kControl32Bit;
  const std::uint32_t t0 = ticks();
  knownLengthLoop();
  const std::uint32_t t1 = ticks();
  calibration_instructions_ = 1 + 2 * kCalibrationIterations;
  calibration_ticks_ = t1 - t0;
  instructions_per_tick_ =
      calibration_ticks_ ? static_cast<double>(calibration_instructions_) / calibration_ticks_ : 0.0;
}

std::uint32_t InstructionClock::ticks() noexcept { return 0xFFFFFFFFu - reg(kTimer1Value); }

}  // namespace ik6r::firmware
