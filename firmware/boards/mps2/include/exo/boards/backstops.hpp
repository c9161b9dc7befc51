// SPDX-License-Identifier: MIT
// The board's backstops under the supervisor (docs/safety.md, "Backstops on the board"): what
// stops the actuators when the firmware itself fails.
//   - The watchdog (cmsdk_watchdog.hpp), kicked once per control tick: a tick that does not end
//     within WatchdogTimeoutUs raises the NMI, whose handler sends the stop frames, records the
//     watchdog as the reset's cause and resets the core; the image comes up in its safe state.
//   - The stack guard: an MPU region with no access below the main stack. A frame that runs past
//     the stack's end faults on its first write there instead of corrupting .bss.
//   - The fault handler (HardFault, which the MPU's and every other fault escalates to): it sends
//     the stop frames and halts.
// The handlers run on a stack of their own (mps2.ld, above the main stack) with the MPU off, and
// send the stop frames by polling the UARTs: they trust no driver state, no interrupt and no
// part of the main stack. The frames are encoded while the firmware is healthy (ArmStopFrames).
#pragma once

#include <cstdint>

#include "exo/app/control_loop.hpp"
#include "exo/boards/cmsdk_watchdog.hpp"
#include "exo/drivers/bus_layout.hpp"

namespace exo::boards {

enum class ResetCause : std::uint32_t { kPowerOn = 0, kWatchdog = 1, kFault = 2 };
const char* ResetCauseName(ResetCause cause);

// The cause an earlier run recorded before its reset (kPowerOn if none), latched until the power
// is cycled: reading does not clear it, so no later reset brings control back. It is kept in two
// words at the end of RAM that no ELF segment covers (mps2.ld), so neither QEMU's reload of the
// image at reset nor startup clears it; the second word is the first's complement, so that RAM's
// power-on contents are not taken for a cause.
ResetCause LatchedResetCause();
void RecordResetCause(ResetCause cause);

// Encodes the stop of every actuator of `layout` (zero torque, then the MIT exit frame, in joint
// order) as SLCAN lines, one text per bus's UART.
void ArmStopFrames(const drivers::BusLayout& layout);
// Writes the armed lines (the default layout's if none were armed) to the UARTs by polling, each
// UART's text after a '\r' that ends any line the driver left half sent. Bounded: a byte waits at
// most kUartSpinLimit polls, and a UART that times out once is given up. Returns the number of
// bytes that could not be written (0: all).
int SendStopFrames();
inline constexpr int kUartSpinLimit = 100000;

// Programs the MPU's region 0 over the guard below the main stack (no access, never executed)
// with the default map for everything else, and enables it. false: no MPU, or the guard's
// placement does not fit an MPU region (mps2.ld aligns it).
bool EnableStackGuard();
std::uint32_t StackGuardBytes();

// The watchdog's timeout for `config` [us]: twice the longest legitimate tick, which waits at
// most 16 reply deadlines (the poll rounds and the drains of the enter, damping and stop frames)
// and 16 stop-frame flushes (a stalled controller), plus the period. 76 ms at the 1 kHz period
// with 300 us reply rounds; 32 s in lockstep (1 s rounds: the fil tick that waits on the host,
// counted in emulated time under -icount, which the image's own reply deadlines bound).
std::uint32_t WatchdogTimeoutUs(const app::LoopConfig& config);
// The watchdog, started and kicked with the time of each kick kept, so that its NMI can report
// how long the last tick had run [us].
void StartWatchdog(std::uint32_t timeout_us);
void KickWatchdog();

}  // namespace exo::boards
