// SPDX-License-Identifier: MIT
// Monotonic clock with an absolute-deadline sleep. Backends: the host's CLOCK_MONOTONIC with
// clock_nanosleep(TIMER_ABSTIME) (hal/backends/host), a manually advanced virtual clock for
// lockstep runs and tests, and the MCU timer.
#pragma once

#include <cstdint>

namespace exo::hal {

class Clock {
 public:
  // Microseconds since an arbitrary, fixed origin; never decreases.
  std::uint64_t NowMicros() { return DoNowMicros(); }
  // Returns at or after the absolute time `deadline_us` (immediately if it has passed).
  void SleepUntil(std::uint64_t deadline_us) { DoSleepUntil(deadline_us); }

 protected:
  ~Clock() = default;

 private:
  virtual std::uint64_t DoNowMicros() = 0;
  virtual void DoSleepUntil(std::uint64_t deadline_us) = 0;
};

// Time that moves only when told to: lockstep runs are deterministic, whatever the host does.
class VirtualClock final : public Clock {
 public:
  void Advance(std::uint64_t micros) { now_us_ += micros; }
  void Set(std::uint64_t now_us) { now_us_ = now_us > now_us_ ? now_us : now_us_; }

 private:
  std::uint64_t DoNowMicros() override { return now_us_; }
  void DoSleepUntil(std::uint64_t deadline_us) override { Set(deadline_us); }
  std::uint64_t now_us_ = 0;
};

}  // namespace exo::hal
