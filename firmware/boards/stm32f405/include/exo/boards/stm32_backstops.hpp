// SPDX-License-Identifier: MIT
// The STM32F405 image's backstops under the supervisor (docs/safety.md), as the MPS2 board's
// (firmware/boards/mps2/include/exo/boards/backstops.hpp) where the part allows. The shared parts
// are cortex_m_backstops.hpp's: the stack guard (MPU region 0 over the 8 KiB below the main
// stack, stm32f405.ld), the fault handler (HardFault, on its own stack, MPU off) and the latched
// cause. This board gives:
//   - the stop frames, kept as frames and sent by polling the USARTs (SLCAN build) or the bxCAN
//     mailboxes (bxCAN build);
//   - the independent watchdog (IWDG, 32 kHz LSI): it resets the part without an interrupt, so
//     the stop frames after a hang are sent by the next boot, which sees RCC_CSR.IWDGRSTF
//     (LatchWatchdogReset) and stays in the safe state. QEMU 7.2 models neither the IWDG nor
//     RCC_CSR.
#pragma once

#include <cstdint>

#include "exo/boards/cortex_m_backstops.hpp"

namespace exo::boards {

// A watchdog reset (RCC_CSR.IWDGRSTF) latched as the reset's cause; called before
// LatchedResetCause.
void LatchWatchdogReset();

// SendStopFrames' bound: polls of a byte or a mailbox; it returns the frames not sent (0: all).
inline constexpr int kSpinLimit = 100000;

// IWDG: prescaler /256 at 32 kHz (8 ms a count), reload up to 4095 (32.7 s).
inline constexpr std::uint64_t kWatchdogMaxTimeoutUs = 4095U * 8000U;

}  // namespace exo::boards
