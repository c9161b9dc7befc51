// SPDX-License-Identifier: MIT
// The SLCAN controller behind the MCU backend, on a UART that takes one byte at a time and raises
// its transmit interrupt only on the full-to-empty edge while it is enabled (fake_uart.hpp): a
// burst longer than its line buffers leaves in order, byte-exact, through the transmit interrupt,
// whenever the byte leaves (at the write, before the interrupt is enabled, or a byte time later);
// the lines that arrive become frames, filtered, and a malformed line is counted and dropped.
#include "exo/hal/slcan_controller.hpp"

#include <catch2/catch.hpp>
#include <string>

#include "exo/hal/testing/fake_uart.hpp"

using exo::Status;
using exo::hal::CanFrame;
using exo::hal::testing::FakeNvic;
using exo::hal::testing::FakeUart;
using exo::hal::testing::FakeUartCore;

namespace {

using Controller = exo::hal::SlcanController<FakeUart, FakeUartCore>;

struct Node {
  FakeNvic nvic;
  FakeUart uart;
  exo::hal::VirtualClock clock;
  Controller controller{&uart, &clock};
  exo::hal::McuCanBus<16> bus{&controller, &clock};
  explicit Node(FakeUart::Drain drain = FakeUart::Drain::kInWait) {
    uart.Connect(&nvic);
    uart.SetDrain(drain);
    controller.Attach(&bus);
    nvic.Attach(
        FakeUart::kTxIrq, [](void* c) { static_cast<Controller*>(c)->OnUartTxIsr(); }, &controller);
    nvic.Attach(
        FakeUart::kRxIrq, [](void* c) { static_cast<Controller*>(c)->OnUartRxIsr(); }, &controller);
    FakeUartCore::nvic = &nvic;
    FakeUartCore::uart = &uart;
    FakeUartCore::clock = &clock;
  }
  std::string wire() const {
    return std::string(uart.wire(), static_cast<std::size_t>(uart.wire_length()));
  }
};

std::string Line(const CanFrame& f) {
  char text[exo::hal::kSlcanMaxLine];
  return std::string(text, static_cast<std::size_t>(exo::hal::EncodeSlcan(f, text, sizeof text)));
}

CanFrame Frame(std::uint32_t id, std::uint8_t dlc, std::uint8_t fill) {
  CanFrame f;
  f.id = id;
  f.dlc = dlc;
  f.data.fill(fill);
  return f;
}

const char* DrainName(FakeUart::Drain drain) {
  switch (drain) {
    case FakeUart::Drain::kInWait:
      return "a byte time later";
    case FakeUart::Drain::kOnWrite:
      return "inside the write";
    case FakeUart::Drain::kBeforeInterruptEnable:
      return "before the interrupt enable";
  }
  return "?";
}

}  // namespace

TEST_CASE("fake UART: the transmit interrupt comes on the edge only while enabled, masks mask",
          "[unit][can][hal]") {
  FakeNvic nvic;
  FakeUart uart;
  uart.Connect(&nvic);
  int runs = 0;
  nvic.Attach(
      FakeUart::kTxIrq, [](void* c) { ++*static_cast<int*>(c); }, &runs);
  REQUIRE(uart.TryWrite('a'));
  CHECK_FALSE(uart.TryWrite('b'));  // one byte of buffer
  uart.ByteTime();                  // the edge, interrupt disabled
  uart.SetTxInterrupt(true);        // enabling on an empty buffer raises nothing
  CHECK(runs == 0);
  REQUIRE(uart.TryWrite('c'));
  const std::uint32_t previous = nvic.Mask();
  uart.ByteTime();  // the edge while masked: pending
  CHECK(runs == 0);
  CHECK(nvic.any_pending());
  nvic.Restore(previous);
  CHECK(runs == 1);
  CHECK(std::string(uart.wire(), 2) == "ac");
}

TEST_CASE("SLCAN controller: a burst longer than its line buffers leaves in order, byte-exact",
          "[unit][can][hal]") {
  const FakeUart::Drain drain = GENERATE(FakeUart::Drain::kInWait, FakeUart::Drain::kOnWrite,
                                         FakeUart::Drain::kBeforeInterruptEnable);
  INFO("the byte leaves " << DrainName(drain));
  Node node(drain);
  std::string expected;
  for (int k = 0; k < 8; ++k) {  // three line buffers, then the backend's queue
    const CanFrame f =
        Frame(0x100 + static_cast<std::uint32_t>(k), static_cast<std::uint8_t>(k), 0xA0);
    REQUIRE(node.bus.Send(f) == Status::kOk);
    expected += Line(f);
  }
  if (drain != FakeUart::Drain::kOnWrite) CHECK(node.bus.tx_queued() == 5);
  REQUIRE(node.bus.Flush(node.clock.NowMicros() + 100000) == Status::kOk);
  CHECK(node.wire() == expected);
  // After an idle spell (the last byte of the burst may still be in the buffer): a single line.
  node.clock.Advance(1000);
  const CanFrame late = Frame(0x7FF, 2, 0x5A);
  REQUIRE(node.bus.Send(late) == Status::kOk);
  REQUIRE(node.bus.Flush(node.clock.NowMicros() + 100000) == Status::kOk);
  expected += Line(late);
  for (int k = 0; k < 2; ++k) FakeUartCore::Wait(node.clock.NowMicros() + 100);  // the last byte
  CHECK(node.wire() == expected);
  CHECK(node.controller.TransmitIdle());
  CHECK_FALSE(node.uart.tx_interrupt());  // off once nothing waits
  CHECK_FALSE(node.nvic.masked());
  CHECK(node.bus.counters().tx_overruns == 0);
}

TEST_CASE("SLCAN controller: received lines become frames, filtered; bad lines are counted",
          "[unit][can][hal]") {
  Node node;
  const exo::hal::CanFilter only_0x123{0x123, 0x7FF, false};
  REQUIRE(node.bus.SetFilters(&only_0x123, 1) == Status::kOk);
  const std::string text = "t1233112233\rt12G1FF\rt4560\r\rt1231AB\r";
  node.uart.Inject(text.data(), static_cast<int>(text.size()));
  CanFrame got;
  REQUIRE(node.bus.Receive(&got, node.clock.NowMicros() + 1000) == Status::kOk);
  CHECK(got.id == 0x123);
  CHECK(got.dlc == 3);
  CHECK(got.data[2] == 0x33);
  REQUIRE(node.bus.Receive(&got, node.clock.NowMicros() + 1000) == Status::kOk);
  CHECK(got.dlc == 1);
  CHECK(got.data[0] == 0xAB);
  CHECK(node.bus.Receive(&got, node.clock.NowMicros() + 1000) ==
        Status::kTimeout);  // 0x456 filtered
  CHECK(node.controller.malformed_lines() == 1);
}
