// SPDX-License-Identifier: MIT
// The bxCAN driver on the register model: the CanBus contract (can_conformance.hpp) and the MCU
// backend's cases (full transmit queue, order behind three mailboxes, bus-off) with the driver
// between the backend and the cell; then what only the driver does (bit timing, the start's
// bounded handshakes, FIFO overrun, error passive and bus-off from the wire, CAN2's filters in
// CAN1's block). Last, each deliberate defect (BxCanDefect) must make some of these cases fail.
#include <catch2/catch.hpp>
#include <string>

#include "can_conformance_catch.hpp"
#include "exo/hal/testing/bxcan_harness.hpp"

using exo::Status;
using exo::hal::BxCanDefect;
using exo::hal::CanFrame;
using exo::hal::conformance::MakeFrame;
using exo::hal::testing::BxCanHarness;

// 42 MHz APB1 to 1 Mbit/s: 85.71 % (87.5 % is out of reach with 42 quanta a bit).
static_assert(exo::hal::testing::kModelTiming.Btr() == 0x001A0002);
static_assert(exo::hal::testing::kModelTiming.sample_permille() == 857);
static_assert(exo::hal::bxcan::ComputeBitTiming(36000000, 1000000).Btr() == 0x001E0001);
static_assert(!exo::hal::bxcan::ComputeBitTiming(42000000, 1100000).valid());

#define EXO_BXCAN_CONFORMANCE_CASE(name, function)                                 \
  TEST_CASE("bxCAN driver on the model: " name, "[unit][can][bxcan]") {            \
    BxCanHarness<> harness;                                                        \
    REQUIRE(harness.started());                                                    \
    exo::hal::conformance::function(harness, exo::hal::conformance::CatchCheck{}); \
  }

EXO_CAN_CONFORMANCE_CASES(EXO_BXCAN_CONFORMANCE_CASE)

#include "bxcan_cases.hpp"

namespace {
struct CasesCheck {
  void operator()(bool passed, const char* what, int line) const {
    INFO("bxcan_cases.hpp:" << line << ": " << what);
    CHECK(passed);
  }
};
}  // namespace

TEST_CASE("bxCAN driver on the model: the MCU backend's cases", "[unit][can][bxcan]") {
  const CasesCheck check;
  SECTION("a full transmit queue refuses and counts, and loses nothing it took") {
    exo::hal::testing::bxcan_cases::FullTransmitQueue<BxCanDefect::kNone>(check);
  }
  SECTION("frames to each motor arrive in the order sent") {
    exo::hal::testing::bxcan_cases::OrderPerMotor<BxCanDefect::kNone>(check);
  }
  SECTION("a FIFO that overruns is counted, its three oldest frames kept") {
    exo::hal::testing::bxcan_cases::FifoOverrun<BxCanDefect::kNone>(check);
  }
  SECTION("a shorted wire: error passive, then bus-off, reported; queued frames dropped") {
    exo::hal::testing::bxcan_cases::ShortedWire<BxCanDefect::kNone>(check);
  }
}

TEST_CASE("bxCAN driver: the start's handshakes are bounded and report a cell that never answers",
          "[unit][can][bxcan]") {
  // QEMU's netduinoplus2: the CAN cells read 0 and drop writes, so INAK never rises.
  struct DeadCell {
    std::uint32_t Read(std::uint32_t) const { return 0; }
    void Write(std::uint32_t, std::uint32_t) {}
  } dead;
  struct Platform final : exo::hal::BxCanPlatform {
    exo::hal::VirtualClock clock;
    std::uint32_t MaskInterrupts() override { return 0; }
    void UnmaskInterrupts(std::uint32_t) override {}
    void WaitForInterrupt(std::uint64_t) override {}
    std::uint64_t NowMicros() override { return clock.NowMicros(); }
    void Relax() override { clock.Advance(1); }
  } platform;
  exo::hal::BxCanController<DeadCell> driver(&dead, &dead, &platform, exo::hal::BxCanConfig{});
  CHECK(driver.Start() == Status::kTimeout);
  CHECK(platform.clock.NowMicros() == 10000);  // the 10 ms bound, not the poll count
  CHECK(driver.handshake_timeouts() == 1);
  // A wire held dominant: init is entered, normal mode never (11 recessive bits never come).
  exo::hal::VirtualClock clock;
  exo::hal::testing::BxCanWire wire{&clock};
  exo::hal::testing::BxCanNode<> node{&wire, &clock, {exo::hal::testing::kModelTiming.Btr()}};
  wire.SetDominant(true);
  CHECK(node.driver().Start() == Status::kTimeout);
  CHECK((node.model().Read(exo::hal::bxcan::kMsr) & exo::hal::bxcan::kMsrInak) != 0);
}

