// SPDX-License-Identifier: MIT
// The image's injected faults (command line `inject hang|stack|fault`), for the backstop tests
// (tests/target/backstop-case): the loop runs a few real-time ticks, then the fault strikes inside
// what would be a tick. Each injection is deliberately unbounded or invalid: it is the defect the
// board's backstops (backstops.hpp) must catch.
#include "exo/boards/fault_injection.hpp"

#include <cstdint>

#include "exo/boards/interrupt_mask.hpp"
#include "exo/target/semihost.hpp"
#include "exo/target/stack_watermark.hpp"

namespace exo::boards {
namespace {

constexpr int kTicksBeforeFault = 5;
constexpr int kFrameBytes = 512;

// Each level keeps a frame of kFrameBytes the compiler cannot drop (the volatile writes) and uses
// the deeper level's result after the call (no tail call). `depth` bounds the descent at twice the
// reserved stack, so that an image without a guard comes back and says so.
__attribute__((noinline)) std::uint32_t Descend(int depth) {
  volatile std::uint8_t frame[kFrameBytes];
  for (int i = 0; i < kFrameBytes; i += 64) frame[i] = static_cast<std::uint8_t>(depth);
  const std::uint32_t below = depth > 0 ? Descend(depth - 1) : 0U;
  return below + frame[0];
}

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
  firmware.loop().Start();
  std::uint64_t period_start_us = firmware.clock().NowMicros();
  for (int k = 0; k < kTicksBeforeFault; ++k) {
    (void)firmware.TickAndWait(period_start_us);
    period_start_us += firmware.loop().config().period_us;
  }
  target::Print("inject: ");
  target::Print(what);
  target::Print(" after 5 ticks\n");
  if (Is(what, "hang")) {
    // A loop that never ends with the interrupts masked: only the watchdog's NMI gets through.
    (void)MaskInterrupts();
    for (volatile std::uint32_t spin = 0;; spin = spin + 1U) {
    }
  }
  if (Is(what, "stack")) {
    const int depth = static_cast<int>(2U * target::StackSizeBytes() / kFrameBytes) + 8;
    const std::uint32_t sum = Descend(depth);
    target::Print("inject: stack overflow not caught (");
    target::PrintInt(sum);
    target::Print(")\n");
    return 1;
  }
  asm volatile("udf #0" ::: "memory");  // an undefined instruction: UsageFault, escalated
  target::Print("inject: undefined instruction not caught\n");
  return 1;
}

}  // namespace exo::boards
