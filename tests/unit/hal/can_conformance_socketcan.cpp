// SPDX-License-Identifier: MIT
// The CAN bus contract (can_conformance.hpp) on the SocketCAN backend: two raw sockets on one vcan
// interface (EXO_CONFORMANCE_IF, default vcan0). Needs the interface and root (the bus-off case
// takes the link down and up with ip); the hil suite runs it, natively or inside user-mode Linux.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <string>

#include "can_conformance.hpp"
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

struct CatchCheck {
  void operator()(bool passed, const char* what, int line) const {
    INFO("can_conformance.hpp:" << line << ": " << what);
    CHECK(passed);
  }
};

}  // namespace

#define EXO_CONFORMANCE_CASE(name, function)               \
  TEST_CASE("socketcan: " name, "[hil][can][hal]") {       \
    SocketCanHarness harness;                              \
    exo::hal::conformance::function(harness, CatchCheck{}); \
  }

EXO_CONFORMANCE_CASE("frames reach the other nodes, not the sender", DeliversToOthersNotSender)
EXO_CONFORMANCE_CASE("invalid frames are refused and counted", RefusesInvalidFrames)
EXO_CONFORMANCE_CASE("extended, remote and empty frames arrive intact", CarriesEveryFrameKind)
EXO_CONFORMANCE_CASE("frames arrive in order with non-decreasing timestamps", KeepsOrderAndTimestamps)
EXO_CONFORMANCE_CASE("acceptance filters pass only what they match", FiltersPassOnlyWhatTheyMatch)
EXO_CONFORMANCE_CASE("receive honours its absolute deadline", HonoursTheDeadline)
EXO_CONFORMANCE_CASE("a bus taken down reports bus-off, and works again when it is back", ReportsBusOffAndRecovers)
