// SPDX-License-Identifier: MIT
// The conformance suite (can_conformance.hpp) as Catch2 test cases: the check adapter and the
// list of cases, shared by the host backends' test and the SocketCAN one.
#pragma once

#include <catch2/catch.hpp>

#include "exo/hal/testing/can_conformance.hpp"

namespace exo::hal::conformance {

struct CatchCheck {
  void operator()(bool passed, const char* what, int line) const {
    INFO("can_conformance.hpp:" << line << ": " << what);
    CHECK(passed);
  }
};

}  // namespace exo::hal::conformance

// CASE(title, function) once per case of the suite.
#define EXO_CAN_CONFORMANCE_CASES(CASE)                                                  \
  CASE("frames reach the other nodes, not the sender", DeliversToOthersNotSender)        \
  CASE("invalid frames are refused and counted", RefusesInvalidFrames)                   \
  CASE("extended, remote and empty frames arrive intact", CarriesEveryFrameKind)         \
  CASE("frames arrive in order with non-decreasing timestamps", KeepsOrderAndTimestamps) \
  CASE("acceptance filters pass only what they match", FiltersPassOnlyWhatTheyMatch)     \
  CASE("receive honours its absolute deadline", HonoursTheDeadline)                      \
  CASE("a bus taken down reports bus-off, and works again when it is back",              \
       ReportsBusOffAndRecovers)
