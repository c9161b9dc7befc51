// SPDX-License-Identifier: MIT
// The host's monotonic clock; SleepUntil uses clock_nanosleep with TIMER_ABSTIME, so periodic
// loops keep an absolute schedule instead of accumulating drift.
#pragma once

#include <cerrno>
#include <ctime>

#include "exo/hal/clock.hpp"

namespace exo::hal {

inline std::uint64_t MonotonicMicros() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::uint64_t>(now.tv_sec) * 1000000ULL +
         static_cast<std::uint64_t>(now.tv_nsec) / 1000ULL;
}

class HostClock final : public Clock {
 private:
  std::uint64_t DoNowMicros() override { return MonotonicMicros(); }
  void DoSleepUntil(std::uint64_t deadline_us) override {
    timespec when{};
    when.tv_sec = static_cast<time_t>(deadline_us / 1000000ULL);
    when.tv_nsec = static_cast<long>((deadline_us % 1000000ULL) * 1000ULL);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &when, nullptr) == EINTR) {
    }
  }
};

}  // namespace exo::hal
