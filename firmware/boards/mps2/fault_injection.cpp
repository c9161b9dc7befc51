// SPDX-License-Identifier: MIT
// The image's injected faults (command line `inject hang|stack|fault`), for the backstop tests
// (tests/target/backstop-case): the loop runs a few real-time ticks, then the fault strikes inside
// what would be a tick. The hang is this board's (the CMSDK watchdog's NMI catches it); the stack
// overflow and the undefined instruction are every Cortex-M board's (injected_faults.hpp).
#include "exo/boards/fault_injection.hpp"

#include <cstdint>

#include "exo/boards/firmware_runs.hpp"
#include "exo/boards/injected_faults.hpp"
#include "exo/boards/interrupt_mask.hpp"
#include "exo/target/semihost.hpp"

namespace exo::boards {
namespace {

constexpr int kTicksBeforeFault = 5;

bool Is(const char* text, const char* word) {
  int i = 0;
  for (; i < 16 && word[i] != '\0'; ++i) {
    if (text[i] != word[i]) return false;
  }
  return text[i] == '\0' || text[i] == ' ';
}

}  // namespace

int RunInjection(Mps2Firmware& firmware, const char* what) {
  if (!Is(what, "hang") && !Is(what, "stack") && !Is(what, "fault")) {
    target::Print("inject: expected 'inject hang|stack|fault'\n");
    return 2;
  }
  if (firmware.Configure(RealTimeConfig()) != Status::kOk) {
    target::Print("inject: configuration refused\n");
    return 1;
  }
  RunRealTimeTicks(firmware, kTicksBeforeFault);
  target::Print("inject: ");
  target::Print(what);
  target::Print(" after 5 ticks\n");
  if (Is(what, "hang")) {
    // A loop that never ends with the interrupts masked: only the watchdog's NMI gets through.
    (void)MaskInterrupts();
    for (volatile std::uint32_t spin = 0;; spin = spin + 1U) {
    }
  }
  if (Is(what, "stack")) return OverflowTheStack();
  return ExecuteUndefinedInstruction();
}

}  // namespace exo::boards
