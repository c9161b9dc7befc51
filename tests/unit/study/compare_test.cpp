// SPDX-License-Identifier: MIT
// exo-study compare: frames compared bus by bus up to the SYNC of the tick asked for, a
// difference in an MIT command's torque field alone told apart (with its size in LSB) from any
// other, and metrics compared relative to the second run.
#include "compare.hpp"

#include <catch2/catch.hpp>
#include <fstream>
#include <string>

namespace {

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = "/tmp/exo-compare-test-" + name;
  std::ofstream(path) << text;
  return path;
}

// Two ticks on two buses: SYNC, then a command per bus (motor 1 on vcan0, motor 4 on vcan1).
const std::string kRun =
    "(0.000000) vcan0 080#00\n(0.000000) vcan1 080#00\n"
    "(0.000100) vcan0 001#7FFF7FF000000811\n(0.000100) vcan1 004#7FFF7FF0000007FB\n"
    "(0.001000) vcan0 080#01\n(0.001000) vcan1 080#01\n"
    "(0.001100) vcan0 001#7FFF7FF000000815\n(0.001100) vcan1 004#7FFF7FF0000007FD\n";

}  // namespace

TEST_CASE("compare: identical runs, whatever the timestamps and the interleaving of buses",
          "[compare]") {
  std::string shuffled =
      "(5.0) vcan1 080#00\n(5.0) vcan0 080#00\n(5.1) vcan1 004#7FFF7FF0000007FB\n"
      "(5.1) vcan0 001#7FFF7FF000000811\n(6.0) vcan0 080#01\n(6.0) vcan0 001#7FFF7FF000000815\n"
      "(6.0) vcan1 080#01\n(6.1) vcan1 004#7FFF7FF0000007FD\n";
  const auto r = exo::study::CompareFrames(Write("a", kRun), Write("b", shuffled), 2);
  CHECK(r.frames == 8);
  CHECK(r.equal == 8);
  CHECK(r.first_differences.empty());
}

TEST_CASE("compare: a torque-field difference is counted in LSB, anything else apart",
          "[compare]") {
  std::string other = kRun;
  other.replace(other.find("000000815"), 9, "000000818");         // torque +3 LSB, tick 1
  other.replace(other.find("7FF0000007FB"), 12, "7FF1000007FB");  // kd changed, tick 0
  const auto r = exo::study::CompareFrames(Write("a", kRun), Write("c", other), 2);
  CHECK(r.frames == 8);
  CHECK(r.equal == 6);
  CHECK(r.torque_only == 1);
  CHECK(r.max_torque_lsb == 3);
  CHECK(r.other == 1);
  REQUIRE(r.first_differences.size() == 2);
}

TEST_CASE("compare: only the ticks asked for; a missing frame is a difference", "[compare]") {
  std::string shorter = kRun.substr(0, kRun.rfind("(0.001100) vcan1"));
  const auto one_tick = exo::study::CompareFrames(Write("a", kRun), Write("d", shorter), 1);
  CHECK(one_tick.frames == 4);
  CHECK(one_tick.equal == 4);
  const auto two_ticks = exo::study::CompareFrames(Write("a", kRun), Write("d", shorter), 2);
  CHECK(two_ticks.other == 1);
  CHECK_THROWS_WITH(exo::study::CompareFrames(Write("a", kRun), Write("e", "garbage\n"), 1),
                    Catch::Contains("exo-compare-test-e:1"));
}

TEST_CASE("compare: metrics relative to the second run; a missing key names its file",
          "[compare]") {
  const auto a = Write("m1", R"({"ise": 1.01, "ce": 2.0})");
  const auto b = Write("m2", R"({"ise": 1.0, "ce": 2.0})");
  const auto d = exo::study::CompareMetrics(a, b, {"ise", "ce"});
  REQUIRE(d.size() == 2);
  CHECK(d[0].relative == Approx(0.01));
  CHECK(d[1].relative == 0.0);
  CHECK_THROWS_WITH(exo::study::CompareMetrics(a, b, {"peak"}),
                    Catch::Contains("exo-compare-test-m1"));
}
