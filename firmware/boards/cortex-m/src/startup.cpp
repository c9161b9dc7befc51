// SPDX-License-Identifier: MIT
// Reset, fault and interrupt vectors of every Cortex-M (Armv7-M) image: the 16 system exceptions
// and the first 32 external interrupts (all the MPS2 FPGA images have; a part with more appends
// its own table in a section `.isr_vector.*`, which its linker script places right after). Copies
// .data from flash where the board's linker script puts it there (EXO_CORTEX_M_COPY_DATA: a
// flashed part has only flash; on the MPS2 boards QEMU loads .data at its address), clears .bss,
// paints the main stack (for its high-water mark), runs main() and reports its return value as
// the exit status over semihosting, so ctest sees a failing target check as a failing test.
#include <cstdint>

#include "exo/target/semihost.hpp"
#include "exo/target/stack_watermark.hpp"

#ifndef EXO_CORTEX_M_COPY_DATA
#error "EXO_CORTEX_M_COPY_DATA (0 or 1) comes from exo_cortex_m_runtime (cortex-m/CMakeLists.txt)"
#endif

extern "C" {
#if EXO_CORTEX_M_COPY_DATA
extern std::uint32_t __data_start;
extern std::uint32_t __data_end;
extern const std::uint32_t __data_load;
#endif
extern std::uint32_t __bss_start;
extern std::uint32_t __bss_end;
extern std::uint32_t __stack_bottom;
extern std::uint32_t __stack_top;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();

int main();
void Reset_Handler();
void SysTick_Handler();
[[noreturn]] void ExoStartup();

// The NMI (the watchdog's interrupt on MPS2) and HardFault: the firmware image's backstops
// (backstops.cpp) replace these; a test image ends its run.
void NMI_Handler() __attribute__((weak, alias("ExoDefaultFault")));
void HardFault_Handler() __attribute__((weak, alias("ExoDefaultFault")));
void ExoDefaultFault();  // never returns: it ends the run

// External interrupts 0-31: an image defines the handlers of the interrupts it enables; any other
// one that fires is a bug.
void ExoUnexpectedIrq();  // never returns: it ends the run
void Irq0_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq1_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq2_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq3_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq4_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq5_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq6_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq7_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq8_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq9_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq10_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq11_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq12_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq13_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq14_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq15_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq16_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq17_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq18_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq19_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq20_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq21_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq22_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq23_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq24_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq25_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq26_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq27_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq28_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq29_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq30_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq31_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));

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

extern "C" void ExoUnexpectedIrq() {
  UnexpectedInterrupt();
}

extern "C" void ExoDefaultFault() {
  FaultHandler();
}

namespace exo::target {

// Every word of the stack below the reset handler's frame holds the pattern until something
// writes it; 64 bytes are left for ExoStartup's own frame.
void PaintStack() {
  std::uint32_t* sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  for (std::uint32_t* word = &__stack_bottom; word < sp - 16; ++word) {
    *word = kStackPaint;
  }
}

std::uint32_t StackHighWaterBytes() {
  const std::uint32_t* word = &__stack_bottom;
  while (word < &__stack_top && *word == kStackPaint) ++word;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&__stack_top) -
                                    reinterpret_cast<std::uintptr_t>(word));
}

std::uint32_t StackSizeBytes() {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&__stack_top) -
                                    reinterpret_cast<std::uintptr_t>(&__stack_bottom));
}

}  // namespace exo::target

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
  exo::target::PaintStack();
#if EXO_CORTEX_M_COPY_DATA
  const std::uint32_t* load = &__data_load;
  for (std::uint32_t* word = &__data_start; word < &__data_end; ++word, ++load) {
    *word = *load;
  }
#endif
  for (std::uint32_t* word = &__bss_start; word < &__bss_end; ++word) {
    *word = 0;
  }
  for (void (**constructor)() = __init_array_start; constructor < __init_array_end; ++constructor) {
    (*constructor)();
  }
  exo::target::Exit(main());
}

using Vector = void (*)();

// Armv7-M exception table: initial stack pointer, the 15 system exceptions, 32 interrupts.
extern "C" __attribute__((section(".isr_vector"), used)) const Vector g_vector_table[16 + 32] = {
    reinterpret_cast<Vector>(&__stack_top),
    Reset_Handler,
    NMI_Handler,
    HardFault_Handler,
    // Not enabled in SHCSR, so these escalate to HardFault; should one be enabled, it still ends
    // in the handler that sends the stop frames.
    HardFault_Handler,  // MemManage
    HardFault_Handler,  // BusFault
    HardFault_Handler,  // UsageFault
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    UnexpectedInterrupt,  // SVCall
    UnexpectedInterrupt,  // DebugMonitor
    nullptr,
    UnexpectedInterrupt,  // PendSV
    SysTick_Handler,
    Irq0_Handler,
    Irq1_Handler,
    Irq2_Handler,
    Irq3_Handler,
    Irq4_Handler,
    Irq5_Handler,
    Irq6_Handler,
    Irq7_Handler,
    Irq8_Handler,
    Irq9_Handler,
    Irq10_Handler,
    Irq11_Handler,
    Irq12_Handler,
    Irq13_Handler,
    Irq14_Handler,
    Irq15_Handler,
    Irq16_Handler,
    Irq17_Handler,
    Irq18_Handler,
    Irq19_Handler,
    Irq20_Handler,
    Irq21_Handler,
    Irq22_Handler,
    Irq23_Handler,
    Irq24_Handler,
    Irq25_Handler,
    Irq26_Handler,
    Irq27_Handler,
    Irq28_Handler,
    Irq29_Handler,
    Irq30_Handler,
    Irq31_Handler,
};
