// SPDX-License-Identifier: MIT
// The main stack's high-water mark: the reset handler paints the stack with a pattern, and the
// deepest word no longer holding it is as far as the stack has grown. A frame that reserves
// stack without writing it is not seen, so the figure is a lower bound; the margin the image's
// stack size keeps above it covers that (docs/performance.md).
#pragma once

#include <cstdint>

namespace exo::target {

inline constexpr std::uint32_t kStackPaint = 0xC5C5C5C5U;

void PaintStack();                    // called once, at reset
std::uint32_t StackHighWaterBytes();  // [bytes] used at the deepest so far
std::uint32_t StackSizeBytes();       // [bytes] reserved by the linker script

}  // namespace exo::target
