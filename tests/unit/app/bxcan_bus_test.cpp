// SPDX-License-Identifier: MIT
// The firmware's traffic over the bxCAN driver on the register model (the MCU bus tests of
// mcu_bus_test.cpp, on the cell instead of the simulated peripheral): the safe stop reaches every
// actuator behind three mailboxes and through a full transmit queue, in order; a wire that goes
// bad takes the cell to bus-off through its own error counters, the loop requests recovery after
// its hold-off, and the bus is back 11 + 128 x 11 bits after the wire is. Each case also runs with
// a deliberately broken driver, which must fail it.
#include <catch2/catch.hpp>
#include <vector>

#include "exo/app/bus_schedule.hpp"
#include "exo/app/control_loop.hpp"
#include "exo/drivers/mit_motor.hpp"
#include "exo/hal/testing/bxcan_harness.hpp"
#include "exo/model/exo_model.hpp"

using exo::Status;
using exo::hal::BxCanDefect;
using exo::hal::CanFrame;
using exo::hal::VirtualClock;

namespace {

template <BxCanDefect kDefect>
struct TwoBuses {
  VirtualClock clock;
  exo::hal::testing::BxCanHarness<kDefect> bus0{&clock};
  exo::hal::testing::BxCanHarness<kDefect> bus1{&clock};
  std::array<exo::hal::CanBus*, exo::drivers::kMaxBuses> firmware_side() {
    return {&bus0.node_a().bus(), &bus1.node_a().bus()};
  }
};

using Frames = std::vector<std::pair<std::uint32_t, bool>>;

Frames Arrived(exo::hal::CanBus& devices) {
  Frames frames;
  CanFrame f;
  while (frames.size() < 64 && devices.Receive(&f, 0) == Status::kOk) {
    frames.emplace_back(f.id, f.dlc == 8 && f.data[7] == 0xFD);
  }
  return frames;
}

Frames StopFrames(std::initializer_list<std::uint32_t> ids) {
  Frames frames;
  for (const std::uint32_t id : ids) {
    frames.emplace_back(id, false);  // zero torque
    frames.emplace_back(id, true);   // exit motor mode
  }
  return frames;
}

// Each returns the failed expectations; the driver must fail none (each failure is reported
// with its line), a defect some.
#define EXO_EXPECT(condition)                                    \
  do {                                                           \
    if (!(condition)) {                                          \
      ++failed;                                                  \
      if (kDefect == BxCanDefect::kNone) FAIL_CHECK(#condition); \
    }                                                            \
  } while (false)
template <BxCanDefect kDefect>
int SafeStopBehindMailboxes() {
  TwoBuses<kDefect> buses;
  exo::app::BusSchedule<float> schedule(buses.firmware_side(), &buses.clock);
  int failed = 0;
  EXO_EXPECT(schedule.Configure(exo::drivers::BusLayout{}, 300) == Status::kOk);
  schedule.SafeStop(true);
  EXO_EXPECT(Arrived(buses.bus0.receiver()) == StopFrames({1, 2, 3}));
  EXO_EXPECT(Arrived(buses.bus1.receiver()) == StopFrames({4, 5}));
  EXO_EXPECT(schedule.traffic().tx_refused == 0);
  EXO_EXPECT(buses.bus0.node_a().bus().tx_queued() == 0);
  return failed;
}

template <BxCanDefect kDefect>
int SafeStopThroughFullQueue() {
  TwoBuses<kDefect> buses;
  exo::app::BusSchedule<float> schedule(buses.firmware_side(), &buses.clock);
  int failed = 0;
  EXO_EXPECT(schedule.Configure(exo::drivers::BusLayout{}, 300) == Status::kOk);
  const exo::hal::CanFilter motors[] = {{1, 0x7FF, false}, {2, 0x7FF, false}, {3, 0x7FF, false}};
  EXO_EXPECT(buses.bus0.receiver().SetFilters(motors, 3) == Status::kOk);
  int backlog = 0;
  while (backlog < 64 && buses.bus0.sender().Send(exo::drivers::EncodeMitSpecial(
                             9, exo::drivers::MitSpecial::kEnterMotorMode)) == Status::kOk) {
    ++backlog;
  }
  EXO_EXPECT(backlog == 3 + 16);
  schedule.SafeStop(true);
  EXO_EXPECT(schedule.traffic().tx_refused == 1);
  EXO_EXPECT(Arrived(buses.bus0.receiver()) == StopFrames({1, 2, 3}));
  return failed;
}

// Bus 0's wire shorted from the start: the loop's commands fail 32 times and the cell goes
// bus-off; the loop asks for recovery on its 100th tick off the bus and every 100 after, which
// cannot complete while the short lasts; once it is gone, the bus is back within 1.5 ms and
// the loop stops asking.
template <BxCanDefect kDefect>
int LoopRecoversFromBusOff() {
  TwoBuses<kDefect> buses;
  exo::app::ControlLoop<float> loop(buses.firmware_side(), &buses.clock);
  exo::app::LoopConfig config;
  config.bus_off_recovery_ticks = 100;
  int failed = 0;
  EXO_EXPECT(loop.Configure(config, exo::control::ControllerKind::kGravity,
                            exo::model::MakeExoChain<double>().Cast<float>(), {}) == Status::kOk);
  loop.Start();
  buses.bus0.wire().SetDominant(true);
  std::vector<std::uint32_t> requests;
  std::uint32_t first_tick = 0;
  for (int k = 0; k < 250; ++k) {
    const exo::app::TickReport report = loop.Tick();
    if (k == 0) first_tick = report.tick;
    if (report.bus_recovery_requested) requests.push_back(report.tick - first_tick);
  }
  EXO_EXPECT(buses.bus0.node_a().driver().bus_off());
  EXO_EXPECT(buses.bus0.node_a().bus().bus_off());
  EXO_EXPECT(requests.size() == 2);  // the 100th and 200th tick off the bus
  EXO_EXPECT(buses.bus1.node_a().bus().counters().recovery_requests == 0);
  buses.bus0.wire().SetDominant(false);
  // The last request's init-mode round trip stands: the cell counts its 128 x 11 recessive bits
  // as soon as the wire lets it, and the backend hears of it at its next masked section.
  int requested_after = 0;
  int ticks_off = 0;
  for (int k = 0; k < 200; ++k) {
    requested_after += loop.Tick().bus_recovery_requested ? 1 : 0;
    ticks_off += buses.bus0.node_a().bus().bus_off() ? 1 : 0;
  }
  EXO_EXPECT(requested_after == 0);
  EXO_EXPECT(ticks_off <= 3);  // 1.42 ms of recessive bits, then the next tick's first send
  EXO_EXPECT(!buses.bus0.node_a().driver().bus_off());
  EXO_EXPECT(!buses.bus0.node_a().bus().bus_off());
  return failed;
}

#undef EXO_EXPECT

}  // namespace

TEST_CASE("bxCAN: the safe stop reaches every actuator behind three mailboxes",
          "[unit][app][can][bxcan]") {
  CHECK(SafeStopBehindMailboxes<BxCanDefect::kNone>() == 0);
  CHECK(SafeStopBehindMailboxes<BxCanDefect::kPriorityOrder>() > 0);
}

TEST_CASE("bxCAN: the safe stop gets through a full transmit queue", "[unit][app][can][bxcan]") {
  CHECK(SafeStopThroughFullQueue<BxCanDefect::kNone>() == 0);
  CHECK(SafeStopThroughFullQueue<BxCanDefect::kPriorityOrder>() > 0);
  CHECK(SafeStopThroughFullQueue<BxCanDefect::kFifoNotReleased>() > 0);
}

TEST_CASE("bxCAN: a real bus-off, the loop's recovery after its hold-off, the bus back",
          "[unit][app][can][bxcan]") {
  CHECK(LoopRecoversFromBusOff<BxCanDefect::kNone>() == 0);
  CHECK(LoopRecoversFromBusOff<BxCanDefect::kBusOffHidden>() > 0);
}
