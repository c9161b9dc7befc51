// SPDX-License-Identifier: MIT
// The MPS2 board's backstops under the supervisor (docs/safety.md, "Backstops on the board"):
// what stops the actuators when the firmware itself fails. The shared parts (the reset cause, the
// stack guard, the fault handler) are cortex_m_backstops.hpp's; this board gives:
//   - The watchdog (cmsdk_watchdog.hpp), kicked once per control tick: a tick that does not end
//     within WatchdogTimeoutUs raises the NMI, whose handler sends the stop frames, records the
//     watchdog as the reset's cause and resets the core; the image comes up in its safe state.
//   - The stop frames, encoded as SLCAN lines while the firmware is healthy (ArmStopFrames, one
//     text per bus's UART) and written to the UARTs by polling: the handlers run on a stack of
//     their own (mps2.ld, above the main stack) with the MPU off.
//   - The fault handler's judgement of an overflow: also a MemManage address in the guard.
#pragma once

#include <cstdint>

#include "exo/boards/cmsdk_watchdog.hpp"
#include "exo/boards/cortex_m_backstops.hpp"

namespace exo::boards {

// SendStopFrames writes each UART's text after a '\r' that ends any line the driver left half
// sent. Bounded: a byte waits at most kUartSpinLimit polls, and a UART that times out once is
// given up; returns the number of bytes that could not be written (0: all).
inline constexpr int kUartSpinLimit = 100000;

// The CMSDK watchdog counts 32 bits of the 25 MHz clock. StartWatchdog keeps the time of each
// kick, so that the NMI can report how long the last tick had run [us].
inline constexpr std::uint64_t kWatchdogMaxTimeoutUs = 0xFFFFFFFFU / 25U;

}  // namespace exo::boards