TEST_CASE("bxCAN driver: CAN2 takes its filter banks from CAN1's block, from CAN2SB",
          "[unit][can][bxcan]") {
  exo::hal::VirtualClock clock;
  exo::hal::testing::BxCanWire wire{&clock};
  const std::uint32_t btr = exo::hal::testing::kModelTiming.Btr();
  exo::hal::testing::BxCanNode<> peer{&wire, &clock, {btr, 0, 14, true}};
  // One chip: CAN1 on a second wire, CAN2 on this one, sharing CAN1's filter block.
  exo::hal::testing::BxCanWire other{&clock};
  exo::hal::testing::BxCanNode<> can1{&other, &clock, {btr, 0, 14, true}};
  exo::hal::testing::BxCanModel can2_cell{&can1.model()};
  wire.Attach(&can2_cell);
  struct Core final : exo::hal::BxCanPlatform {
    exo::hal::testing::BxCanWire* wire;
    exo::hal::VirtualClock* clock;
    std::uint32_t MaskInterrupts() override { return 0; }
    void UnmaskInterrupts(std::uint32_t) override {}
    void WaitForInterrupt(std::uint64_t deadline_us) override { wire->Run(deadline_us); }
    std::uint64_t NowMicros() override { return clock->NowMicros(); }
    void Relax() override { wire->Run(clock->NowMicros() + 1); }
  } core;
  core.wire = &wire;
  core.clock = &clock;
  exo::hal::BxCanController<exo::hal::testing::BxCanModel> can2(&can2_cell, &can1.model(), &core,
                                                                {btr, 14, 14, false});
  REQUIRE(peer.driver().Start() == Status::kOk);
  REQUIRE(can1.driver().Start() == Status::kOk);
  REQUIRE(can2.Start() == Status::kOk);
  const exo::hal::CanFilter only{0x11, 0x7FF, false};
  REQUIRE(can2.ConfigureFilters(&only, 1) == Status::kOk);
  namespace bx = exo::hal::bxcan;
  CHECK((can1.model().Read(bx::kFa1r) & (1U << 14)) != 0);  // bank 14, CAN2's first
  CHECK((can1.model().Read(bx::kFa1r) & 1U) != 0);          // CAN1's accept-all untouched
  CHECK(((can1.model().Read(bx::kFmr) >> 8) & 0x3F) == 14);
  REQUIRE(peer.bus().Send(MakeFrame(0x10, 1)) == Status::kOk);
  REQUIRE(peer.bus().Send(MakeFrame(0x11, 1)) == Status::kOk);
  wire.Run(clock.NowMicros() + 1000);
  CHECK(can2_cell.Read(bx::kRf0r) == 1);
  CHECK((can2_cell.Read(bx::RxFifo(0)) >> 21) == 0x11);
}

TEST_CASE("bxCAN driver: error counters are readable, error passive is reported once",
          "[unit][can][bxcan]") {
  BxCanHarness<> h;
  REQUIRE(h.started());
  h.node_b().model().Write(exo::hal::bxcan::kMcr, exo::hal::bxcan::kMcrInrq);  // no ACK now
  REQUIRE(h.sender().Send(MakeFrame(0x1, 1)) == Status::kOk);
  CHECK(h.sender().Flush(h.NowMicros() + 20000) == Status::kTimeout);
  CHECK(h.node_a().driver().tec() == 128);
  CHECK(h.node_a().driver().error_passive());
  CHECK(!h.node_a().driver().bus_off());
  CHECK(h.sender().counters().error_frames == 1);
}

namespace {

template <BxCanDefect kDefect>
int Failures(void (*run)(const exo::hal::testing::bxcan_cases::CountingCheck&)) {
  int failures = 0;
  int line = 0;
  run({&failures, &line});
  INFO("first failed expectation at line " << line);
  return failures;
}

template <BxCanDefect kDefect>
struct Suite {
  using Check = exo::hal::testing::bxcan_cases::CountingCheck;
  using H = BxCanHarness<kDefect>;
  static void Order(const Check& c) {
    H h;
    exo::hal::conformance::KeepsOrderAndTimestamps(h, c);
  }
  static void Kinds(const Check& c) {
    H h;
    exo::hal::conformance::CarriesEveryFrameKind(h, c);
  }
  static void BusOff(const Check& c) {
    H h;
    exo::hal::conformance::ReportsBusOffAndRecovers(h, c);
  }
  static void Motors(const Check& c) { exo::hal::testing::bxcan_cases::OrderPerMotor<kDefect>(c); }
  static void Overrun(const Check& c) { exo::hal::testing::bxcan_cases::FifoOverrun<kDefect>(c); }
  static void Shorted(const Check& c) { exo::hal::testing::bxcan_cases::ShortedWire<kDefect>(c); }
  static void Queue(const Check& c) {
    exo::hal::testing::bxcan_cases::FullTransmitQueue<kDefect>(c);
  }
};

}  // namespace

TEST_CASE("bxCAN driver: each deliberate defect fails the cases that guard against it",
          "[unit][can][bxcan]") {
  SECTION("the driver itself fails none of them") {
    using S = Suite<BxCanDefect::kNone>;
    for (auto run : {S::Order, S::Kinds, S::BusOff, S::Motors, S::Overrun, S::Shorted, S::Queue}) {
      CHECK(Failures<BxCanDefect::kNone>(run) == 0);
    }
  }
  SECTION("TXFP = 0 (the mailboxes by ID priority): frames to a motor overtake each other") {
    using S = Suite<BxCanDefect::kPriorityOrder>;
    CHECK(Failures<BxCanDefect::kPriorityOrder>(S::Order) > 0);
    CHECK(Failures<BxCanDefect::kPriorityOrder>(S::Motors) > 0);
  }
  SECTION("a FIFO never released (no RFOM): frames repeat, the FIFO overruns") {
    using S = Suite<BxCanDefect::kFifoNotReleased>;
    CHECK(Failures<BxCanDefect::kFifoNotReleased>(S::Kinds) > 0);
    CHECK(Failures<BxCanDefect::kFifoNotReleased>(S::Overrun) > 0);
    CHECK(Failures<BxCanDefect::kFifoNotReleased>(S::Queue) > 0);
  }
  SECTION("bus-off not reported: Send goes on as if the bus were there") {
    using S = Suite<BxCanDefect::kBusOffHidden>;
    CHECK(Failures<BxCanDefect::kBusOffHidden>(S::BusOff) > 0);
    CHECK(Failures<BxCanDefect::kBusOffHidden>(S::Shorted) > 0);
  }
}
