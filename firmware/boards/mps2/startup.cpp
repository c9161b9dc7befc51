// SPDX-License-Identifier: MIT
// Reset and fault vectors of the MPS2 images under QEMU. Runs main() and reports its return value
// as the exit status over semihosting, so ctest sees a failing target check as a failing test.
#include <cstdint>

#include "exo/target/semihost.hpp"

extern "C" {
extern std::uint32_t __bss_start;
extern std::uint32_t __bss_end;
extern std::uint32_t __stack_top;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();

int main();
void Reset_Handler();
void SysTick_Handler();
[[noreturn]] void ExoStartup();

// C++ runtime hooks: static destructors never run on an MCU, pure virtual calls are a bug.
void* __dso_handle = nullptr;
int __cxa_atexit(void (*)(void*), void*, void*) {
  return 0;
}
[[noreturn]] void __cxa_pure_virtual() {
  exo::target::Print("fatal: pure virtual call\n");
  exo::target::Exit(4);
}
// newlib's abort() would raise a signal through _kill/_getpid, which an image does not have.
[[noreturn]] void abort() {
  exo::target::Print("fatal: abort\n");
  exo::target::Exit(134);
}
}

namespace {

[[noreturn]] void FaultHandler() {
  exo::target::Print("fatal: hard fault\n");
  exo::target::Exit(3);
}

[[noreturn]] void UnexpectedInterrupt() {
  exo::target::Print("fatal: unexpected interrupt\n");
  exo::target::Exit(5);
}

}  // namespace

// The reset handler enables the FPU (if the core has one) before any compiled code can touch an
// FP register, then continues in C++.
extern "C" __attribute__((naked)) void Reset_Handler() {
#if defined(__ARM_FP)
  asm volatile(
      "ldr r0, =0xE000ED88\n"  // CPACR
      "ldr r1, [r0]\n"
      "orr r1, r1, #(0xF << 20)\n"  // CP10 and CP11 full access
      "str r1, [r0]\n"
      "dsb\n"
      "isb\n");
#endif
  asm volatile("b ExoStartup\n");
}

extern "C" void ExoStartup() {
  for (std::uint32_t* word = &__bss_start; word < &__bss_end; ++word) {
    *word = 0;
  }
  for (void (**constructor)() = __init_array_start; constructor < __init_array_end; ++constructor) {
    (*constructor)();
  }
  exo::target::Exit(main());
}

using Vector = void (*)();

// Armv7-M exception table: initial stack pointer, then the 15 system exceptions.
extern "C" __attribute__((section(".isr_vector"), used)) const Vector g_vector_table[16] = {
    reinterpret_cast<Vector>(&__stack_top),
    Reset_Handler,
    FaultHandler,  // NMI
    FaultHandler,  // HardFault
    FaultHandler,  // MemManage
    FaultHandler,  // BusFault
    FaultHandler,  // UsageFault
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    UnexpectedInterrupt,  // SVCall
    UnexpectedInterrupt,  // DebugMonitor
    nullptr,
    UnexpectedInterrupt,  // PendSV
    SysTick_Handler,
};
