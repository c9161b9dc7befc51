// SPDX-License-Identifier: MIT
// The SLCAN controller behind the MCU backend, on a UART that takes one byte at a time: a burst
// longer than its line buffers leaves in order, byte-exact, through the transmit interrupt; the
// lines that arrive become frames, filtered, and a malformed line is counted and dropped.
#include "exo/hal/slcan_controller.hpp"

#include <catch2/catch.hpp>
#include <deque>
#include <string>

using exo::Status;
using exo::hal::CanFrame;

namespace {

// A UART with a one-byte transmit register and a receive register the peer fills.
struct FakeUart {
  std::string wire_out;         // what the peer has read
  std::deque<std::uint8_t> rx;  // what the peer has sent, not yet read by the controller
  bool tx_full = false;
  std::uint8_t tx_register = 0;
  bool tx_interrupt = false;
  bool TryWrite(std::uint8_t byte) {
    if (tx_full) return false;
    tx_register = byte;
    tx_full = true;
    return true;
  }
  bool TxDone() const { return !tx_full; }
  bool TryRead(std::uint8_t* byte) {
    if (rx.empty()) return false;
    *byte = rx.front();
    rx.pop_front();
    return true;
  }
  void SetTxInterrupt(bool on) { tx_interrupt = on; }
};

FakeUart* g_uart = nullptr;
exo::hal::VirtualClock* g_clock = nullptr;
void (*g_tx_isr)() = nullptr;
void (*g_rx_isr)() = nullptr;

// The core: WFI lets one byte time pass (10 bits at 1 Mbaud), or less if the deadline's timer
// comes first; the peer reads the transmit register, and the interrupts fire.
struct FakeCore {
  static std::uint32_t Mask() { return 0; }
  static void Restore(std::uint32_t) {}
  static void Wait(std::uint64_t deadline_us) {
    const std::uint64_t now_us = g_clock->NowMicros();
    g_clock->Advance(
        deadline_us <= now_us ? 0 : (deadline_us - now_us < 10 ? deadline_us - now_us : 10));
    if (g_uart->tx_full) {
      g_uart->wire_out.push_back(static_cast<char>(g_uart->tx_register));
      g_uart->tx_full = false;
      if (g_uart->tx_interrupt) g_tx_isr();
    }
    if (!g_uart->rx.empty()) g_rx_isr();
  }
};

using Controller = exo::hal::SlcanController<FakeUart, FakeCore>;

struct Node {
  FakeUart uart;
  exo::hal::VirtualClock clock;
  Controller controller{&uart, &clock};
  exo::hal::McuCanBus<16> bus{&controller, &clock};
  static Node* current;
  Node() {
    controller.Attach(&bus);
    current = this;
    g_uart = &uart;
    g_clock = &clock;
    g_tx_isr = [] { current->controller.OnUartTxIsr(); };
    g_rx_isr = [] { current->controller.OnUartRxIsr(); };
  }
};
Node* Node::current = nullptr;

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

}  // namespace

TEST_CASE("SLCAN controller: a burst longer than its line buffers leaves in order, byte-exact",
          "[unit][can][hal]") {
  Node node;
  std::string expected;
  for (int k = 0; k < 8; ++k) {  // three line buffers, five frames in the backend's queue
    const CanFrame f =
        Frame(0x100 + static_cast<std::uint32_t>(k), static_cast<std::uint8_t>(k), 0xA0);
    REQUIRE(node.bus.Send(f) == Status::kOk);
    expected += Line(f);
  }
  CHECK(node.bus.tx_queued() == 5);
  REQUIRE(node.bus.Flush(node.clock.NowMicros() + 100000) == Status::kOk);
  CHECK(node.uart.wire_out == expected);
  CHECK(node.controller.TransmitIdle());
  CHECK_FALSE(node.uart.tx_interrupt);  // off once nothing waits
  CHECK(node.bus.counters().tx_overruns == 0);
}

TEST_CASE("SLCAN controller: received lines become frames, filtered; bad lines are counted",
          "[unit][can][hal]") {
  Node node;
  const exo::hal::CanFilter only_0x123{0x123, 0x7FF, false};
  REQUIRE(node.bus.SetFilters(&only_0x123, 1) == Status::kOk);
  const std::string text = "t1233112233\rt12G1FF\rt4560\r\rt1231AB\r";
  node.uart.rx.assign(text.begin(), text.end());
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
