// SPDX-License-Identifier: MIT
// The STM32F405 image's composition root: SysTick at 168 MHz as the clock, the two buses of the
// build's transport (stm32_transport.hpp), and the control loop in float with the production
// controller, the device's bus layout and limits. Everything is a member, in .bss. Configure
// arms the backstops' stop frames, starts the buses and the watchdog; every tick kicks it.
#pragma once

#include <cstdint>

#include "exo/app/control_loop.hpp"
#include "exo/boards/board_scalar.hpp"
#include "exo/boards/stm32_backstops.hpp"
#include "exo/boards/stm32_core.hpp"
#include "exo/boards/stm32_transport.hpp"
#include "exo/model/exo_model.hpp"

namespace exo::boards {

inline constexpr control::ControllerKind kProductionController = control::ControllerKind::kAfitsmc;

inline app::LoopConfig RealTimeConfig() {
  return app::LoopConfig{};
}

// Lockstep against a simulated plant (scripts/fil): a slow peer is waited for (1 s reply rounds)
// instead of being an overrun.
inline app::LoopConfig LockstepConfig() {
  app::LoopConfig config;
  config.reply_timeout_us = 1000000;
  config.device.limits.overrun_ticks = 0;
  return config;
}

class Stm32f405Firmware {
 public:
  using Loop = app::ControlLoop<BoardScalar, control::kFirmwareReducers,
                                control::ControllerBit(kProductionController)>;

  Stm32f405Firmware() : links_(&clock_), loop_({&links_.bus(0), &links_.bus(1)}, &clock_) {}

  // The loop, then the buses (a bxCAN cell that never leaves init mode: kTimeout), their
  // filters, last the watchdog.
  Status Configure(const app::LoopConfig& config) {
    const Status status = loop_.Configure(config, kProductionController,
                                          model::MakeExoChain<double>().Cast<BoardScalar>(), {});
    if (status != Status::kOk) return status;
    ArmStopFrames(config.device.layout);
    const Status started = links_.Start();
    if (started != Status::kOk) return started;
    for (int b = 0; b < app::kMaxBuses; ++b) {
      hal::CanFilter filters[drivers::BusLayout::kMaxReceiveFilters];
      const int count = config.device.layout.ReceiveFilters(b, filters);
      if (links_.bus(b).SetFilters(filters, count) != Status::kOk) return Status::kInvalidArgument;
    }
    StartWatchdog(WatchdogTimeoutUs(config));
    return Status::kOk;
  }

  void OnIrq(int bus, int vector) { links_.OnIrq(bus, vector); }

  Loop& loop() { return loop_; }
  hal::Clock& clock() { return clock_; }
  Stm32Links& links() { return links_; }

  app::TickReport Tick() {
    KickWatchdog();
    return loop_.Tick();
  }
  app::TickReport TickAndWait(std::uint64_t period_start_us) {
    const app::TickReport report = Tick();
    clock_.SleepUntil(period_start_us + loop_.config().period_us);
    return report;
  }

 private:
  Stm32SysTickClock clock_;
  Stm32Links links_;
  Loop loop_;
};

}  // namespace exo::boards
