// SPDX-License-Identifier: MIT
// The injected faults a firmware image strikes for the backstop tests (its command line's
// `inject stack|fault`, tests/target/backstop-case), after a few real-time ticks. Each is
// deliberately invalid: it is the defect the board's backstops (cortex_m_backstops.hpp) must
// catch. Each returns (1) only if nothing caught it, and says so.
#pragma once

namespace exo::boards {

// A recursion past the main stack's end, into the guard below it (the MPU faults on the first
// write there); bounded at twice the reserved stack, so that an image without a guard comes back.
int OverflowTheStack();
// An undefined instruction: UsageFault, escalated to HardFault.
int ExecuteUndefinedInstruction();

}  // namespace exo::boards
