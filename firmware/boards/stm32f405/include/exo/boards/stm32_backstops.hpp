// SPDX-License-Identifier: MIT
// The STM32F405 image's backstops under the supervisor (docs/safety.md), as the MPS2 board's
// (firmware/boards/mps2/include/exo/boards/backstops.hpp) where the part allows:
//   - the stack guard: MPU region 0, no access, over the 8 KiB below the main stack
//     (stm32f405.ld), so an overflow faults on its first write instead of corrupting .bss;
//   - the fault handler (HardFault, on its own stack, MPU off): the stop frames by polling the
//     USARTs (SLCAN build) or the bxCAN mailboxes (bxCAN build), the cause latched, then halt;
//   - the independent watchdog (IWDG, 32 kHz LSI): it resets the part without an interrupt, so
//     the stop frames after a hang are sent by the next boot, which sees RCC_CSR.IWDGRSTF and
//     stays in the safe state. QEMU 7.2 models neither the IWDG nor RCC_CSR.
#pragma once

#include <cstdint>

#include "exo/app/control_loop.hpp"
#include "exo/drivers/bus_layout.hpp"

namespace exo::boards {

enum class ResetCause : std::uint32_t { kPowerOn = 0, kWatchdog = 1, kFault = 2 };
const char* ResetCauseName(ResetCause cause);
ResetCause LatchedResetCause();
void RecordResetCause(ResetCause cause);

void ArmStopFrames(const drivers::BusLayout& layout);
// The armed frames by polling, bounded; returns the frames not sent (0: all).
int SendStopFrames();
inline constexpr int kSpinLimit = 100000;

bool EnableStackGuard();

// IWDG: prescaler /256 at 32 kHz (8 ms a count), reload up to 4095 (32.7 s).
void StartWatchdog(std::uint32_t timeout_us);
void KickWatchdog();
std::uint32_t WatchdogTimeoutUs(const app::LoopConfig& config);

}  // namespace exo::boards
