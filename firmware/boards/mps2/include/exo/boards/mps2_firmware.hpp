// SPDX-License-Identifier: MIT
// The MPS2 boards' composition root: two CAN buses on the MCU backend over the board's CAN
// peripherals, the SysTick clock, and the control loop in the board's scalar (float on the
// Cortex-M4F, double on the M7, Q11.20 on the M3) with the production controller and the device's
// bus layout and limits. Everything is a member: the image's RAM is this object, in .bss.
#pragma once

#include <array>

#include "exo/app/control_loop.hpp"
#include "exo/boards/board_scalar.hpp"
#include "exo/boards/systick_clock.hpp"
#include "exo/hal/mcu_can.hpp"
#include "exo/model/exo_model.hpp"

namespace exo::boards {

inline constexpr control::ControllerKind kProductionController = control::ControllerKind::kAfitsmc;

class Mps2Firmware {
 public:
  using Loop = app::ControlLoop<BoardScalar, control::kFirmwareReducers>;

  // `can0`, `can1`: the peripheral drivers of bus 0 and bus 1.
  Mps2Firmware(hal::CanController* can0, hal::CanController* can1)
      : bus0_(can0, &clock_), bus1_(can1, &clock_), loop_({&bus0_, &bus1_}, &clock_) {}

  Status Configure() {
    return loop_.Configure(app::LoopConfig{}, kProductionController,
                           model::MakeExoChain<double>().Cast<BoardScalar>(), {});
  }

  // The receive and status interrupts of bus b land here.
  hal::McuCanBus<16>& bus(int b) { return b == 0 ? bus0_ : bus1_; }
  Loop& loop() { return loop_; }
  hal::Clock& clock() { return clock_; }

  // One period: the tick, then the wait for the next period's start [us].
  app::TickReport TickAndWait(std::uint64_t period_start_us) {
    const app::TickReport report = loop_.Tick();
    clock_.SleepUntil(period_start_us + loop_.config().period_us);
    return report;
  }

 private:
  SysTickClock clock_;
  hal::McuCanBus<16> bus0_;
  hal::McuCanBus<16> bus1_;
  Loop loop_;
};

}  // namespace exo::boards
