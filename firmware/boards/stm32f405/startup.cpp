// SPDX-License-Identifier: MIT
// Reset, fault and interrupt vectors of the STM32F405 images: the 16 system exceptions and the
// part's 82 interrupts (RM0090 table 61; CAN1 TX/RX0/RX1/SCE are 19-22, CAN2's 63-66, USART1 37,
// USART2 38). Copies .data from flash (QEMU loads the ELF's segments at their load addresses,
// a flashed part has only flash), clears .bss, paints the main stack for its high-water mark,
// runs main() and reports its return value over semihosting (under QEMU: the exit status).
#include <cstdint>

#include "exo/target/semihost.hpp"
#include "exo/target/stack_watermark.hpp"

extern "C" {
extern std::uint32_t __data_start;
extern std::uint32_t __data_end;
extern const std::uint32_t __data_load;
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

// The firmware image's backstops (backstops.cpp) replace these; a test image ends its run.
void NMI_Handler() __attribute__((weak, alias("ExoDefaultFault")));
void HardFault_Handler() __attribute__((weak, alias("ExoDefaultFault")));
void ExoDefaultFault();
// An image defines the handlers of the interrupts it enables; any other one is a bug.
void ExoUnexpectedIrq();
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
void Irq32_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq33_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq34_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq35_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq36_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq37_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq38_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq39_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq40_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq41_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq42_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq43_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq44_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq45_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq46_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq47_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq48_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq49_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq50_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq51_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq52_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq53_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq54_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq55_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq56_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq57_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq58_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq59_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq60_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq61_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq62_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq63_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq64_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq65_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq66_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq67_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq68_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq69_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq70_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq71_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq72_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq73_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq74_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq75_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq76_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq77_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq78_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq79_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq80_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));
void Irq81_Handler() __attribute__((weak, alias("ExoUnexpectedIrq")));

void* __dso_handle = nullptr;
int __cxa_atexit(void (*)(void*), void*, void*) {
  return 0;
}
[[noreturn]] void __cxa_pure_virtual() {
  exo::target::Print("fatal: pure virtual call\n");
  exo::target::Exit(4);
}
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

// The FPU on before any compiled code can touch an FP register.
extern "C" __attribute__((naked)) void Reset_Handler() {
  asm volatile(
      "ldr r0, =0xE000ED88\n"  // CPACR
      "ldr r1, [r0]\n"
      "orr r1, r1, #(0xF << 20)\n"  // CP10 and CP11 full access
      "str r1, [r0]\n"
      "dsb\n"
      "isb\n"
      "b ExoStartup\n");
}

extern "C" void ExoStartup() {
  exo::target::PaintStack();
  const std::uint32_t* load = &__data_load;
  for (std::uint32_t* word = &__data_start; word < &__data_end; ++word, ++load) {
    *word = *load;
  }
  for (std::uint32_t* word = &__bss_start; word < &__bss_end; ++word) {
    *word = 0;
  }
  for (void (**constructor)() = __init_array_start; constructor < __init_array_end; ++constructor) {
    (*constructor)();
  }
  exo::target::Exit(main());
}

using Vector = void (*)();

extern "C" __attribute__((section(".isr_vector"), used)) const Vector g_vector_table[16 + 82] = {
    reinterpret_cast<Vector>(&__stack_top),
    Reset_Handler,
    NMI_Handler,
    HardFault_Handler,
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
    Irq32_Handler,
    Irq33_Handler,
    Irq34_Handler,
    Irq35_Handler,
    Irq36_Handler,
    Irq37_Handler,
    Irq38_Handler,
    Irq39_Handler,
    Irq40_Handler,
    Irq41_Handler,
    Irq42_Handler,
    Irq43_Handler,
    Irq44_Handler,
    Irq45_Handler,
    Irq46_Handler,
    Irq47_Handler,
    Irq48_Handler,
    Irq49_Handler,
    Irq50_Handler,
    Irq51_Handler,
    Irq52_Handler,
    Irq53_Handler,
    Irq54_Handler,
    Irq55_Handler,
    Irq56_Handler,
    Irq57_Handler,
    Irq58_Handler,
    Irq59_Handler,
    Irq60_Handler,
    Irq61_Handler,
    Irq62_Handler,
    Irq63_Handler,
    Irq64_Handler,
    Irq65_Handler,
    Irq66_Handler,
    Irq67_Handler,
    Irq68_Handler,
    Irq69_Handler,
    Irq70_Handler,
    Irq71_Handler,
    Irq72_Handler,
    Irq73_Handler,
    Irq74_Handler,
    Irq75_Handler,
    Irq76_Handler,
    Irq77_Handler,
    Irq78_Handler,
    Irq79_Handler,
    Irq80_Handler,
    Irq81_Handler,
};
