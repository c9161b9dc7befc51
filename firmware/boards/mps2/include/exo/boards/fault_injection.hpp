// SPDX-License-Identifier: MIT
// Injected faults of the firmware image, for the backstop tests: `what` is "hang" (a loop that
// never ends, interrupts masked), "stack" (a recursion past the stack's end) or "fault" (an
// undefined instruction), struck after a few real-time ticks. Returns only if nothing caught it.
#pragma once

#include "exo/boards/mps2_firmware.hpp"

namespace exo::boards {

int RunInjection(Mps2Firmware& firmware, const char* what);

}  // namespace exo::boards
