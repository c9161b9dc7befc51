// SPDX-License-Identifier: MIT
// The Cortex-M boards' clock for the control loop: SysTick counts the processor clock
// (cycle_counter.hpp), `kCounts` counts a microsecond (25 on the MPS2 FPGA images, 168 on the
// STM32F405). SleepUntil spins on the counter: SysTick's only interrupt is its wrap (every
// 0.67 s at 25 MHz, 0.1 s at 168 MHz), far too coarse to sleep on (a board with a timer compare
// interrupt would WFI until it instead).
#pragma once

#include <cstdint>

#include "exo/hal/clock.hpp"
#include "exo/target/cycle_counter.hpp"

namespace exo::boards {

template <std::uint64_t kCounts>
class SysTickClock final : public hal::Clock {
 public:
  static constexpr std::uint64_t kCountsPerMicrosecond = kCounts;

 private:
  std::uint64_t DoNowMicros() override {
    return target::CycleCounter::Ticks() / kCountsPerMicrosecond;
  }
  void DoSleepUntil(std::uint64_t deadline_us) override {
    while (DoNowMicros() < deadline_us) {
    }
  }
};

}  // namespace exo::boards
