// SPDX-License-Identifier: MIT
// What the backstops (docs/safety.md, "Backstops on the board") are on every Cortex-M board: the
// latched reset cause, the stack guard (an MPU region with no access below the main stack), the
// watchdog's timeout for a loop configuration, and the fault handler (HardFault, which the MPU's
// and every other fault escalates to): it leaves the stack it was entered on for the fault stack
// above the main one (the linker script's __fault_stack_top), then sends the stop frames and
// halts. The handlers trust no driver state, no interrupt and no part of the main stack.
//
// The board gives (its backstops header says how): the stop frames on its buses, its watchdog,
// and ExoFaultStop, the fault handler's C++ half, which judges whether the main stack overflowed
// and ends in StopAfterFault.
#pragma once

#include <cstdint>

#include "exo/app/control_loop.hpp"
#include "exo/drivers/bus_layout.hpp"

namespace exo::boards {

enum class ResetCause : std::uint32_t { kPowerOn = 0, kWatchdog = 1, kFault = 2 };
const char* ResetCauseName(ResetCause cause);

// The cause an earlier run recorded before its reset (kPowerOn if none), latched until the power
// is cycled: reading does not clear it, so no later reset brings control back. It is kept in two
// words at the end of RAM that no ELF segment covers (the linker script's __exo_reset_cause), so
// neither QEMU's reload of the image at reset nor startup clears it; the second word is the
// first's complement, so that RAM's power-on contents are not taken for a cause.
ResetCause LatchedResetCause();
void RecordResetCause(ResetCause cause);

// The board's: encodes the stop of every actuator of `layout` (zero torque, then the MIT exit
// frame, in joint order) while the firmware is healthy; sends them (the default layout's if none
// were armed) by polling, bounded, and returns what could not be sent (0: all).
void ArmStopFrames(const drivers::BusLayout& layout);
int SendStopFrames();

// Programs the MPU's region 0 over the guard below the main stack (no access, never executed)
// with the default map for everything else, and enables it; off in the HardFault and NMI
// handlers. false: no MPU, or the guard's placement does not fit an MPU region (the linker
// script aligns it).
bool EnableStackGuard();
std::uint32_t StackGuardBytes();

// The watchdog's timeout for `config` [us]: twice the longest legitimate tick, which waits at
// most 16 reply deadlines (the poll rounds and the drains of the enter, damping and stop frames)
// and 16 stop-frame flushes (a stalled controller), plus the period; at most `max_us`, the
// longest the board's watchdog can count. 76 ms at the 1 kHz period with 300 us reply rounds;
// 32 s in lockstep (1 s rounds: the fil tick that waits on the host, counted in emulated time
// under -icount, which the image's own reply deadlines bound).
std::uint32_t WatchdogTimeoutUs(const app::LoopConfig& config, std::uint64_t max_us);
// The board's watchdog, started and kicked once per control tick.
void StartWatchdog(std::uint32_t timeout_us);
void KickWatchdog();

// The fault handler's parts: the Configurable Fault Status Register; whether the fault shows the
// main stack overflowed (the stack pointer below the stack, or a MemManage stacking error);
// whether it was a MemManage access at a valid address in the guard (a board may count that as
// an overflow too); the stop and its report, the cause recorded first (on a board without a
// debugger the report's semihosting call may never return), then exit 3.
std::uint32_t FaultStatus();
bool MainStackOverflowed(std::uint32_t sp_at_fault, std::uint32_t cfsr);
bool FaultAddressInGuard(std::uint32_t cfsr);
[[noreturn]] void StopAfterFault(std::uint32_t cfsr, bool overflow);

}  // namespace exo::boards

// The board's: the fault handler's C++ half, entered on the fault stack with the main stack
// pointer the fault left.
extern "C" [[noreturn]] void ExoFaultStop(std::uint32_t sp_at_fault);
