// Reset and exception entry for the Cortex-M7 of QEMU's mps2-an500: the vector table, the
// C/C++ run-time set-up (copy .data and .tdata, zero .tbss and .bss, register the TLS block,
// enable the FPU, run static constructors) and
// fault handlers that report over semihosting and end the run with a failure status, so a
// crash under ctest is a failed test and never a hang.
#include <cstdint>

#include "semihosting.hpp"

extern "C" {
extern std::uint32_t __data_start__[], __data_end__[], __data_load__[];
extern std::uint32_t __bss_start__[], __bss_end__[];
extern std::uint32_t __stack_top__[];
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
extern char __tls_base[];
void _set_tls(void* tls);  // picolibc: where the thread-local block (errno) lives
int firmware_main();  // the application; C++ forbids calling main() itself
[[noreturn]] void Reset_Handler();
}

namespace {

constexpr int kFaultExitStatus = 70;

volatile std::uint32_t& reg(std::uintptr_t address) { return *reinterpret_cast<volatile std::uint32_t*>(address); }

[[noreturn]] void reportFault(const char* what) noexcept {
  ik6r::firmware::semihostWrite("FAULT: ");
  ik6r::firmware::semihostWrite(what);
  ik6r::firmware::semihostWrite("\n");
  ik6r::firmware::semihostExit(kFaultExitStatus);
}

void nmiHandler() { reportFault("NMI"); }
void hardFaultHandler() { reportFault("HardFault"); }
void memManageHandler() { reportFault("MemManage"); }
void busFaultHandler() { reportFault("BusFault"); }
void usageFaultHandler() { reportFault("UsageFault"); }
void unexpectedHandler() { reportFault("unexpected exception"); }

using Handler = void (*)();
struct VectorTable {
  std::uint32_t* initial_stack;
  Handler handler[15];
};

}  // namespace

// Entries 1..15: reset, NMI, HardFault, MemManage, BusFault, UsageFault, 4 reserved, SVCall,
// DebugMonitor, reserved, PendSV, SysTick. No peripheral interrupt is enabled.
extern "C" __attribute__((section(".isr_vector"), used)) const VectorTable kVectorTable = {
    __stack_top__,
    {Reset_Handler, nmiHandler, hardFaultHandler, memManageHandler, busFaultHandler, usageFaultHandler, nullptr,
     nullptr, nullptr, nullptr, unexpectedHandler, unexpectedHandler, nullptr, unexpectedHandler, unexpectedHandler}};

extern "C" void Reset_Handler() {
  // No floating point before the FPU is on: only integer copies here.
  for (std::uint32_t *src = __data_load__, *dst = __data_start__; dst < __data_end__;) *dst++ = *src++;
  for (std::uint32_t* dst = __bss_start__; dst < __bss_end__;) *dst++ = 0;
  _set_tls(__tls_base);

  reg(0xE000ED88) |= 0xFu << 20;  // CPACR: full access to CP10/CP11 (the FPU)
  // Divide by zero traps instead of returning 0 silently; unaligned accesses stay allowed.
  reg(0xE000ED14) |= 1u << 4;     // CCR.DIV_0_TRP
  reg(0xE000ED24) |= 7u << 16;    // SHCSR: MemManage, BusFault, UsageFault get their own handlers
  asm volatile("dsb\n\tisb" ::: "memory");

  for (auto* ctor = __init_array_start; ctor < __init_array_end; ++ctor) (*ctor)();
  ik6r::firmware::semihostExit(firmware_main());
}
