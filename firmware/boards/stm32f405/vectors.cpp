// SPDX-License-Identifier: MIT
// The STM32F405's external interrupts 32-81 (RM0090 table 61; CAN2 TX/RX0/RX1/SCE are 63-66),
// after the Cortex-M table of the system exceptions and interrupts 0-31 (CAN1 19-22, USART1 37,
// USART2 38: firmware/boards/cortex-m/src/startup.cpp). stm32f405.ld places this section right
// after that table's, so the part sees one table of 16 + 82 vectors.
extern "C" {

// An image defines the handlers of the interrupts it enables; any other one is a bug. An alias
// must name a definition in its own translation unit: this one goes on to startup.cpp's.
void ExoUnexpectedIrq();  // never returns: it ends the run
void ExoUnexpectedIrqAbove31() {
  ExoUnexpectedIrq();
}
void Irq32_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq33_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq34_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq35_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq36_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq37_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq38_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq39_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq40_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq41_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq42_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq43_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq44_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq45_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq46_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq47_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq48_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq49_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq50_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq51_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq52_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq53_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq54_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq55_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq56_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq57_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq58_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq59_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq60_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq61_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq62_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq63_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq64_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq65_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq66_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq67_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq68_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq69_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq70_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq71_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq72_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq73_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq74_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq75_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq76_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq77_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq78_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq79_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq80_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));
void Irq81_Handler() __attribute__((weak, alias("ExoUnexpectedIrqAbove31")));

}  // extern "C"

using Vector = void (*)();

extern "C" __attribute__((section(".isr_vector.stm32f405"), used))
const Vector g_vector_table_stm32f405[82 - 32] = {
    Irq32_Handler, Irq33_Handler, Irq34_Handler, Irq35_Handler, Irq36_Handler, Irq37_Handler,
    Irq38_Handler, Irq39_Handler, Irq40_Handler, Irq41_Handler, Irq42_Handler, Irq43_Handler,
    Irq44_Handler, Irq45_Handler, Irq46_Handler, Irq47_Handler, Irq48_Handler, Irq49_Handler,
    Irq50_Handler, Irq51_Handler, Irq52_Handler, Irq53_Handler, Irq54_Handler, Irq55_Handler,
    Irq56_Handler, Irq57_Handler, Irq58_Handler, Irq59_Handler, Irq60_Handler, Irq61_Handler,
    Irq62_Handler, Irq63_Handler, Irq64_Handler, Irq65_Handler, Irq66_Handler, Irq67_Handler,
    Irq68_Handler, Irq69_Handler, Irq70_Handler, Irq71_Handler, Irq72_Handler, Irq73_Handler,
    Irq74_Handler, Irq75_Handler, Irq76_Handler, Irq77_Handler, Irq78_Handler, Irq79_Handler,
    Irq80_Handler, Irq81_Handler,
};
