// SPDX-License-Identifier: MIT
// The CAN bus contract, run against the in-memory backend (the SocketCAN backend runs the same
// cases inside the hil suite, where a vcan interface exists).
#include <catch2/catch.hpp>

#include "exo/hal/loopback_can.hpp"

using exo::Status;
using exo::hal::CanFilter;
using exo::hal::CanFrame;

namespace {
CanFrame Frame(std::uint32_t id, std::uint8_t dlc, std::uint8_t fill = 0) {
  CanFrame f;
  f.id = id;
  f.dlc = dlc;
  f.data.fill(fill);
  return f;
}
}  // namespace

TEST_CASE("frames reach the other nodes, not the sender", "[unit][can][hal]") {
  exo::hal::LoopbackMedium medium;
  exo::hal::LoopbackNode a(&medium), b(&medium), c(&medium);
  REQUIRE(medium.Attach(&a) == Status::kOk);
  REQUIRE(medium.Attach(&b) == Status::kOk);
  REQUIRE(medium.Attach(&c) == Status::kOk);
  REQUIRE(a.Send(Frame(0x123, 3, 0xAB)) == Status::kOk);
  CanFrame got;
  CHECK(a.Receive(&got, 0) == Status::kTimeout);
  REQUIRE(b.Receive(&got, 0) == Status::kOk);
  CHECK(got.id == 0x123);
  CHECK(got.dlc == 3);
  CHECK(got.data[2] == 0xAB);
  REQUIRE(c.Receive(&got, 0) == Status::kOk);
  CHECK(b.Receive(&got, 0) == Status::kTimeout);
  CHECK(a.counters().tx_frames == 1);
  CHECK(b.counters().rx_frames == 1);
}

TEST_CASE("invalid frames are refused and counted", "[unit][can][hal]") {
  exo::hal::LoopbackMedium medium;
  exo::hal::LoopbackNode a(&medium), b(&medium);
  REQUIRE(medium.Attach(&a) == Status::kOk);
  REQUIRE(medium.Attach(&b) == Status::kOk);
  CHECK(a.Send(Frame(0x123, 9)) == Status::kInvalidArgument);
  CHECK(a.Send(Frame(0x800, 1)) == Status::kInvalidArgument);  // 12 bits in a standard ID
  CanFrame extended = Frame(0x1ABCDEF, 1);
  extended.extended = true;
  CHECK(a.Send(extended) == Status::kOk);
  CHECK(a.counters().tx_rejected == 2);
  CanFrame got;
  REQUIRE(b.Receive(&got, 0) == Status::kOk);
  CHECK(got.extended);
}

TEST_CASE("acceptance filters pass only what they match", "[unit][can][hal]") {
  exo::hal::LoopbackMedium medium;
  exo::hal::LoopbackNode a(&medium), b(&medium);
  REQUIRE(medium.Attach(&a) == Status::kOk);
  REQUIRE(medium.Attach(&b) == Status::kOk);
  const CanFilter filters[] = {{0x000, 0x7FF, false}, {0x000, 0x7F0, false}};  // 0x000, 0x00x
  REQUIRE(b.SetFilters(filters, 2) == Status::kOk);
  for (const std::uint32_t id : {0x000U, 0x001U, 0x00FU, 0x010U, 0x064U, 0x080U}) {
    REQUIRE(a.Send(Frame(id, 1)) == Status::kOk);
  }
  CanFrame got;
  int received = 0;
  while (b.Receive(&got, 0) == Status::kOk) {
    CHECK(got.id < 0x010);
    ++received;
  }
  CHECK(received == 3);
  CHECK(b.counters().rx_filtered == 3);
  CanFilter too_many[exo::hal::CanBus::kMaxFilters + 1] = {};
  CHECK(b.SetFilters(too_many, exo::hal::CanBus::kMaxFilters + 1) == Status::kCapacityExceeded);
  const CanFilter bad{0x800, 0x7FF, false};
  CHECK(b.SetFilters(&bad, 1) == Status::kInvalidArgument);
}

TEST_CASE("a full queue drops and counts, a bus taken down reports bus-off", "[unit][can][hal]") {
  exo::hal::LoopbackMedium medium;
  exo::hal::LoopbackNode a(&medium), b(&medium);
  REQUIRE(medium.Attach(&a) == Status::kOk);
  REQUIRE(medium.Attach(&b) == Status::kOk);
  for (int k = 0; k < exo::hal::LoopbackNode::kQueueCapacity + 5; ++k) {
    REQUIRE(a.Send(Frame(0x100, 1, static_cast<std::uint8_t>(k))) == Status::kOk);
  }
  CHECK(b.counters().rx_overruns == 5);
  CanFrame got;
  REQUIRE(b.Receive(&got, 0) == Status::kOk);
  CHECK(got.data[0] == 0);  // first in, first out
  medium.SetDown(true);
  CHECK(a.Send(Frame(0x100, 1)) == Status::kBusOff);
  CHECK(a.counters().bus_off);
  b.Clear();
  CHECK(b.Receive(&got, 0) == Status::kBusOff);
  exo::hal::LoopbackNode extra1(&medium), extra2(&medium), extra3(&medium);
  REQUIRE(medium.Attach(&extra1) == Status::kOk);
  REQUIRE(medium.Attach(&extra2) == Status::kOk);
  CHECK(medium.Attach(&extra3) == Status::kCapacityExceeded);
}

TEST_CASE("a synchronous handler answers within the sender's call", "[unit][can][hal]") {
  struct Echo final : exo::hal::FrameHandler {
    exo::hal::LoopbackNode* node = nullptr;
    void OnFrame(const CanFrame& f) override {
      CanFrame reply = f;
      reply.id = f.id + 1;
      (void)node->Send(reply);
    }
  } echo;
  exo::hal::LoopbackMedium medium;
  exo::hal::LoopbackNode host(&medium), device(&medium, &echo);
  echo.node = &device;
  REQUIRE(medium.Attach(&host) == Status::kOk);
  REQUIRE(medium.Attach(&device) == Status::kOk);
  REQUIRE(host.Send(Frame(0x10, 2, 7)) == Status::kOk);
  CanFrame got;
  REQUIRE(host.Receive(&got, 0) == Status::kOk);
  CHECK(got.id == 0x11);
  CHECK(got.data[1] == 7);
}
