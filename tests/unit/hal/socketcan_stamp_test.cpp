// SPDX-License-Identifier: MIT
// SocketCAN's receive stamps on the loop clock's timeline (socketcan_bus.hpp): the kernel stamps
// on CLOCK_REALTIME, the loop and its send times run on CLOCK_MONOTONIC, and the check that
// refuses a reply stamped before its command left compares the two. No socket needed: the stamp
// the kernel would give is made from CLOCK_REALTIME here.
#include <catch2/catch.hpp>
#include <cstdint>
#include <ctime>

#include "exo/hal/host_clock.hpp"
#include "exo/hal/socketcan_bus.hpp"

namespace {

std::uint64_t RealtimeNowNs() {
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  return static_cast<std::uint64_t>(now.tv_sec) * 1000000000ULL +
         static_cast<std::uint64_t>(now.tv_nsec);
}

constexpr std::uint64_t kSecondNs = 1000000000ULL;

}  // namespace

// Ordering only, with a second's margin either way: a frame that reached the kernel a second
// before the command left reads as before it, one a second after as after it.
TEST_CASE("socketcan: a kernel stamp lands on the monotonic clock's timeline", "[unit][hal]") {
  const std::uint64_t arrived_before = RealtimeNowNs() - kSecondNs;
  const std::uint64_t arrives_after = RealtimeNowNs() + kSecondNs;
  const std::int64_t offset = exo::hal::MonotonicMinusRealtimeNs();
  const std::uint64_t command_left_ns = exo::hal::MonotonicMicros() * 1000ULL;
  const std::uint64_t before = exo::hal::KernelStampOnMonotonicNs(arrived_before, offset);
  const std::uint64_t after = exo::hal::KernelStampOnMonotonicNs(arrives_after, offset);
  INFO("command left at " << command_left_ns << " ns; stamps " << before << ", " << after);
  CHECK(before < command_left_ns);
  CHECK(before > command_left_ns - 2 * kSecondNs);
  CHECK(after > command_left_ns);
  CHECK(after < command_left_ns + 2 * kSecondNs);
}

TEST_CASE("socketcan: the stamp conversion keeps no-stamp and clamps at the origin",
          "[unit][hal]") {
  CHECK(exo::hal::KernelStampOnMonotonicNs(0, 12345) == 0);  // no stamp stays "not known"
  CHECK(exo::hal::KernelStampOnMonotonicNs(1000, 500) == 1500);
  CHECK(exo::hal::KernelStampOnMonotonicNs(1000, -400) == 600);
  CHECK(exo::hal::KernelStampOnMonotonicNs(5, -10) == 1);  // before the origin: earliest known
}
