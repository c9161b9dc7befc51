// SPDX-License-Identifier: MIT
// The injected faults (injected_faults.hpp).
#include "exo/boards/injected_faults.hpp"

#include <cstdint>

#include "exo/target/semihost.hpp"
#include "exo/target/stack_watermark.hpp"

namespace exo::boards {
namespace {

constexpr int kFrameBytes = 512;

// Each level keeps a frame of kFrameBytes the compiler cannot drop (the volatile writes) and uses
// the deeper level's result after the call (no tail call). `depth` bounds the descent.
__attribute__((noinline)) std::uint32_t Descend(int depth) {
  volatile std::uint8_t frame[kFrameBytes];
  for (int i = 0; i < kFrameBytes; i += 64) frame[i] = static_cast<std::uint8_t>(depth);
  const std::uint32_t below = depth > 0 ? Descend(depth - 1) : 0U;
  return below + frame[0];
}

}  // namespace

int OverflowTheStack() {
  const int depth = static_cast<int>(2U * target::StackSizeBytes() / kFrameBytes) + 8;
  const std::uint32_t sum = Descend(depth);
  target::Print("inject: stack overflow not caught (");
  target::PrintInt(sum);
  target::Print(")\n");
  return 1;
}

int ExecuteUndefinedInstruction() {
  asm volatile("udf #0" ::: "memory");
  target::Print("inject: undefined instruction not caught\n");
  return 1;
}

}  // namespace exo::boards
