// SPDX-License-Identifier: MIT
// The firmware's traffic on the MCU backend behind a peripheral with three transmit mailboxes:
// the safe stop's frames all reach every actuator, also behind a full transmit queue, and a bus
// that stays off gets its recovery from the loop after the hold-off, and only then; a bus-off in
// the middle of the safe stop's sends strands no frame in the queue or a mailbox, uncounted.
#include <catch2/catch.hpp>

#include "exo/app/bus_schedule.hpp"
#include "exo/app/control_loop.hpp"
#include "exo/drivers/mit_motor.hpp"
#include "exo/hal/testing/fake_can_controller.hpp"
#include "exo/model/exo_model.hpp"

using exo::Status;
using exo::hal::CanFrame;
using exo::hal::VirtualClock;
using exo::hal::testing::McuHarness;

namespace {

// The firmware's side of bus b is node a of harness b; the devices' side is node b.
struct TwoBuses {
  VirtualClock clock;
  McuHarness bus0{&clock};
  McuHarness bus1{&clock};
  std::array<exo::hal::CanBus*, exo::drivers::kMaxBuses> firmware_side() {
    return {&bus0.node_a(), &bus1.node_a()};
  }
};

// What arrived on the devices' side of a bus: (CAN ID, exit frame?) in order.
std::vector<std::pair<std::uint32_t, bool>> Arrived(McuHarness& bus) {
  std::vector<std::pair<std::uint32_t, bool>> frames;
  CanFrame f;
  while (bus.receiver().Receive(&f, 0) == Status::kOk) {
    frames.emplace_back(f.id, f.dlc == 8 && f.data[7] == 0xFD);
  }
  return frames;
}

std::vector<std::pair<std::uint32_t, bool>> StopFrames(std::initializer_list<std::uint32_t> ids) {
  std::vector<std::pair<std::uint32_t, bool>> frames;
  for (const std::uint32_t id : ids) {
    frames.emplace_back(id, false);  // zero torque
    frames.emplace_back(id, true);   // exit motor mode
  }
  return frames;
}

}  // namespace

TEST_CASE("the safe stop reaches every actuator behind three transmit mailboxes",
          "[unit][app][can]") {
  TwoBuses buses;
  exo::app::BusSchedule<float> schedule(buses.firmware_side(), &buses.clock);
  REQUIRE(schedule.Configure(exo::drivers::BusLayout{}, 300) == Status::kOk);
  // Bus 0 carries three motors: six stop frames for three mailboxes.
  schedule.SafeStop(true);
  CHECK(Arrived(buses.bus0) == StopFrames({1, 2, 3}));
  CHECK(Arrived(buses.bus1) == StopFrames({4, 5}));
  CHECK(schedule.traffic().tx_refused == 0);
  CHECK(buses.bus0.node_a().tx_queued() == 0);
}

TEST_CASE("the safe stop gets through a full transmit queue", "[unit][app][can]") {
  TwoBuses buses;
  exo::app::BusSchedule<float> schedule(buses.firmware_side(), &buses.clock);
  REQUIRE(schedule.Configure(exo::drivers::BusLayout{}, 300) == Status::kOk);
  // The actuators' side takes only its own IDs (hardware filters), so the backlog below does not
  // fill its receive queue while the test reads afterwards.
  const exo::hal::CanFilter motors[] = {{1, 0x7FF, false}, {2, 0x7FF, false}, {3, 0x7FF, false}};
  REQUIRE(buses.bus0.receiver().SetFilters(motors, 3) == Status::kOk);
  // A backlog that fills the mailboxes and the queue (a tick's frames behind a slow bus).
  int backlog = 0;
  while (buses.bus0.sender().Send(exo::drivers::EncodeMitSpecial(
             9, exo::drivers::MitSpecial::kEnterMotorMode)) == Status::kOk) {
    ++backlog;
  }
  REQUIRE(backlog == 3 + 16);
  schedule.SafeStop(true);
  CHECK(schedule.traffic().tx_refused == 1);  // the first stop frame, sent again after the wait
  CHECK(Arrived(buses.bus0) == StopFrames({1, 2, 3}));
}

TEST_CASE("the loop starts bus-off recovery after its hold-off, and again while the bus stays off",
          "[unit][app][can]") {
  TwoBuses buses;
  exo::app::ControlLoop<float> loop(buses.firmware_side(), &buses.clock);
  exo::app::LoopConfig config;
  config.bus_off_recovery_ticks = 100;
  REQUIRE(loop.Configure(config, exo::control::ControllerKind::kGravity,
                         exo::model::MakeExoChain<double>().Cast<float>(), {}) == Status::kOk);
  loop.Start();
  buses.bus0.SetBusDown(true);
  std::vector<std::uint32_t> recovery_ticks;
  std::uint32_t first_tick = 0;
  for (int k = 0; k < 250; ++k) {
    const exo::app::TickReport report = loop.Tick();
    if (k == 0) first_tick = report.tick;
    if (report.bus_recovery_requested) recovery_ticks.push_back(report.tick - first_tick);
  }
  CHECK(recovery_ticks == std::vector<std::uint32_t>{99, 199});  // the 100th and 200th off tick
  CHECK(buses.bus0.controller_a().recovery_requests() == 2);
  CHECK(buses.bus1.controller_a().recovery_requests() == 0);  // bus 1 was never off
  buses.bus0.SetBusDown(false);
  for (int k = 0; k < 150; ++k) {
    CHECK_FALSE(loop.Tick().bus_recovery_requested);
  }
  CHECK(buses.bus0.controller_a().recovery_requests() == 2);
  CHECK(exo::app::LoopConfig{}.bus_off_recovery_ticks == 100);
  config.bus_off_recovery_ticks = 0;
  CHECK(loop.Configure(config, exo::control::ControllerKind::kGravity,
                       exo::model::MakeExoChain<double>().Cast<float>(),
                       {}) == Status::kInvalidArgument);
}

TEST_CASE("a bus-off inside the safe stop's masked sends leaves the transmit queue consistent",
          "[unit][app][can]") {
  using At = exo::hal::testing::FakeCanController::BusOffAt;
  const At at = GENERATE(At::kBeforeMask, At::kInTransmit, At::kInTransmitPreempting);
  const int nth = GENERATE(1, 2, 3, 4);
  INFO("bus-off " << (at == At::kBeforeMask   ? "just before a mask"
                      : at == At::kInTransmit ? "in a masked Transmit, pending"
                                              : "in a Transmit, preempting")
                  << ", Transmit call " << nth);
  TwoBuses buses;
  exo::app::BusSchedule<float> schedule(buses.firmware_side(), &buses.clock);
  REQUIRE(schedule.Configure(exo::drivers::BusLayout{}, 300) == Status::kOk);
  buses.bus0.controller_a().ArmBusOff(at, nth);
  schedule.SafeStop(true);
  exo::hal::McuCanBus<16>& bus0 = buses.bus0.node_a();
  CHECK(bus0.bus_off());
  CHECK(bus0.tx_queued() == 0);
  CHECK(buses.bus0.controller_a().TransmitIdle());  // nothing left to leave after a recovery
  // Every stop frame bus 0 took either reached the actuators or is counted as dropped.
  const auto arrived = Arrived(buses.bus0);
  CHECK(bus0.counters().tx_frames == arrived.size() + bus0.counters().tx_dropped);
  CHECK(Arrived(buses.bus1) == StopFrames({4, 5}));  // the other bus is untouched
}
