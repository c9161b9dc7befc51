// SPDX-License-Identifier: MIT
// What every Cortex-M board's firmware image runs: the control loop in the board's scalar
// (board_scalar.hpp) with the production controller, its two configurations, and its tick with
// the board's watchdog kicked.
#pragma once

#include <cstdint>

#include "exo/app/control_loop.hpp"
#include "exo/boards/board_scalar.hpp"
#include "exo/boards/cortex_m_backstops.hpp"

namespace exo::boards {

inline constexpr control::ControllerKind kProductionController = control::ControllerKind::kAfitsmc;

using FirmwareLoop = app::ControlLoop<BoardScalar, control::kFirmwareReducers,
                                      control::ControllerBit(kProductionController)>;

// The production configuration: the 1 kHz period, replies within 300 us of each poll round.
inline app::LoopConfig RealTimeConfig() {
  return app::LoopConfig{};
}

// Lockstep against a simulated plant (scripts/fil): the plant steps on SYNC, so the next tick
// starts when the last one is done and a slow peer is waited for (a reply round's deadline is 1 s,
// not 300 us) instead of being an overrun.
inline app::LoopConfig LockstepConfig() {
  app::LoopConfig config;
  config.reply_timeout_us = 1000000;
  config.device.limits.overrun_ticks = 0;
  return config;
}

// The ticks of a board's composition root `Derived` (CRTP, no state of its own), which gives
// loop() and clock().
template <class Derived>
class FirmwareTicks {
 public:
  // One control tick, the watchdog kicked first.
  app::TickReport Tick() {
    KickWatchdog();
    return self().loop().Tick();
  }
  // One real-time period: the tick, then the wait for the next period's start [us].
  app::TickReport TickAndWait(std::uint64_t period_start_us) {
    const app::TickReport report = Tick();
    self().clock().SleepUntil(period_start_us + self().loop().config().period_us);
    return report;
  }

 private:
  Derived& self() { return static_cast<Derived&>(*this); }
};

}  // namespace exo::boards
