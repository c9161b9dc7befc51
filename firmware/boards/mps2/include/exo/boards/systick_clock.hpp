// SPDX-License-Identifier: MIT
// The MPS2 boards' clock for the control loop: SysTick counts the 25 MHz processor clock
// (cycle_counter.hpp), so a microsecond is 25 counts. SleepUntil spins on the counter: SysTick's
// only interrupt is its wrap, every 0.67 s, far too coarse to sleep on (a board with a timer
// compare interrupt would WFI until it instead).
#pragma once

#include <cstdint>

#include "exo/hal/clock.hpp"
#include "exo/target/cycle_counter.hpp"

namespace exo::boards {

class SysTickClock final : public hal::Clock {
 public:
  static constexpr std::uint64_t kCountsPerMicrosecond = 25;  // MPS2 FPGA images: 25 MHz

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
