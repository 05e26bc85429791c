#pragma once
// A deterministic cost clock for QEMU: timer 1 of the MPS2 board's CMSDK dual timer, free
// running at the board's 25 MHz, read while QEMU runs with `-icount shift=0` (every guest
// instruction advances virtual time by exactly 1 ns). Each tick is then a fixed number of
// retired instructions (40), independent of the host machine and its load.
//
// This counts instructions, not cycles: QEMU models no pipeline, caches, dual issue or
// wait states. (Nor does it model the DWT cycle counter: DWT_CTRL and CYCCNT read as zero;
// on a real STM32F746 DWT->CYCCNT is the clock to use.)
#include <cstdint>

namespace ik6r::firmware {

class InstructionClock {
 public:
  // Starts the timer and measures instructions per tick with a loop of known length.
  static void start() noexcept;
  static std::uint32_t ticks() noexcept;  // elapsed ticks since start(), wraps after 2^32
  static double instructionsPerTick() noexcept { return instructions_per_tick_; }
  static double instructions(std::uint32_t tick_count) noexcept { return tick_count * instructions_per_tick_; }
  // Instruction count of the calibration loop and the ticks it took (for the log).
  static std::uint32_t calibrationInstructions() noexcept { return calibration_instructions_; }
  static std::uint32_t calibrationTicks() noexcept { return calibration_ticks_; }

 private:
  static double instructions_per_tick_;
  static std::uint32_t calibration_instructions_;
  static std::uint32_t calibration_ticks_;
};

}  // namespace ik6r::firmware
