// SPDX-License-Identifier: MIT
// `inject stack|fault` (tests/target/backstop-case, as on the MPS2 image): a few real-time ticks,
// then a recursion past the stack's end (the MPU guard below it faults) or an undefined
// instruction; the fault handler must send the stop frames on both USARTs and halt. The hang
// case is the IWDG's, which QEMU does not model.
#include <cstdint>

#include "exo/boards/stm32_firmware.hpp"
#include "exo/target/semihost.hpp"
#include "exo/target/stack_watermark.hpp"

namespace exo::boards {
namespace {

constexpr int kFrameBytes = 512;

__attribute__((noinline)) std::uint32_t Descend(int depth) {
  volatile std::uint8_t frame[kFrameBytes];
  for (int i = 0; i < kFrameBytes; i += 64) frame[i] = static_cast<std::uint8_t>(depth);
  const std::uint32_t below = depth > 0 ? Descend(depth - 1) : 0U;
  return below + frame[0];
}

}  // namespace

int RunInjection(Stm32f405Firmware& firmware, bool stack) {
  firmware.loop().Start();
  std::uint64_t period_start_us = firmware.clock().NowMicros();
  for (int k = 0; k < 5; ++k) {
    (void)firmware.TickAndWait(period_start_us);
    period_start_us += firmware.loop().config().period_us;
  }
  target::Print(stack ? "inject: stack after 5 ticks\n" : "inject: fault after 5 ticks\n");
  if (stack) {
    const int depth = static_cast<int>(2U * target::StackSizeBytes() / kFrameBytes) + 8;
    const std::uint32_t sum = Descend(depth);
    target::Print("inject: stack overflow not caught (");
    target::PrintInt(sum);
    target::Print(")\n");
    return 1;
  }
  asm volatile("udf #0" ::: "memory");
  target::Print("inject: undefined instruction not caught\n");
  return 1;
}

}  // namespace exo::boards
