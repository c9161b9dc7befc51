// SPDX-License-Identifier: MIT
// The STM32F405 image's composition root: SysTick at 168 MHz as the clock, the two buses of the
// build's transport (stm32_transport.hpp), and the control loop in float with the production
// controller, the device's bus layout and limits. Everything is a member, in .bss. Configure
// arms the backstops' stop frames, starts the buses and the watchdog; every tick kicks it.
#pragma once

#include <cstdint>

#include "exo/app/control_loop.hpp"
#include "exo/boards/firmware_config.hpp"
#include "exo/boards/stm32_backstops.hpp"
#include "exo/boards/stm32_core.hpp"
#include "exo/boards/stm32_transport.hpp"
#include "exo/model/exo_model.hpp"

namespace exo::boards {

class Stm32f405Firmware : public FirmwareTicks<Stm32f405Firmware> {
 public:
  using Loop = FirmwareLoop;
  using Core = Stm32Core;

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
    StartWatchdog(WatchdogTimeoutUs(config, kWatchdogMaxTimeoutUs));
    return Status::kOk;
  }

  void OnIrq(int bus, int vector) { links_.OnIrq(bus, vector); }

  Loop& loop() { return loop_; }
  Stm32SysTickClock& clock() { return clock_; }
  Stm32Links& links() { return links_; }
  std::uint32_t serial_interrupts() const { return links_.interrupts(); }  // since reset
  std::uint32_t malformed_lines(int b) const { return links_.malformed(b); }

 private:
  Stm32SysTickClock clock_;
  Stm32Links links_;
  Loop loop_;
};

}  // namespace exo::boards
