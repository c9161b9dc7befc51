// SPDX-License-Identifier: MIT
// PRIMASK on the Cortex-M: the mask the MCU CAN backend's check-and-sleep and transmit queue use.
// A pending interrupt still ends WFI while PRIMASK is set; it runs at the unmask.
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

}  // namespace exo::boards
