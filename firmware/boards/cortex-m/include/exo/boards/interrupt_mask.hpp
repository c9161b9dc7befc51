// SPDX-License-Identifier: MIT
// The Cortex-M core's interrupt control for the drivers: PRIMASK (the mask the MCU CAN backend's
// check-and-sleep and transmit queue use; a pending interrupt still ends WFI while PRIMASK is set
// and runs at the unmask), WFI, and the NVIC's enable bits (Armv7-M ARM, B3.4).
#pragma once

#include <cstdint>

namespace exo::boards {

// Sets PRIMASK; returns its previous value for RestoreInterrupts.
inline std::uint32_t MaskInterrupts() {
  std::uint32_t previous;
  asm volatile("mrs %0, primask\n cpsid i" : "=r"(previous) : : "memory");
  return previous;
}

inline void RestoreInterrupts(std::uint32_t previous) {
  asm volatile("msr primask, %0" : : "r"(previous) : "memory");
}

inline void WaitForInterrupt() {
  asm volatile("dsb\n wfi" : : : "memory");
}

// Enables external interrupt `irq` (0-based, after the 16 system exceptions) in the NVIC.
inline void EnableIrq(int irq) {
  auto* iser = reinterpret_cast<volatile std::uint32_t*>(0xE000E100U);
  iser[irq / 32] = 1U << (irq % 32);
}

}  // namespace exo::boards
