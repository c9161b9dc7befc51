// SPDX-License-Identifier: MIT
// The CAN bus contract (can_conformance.hpp) on the SocketCAN backend: two raw sockets on one vcan
// interface (EXO_CONFORMANCE_IF, default vcan0). Needs the interface and root (the bus-off case
// takes the link down and up with ip); the hil suite runs it, natively or inside user-mode Linux.
#include <cstdlib>
#include <string>

#include "can_conformance_catch.hpp"
#include "exo/hal/host_clock.hpp"
#include "exo/hal/socketcan_bus.hpp"

namespace {

std::string InterfaceName() {
  const char* name = std::getenv("EXO_CONFORMANCE_IF");
  return name != nullptr ? name : "vcan0";
}

class SocketCanHarness {
 public:
  static constexpr bool kWaitsForDeadline = true;
  static constexpr bool kCountsFilteredFrames = false;  // the kernel filters

  SocketCanHarness() {
    REQUIRE(a_.Open(InterfaceName().c_str()) == exo::Status::kOk);
    REQUIRE(b_.Open(InterfaceName().c_str()) == exo::Status::kOk);
  }
  exo::hal::CanBus& sender() { return a_; }
  exo::hal::CanBus& receiver() { return b_; }
  std::uint64_t NowMicros() { return exo::hal::MonotonicMicros(); }
  void SetBusDown(bool down) {
    const std::string command = "ip link set " + InterfaceName() + (down ? " down" : " up");
    REQUIRE(std::system(command.c_str()) == 0);
  }

 private:
  exo::hal::SocketCanBus a_, b_;
};

}  // namespace

#define EXO_CONFORMANCE_CASE(name, function)                                       \
  TEST_CASE("socketcan: " name, "[hil][can][hal]") {                               \
    SocketCanHarness harness;                                                      \
    exo::hal::conformance::function(harness, exo::hal::conformance::CatchCheck{}); \
  }

EXO_CAN_CONFORMANCE_CASES(EXO_CONFORMANCE_CASE)
