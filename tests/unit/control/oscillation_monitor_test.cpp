// SPDX-License-Identifier: MIT
// The wearable law's oscillation monitor (firmware/control/oscillation_monitor.hpp) against closed
// forms: a sinusoid's level is the mean of |A sin| = 2 A / pi times the bilinear Butterworth
// high-pass's gain at its frequency, |H| = w^2 / sqrt(1 + w^4) with w = tan(pi f T) / tan(pi fc T);
// a constant has no level; in double, float and Q11.20; and an invalid spec is refused.
#include "exo/control/oscillation_monitor.hpp"

#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <utility>

#include "exo/core/fixed.hpp"

namespace {

using exo::control::OscillationMonitor;
using exo::control::OscillationMonitorSpec;

constexpr double kDt = 1e-3;  // the loop's period [s]
constexpr double kPi = 3.14159265358979323846;

// The bilinear Butterworth high-pass's gain for a joint sampled every `sample_time_s`.
double HighPassGain(double frequency_hz, double corner_hz, double sample_time_s) {
  const double w =
      std::tan(kPi * frequency_hz * sample_time_s) / std::tan(kPi * corner_hz * sample_time_s);
  return w * w / std::sqrt(1.0 + w * w * w * w);
}

// The level's mean over the last 3 000 of 9 000 samples of A sin(2 pi f t) on joint 2 of 3 (the
// others held at zero), each joint sampled every 3 loop periods as its turn comes, and the largest
// level the other joints reached.
template <typename Scalar>
std::pair<double, double> MeanLevel(double amplitude_nm, double frequency_hz, double offset_nm,
                                    const OscillationMonitorSpec& spec = {}) {
  OscillationMonitor<Scalar, 3> monitor;
  REQUIRE(monitor.Configure(spec));
  double sum = 0.0, others = 0.0;
  const int ticks = 9000, averaged = 3000;
  for (int k = 0; k < ticks; ++k) {
    const double s = offset_nm + amplitude_nm * std::sin(2.0 * kPi * frequency_hz * k * 3 * kDt);
    const double level = static_cast<double>(monitor.Update(1, Scalar(s)));
    others = std::max({others, static_cast<double>(monitor.Update(0, Scalar(0))),
                       static_cast<double>(monitor.Update(2, Scalar(0)))});
    if (k >= ticks - averaged) sum += level;
  }
  return {sum / averaged, others};
}

template <typename Scalar>
void CheckClosedForms(double tolerance) {
  for (const double frequency_hz : {3.0, 10.0, 16.0, 25.0, 50.0}) {
    for (const double amplitude_nm : {0.05, 0.5, 5.0}) {
      const auto [level, others] = MeanLevel<Scalar>(amplitude_nm, frequency_hz, 0.0);
      const double expected = 2.0 * amplitude_nm / kPi * HighPassGain(frequency_hz, 10.0, 3 * kDt);
      INFO(frequency_hz << " Hz, " << amplitude_nm << " N m: level " << level << ", expected "
                        << expected);
      CHECK(level == Approx(expected).epsilon(tolerance).margin(2e-5));
      CHECK(others == 0.0);  // the joints are independent
    }
  }
}

}  // namespace

TEST_CASE("oscillation monitor: a sinusoid's level is 2 A / pi times the high-pass's gain",
          "[unit][control][oscillation]") {
  CheckClosedForms<double>(0.01);
  CheckClosedForms<float>(0.01);
  CheckClosedForms<exo::Q20>(0.02);
}

TEST_CASE("oscillation monitor: the start of a motion is a tenth of the cuff mode's level",
          "[unit][control][oscillation]") {
  // What the wearable law relies on (docs/control.md, item 10): a 3 Hz swing of the arm reaches
  // the level at under a tenth of its size, a 16-25 Hz cuff mode at over nine tenths.
  const double mean_abs = 2.0 / kPi;
  CHECK(MeanLevel<double>(1.0, 3.0, 0.0).first < 0.1 * mean_abs);
  CHECK(MeanLevel<double>(1.0, 16.0, 0.0).first > 0.9 * mean_abs);
  CHECK(MeanLevel<double>(1.0, 25.0, 0.0).first > 0.97 * mean_abs);
  // A held push is no oscillation, however large, even from the first sample on.
  CHECK(MeanLevel<double>(0.0, 10.0, 8.0).first == 0.0);
  CHECK(MeanLevel<exo::Q20>(0.0, 10.0, 8.0).first == 0.0);
}

TEST_CASE("oscillation monitor: the first sample after a reset is no step",
          "[unit][control][oscillation]") {
  // A loop that engages with s away from zero: the filter starts as if s had always been there,
  // so only what s does afterwards counts. A step later on does count.
  OscillationMonitor<double, 2> monitor;
  REQUIRE(monitor.Configure(OscillationMonitorSpec{}));
  CHECK(monitor.Update(0, 3.0) == 0.0);
  for (int k = 0; k < 100; ++k) CHECK(monitor.Update(0, 3.0) == 0.0);
  double level = 0.0;
  for (int k = 0; k < 20; ++k) level = std::max(level, monitor.Update(0, 4.0));
  CHECK(level > 0.005);  // a 1 N m step reaches about 0.1 N m at its peak
  monitor.Reset();
  CHECK(monitor.Update(0, 4.0) == 0.0);
}

TEST_CASE("oscillation monitor: the level follows within its time constant and resets",
          "[unit][control][oscillation]") {
  const OscillationMonitorSpec spec;  // the shipped time constant
  OscillationMonitor<double, 1> monitor;
  REQUIRE(monitor.Configure(spec));
  // A 20 Hz burst: after 3 time constants the level is past 90 % of its final value
  // (1 - e^-3 = 95 %, less the high-pass's own start), and after one it is still below 70 %
  // (1 - e^-1 = 63 %): the average is as slow as its spec says.
  const double final_level = 2.0 / kPi * HighPassGain(20.0, spec.corner_hz, kDt);
  const int one_tau = static_cast<int>(spec.time_constant_s / kDt);
  double level = 0.0;
  for (int k = 0; k < 3 * one_tau; ++k) {
    level = monitor.Update(0, std::sin(2.0 * kPi * 20.0 * k * kDt));
    if (k == one_tau - 1) CHECK(level < 0.7 * final_level);
  }
  CHECK(level > 0.9 * final_level);
  CHECK(level < 1.1 * final_level);
  monitor.Reset();
  CHECK(monitor.level_nm(0) == 0.0);
  CHECK(monitor.Update(0, 0.0) == 0.0);  // no memory of the burst
}

TEST_CASE("oscillation monitor: the joints sample in turn, one a period, whatever the steps",
          "[unit][control][oscillation]") {
  // The oracle walks the loop's periods one by one: at each, the joint whose turn it is takes the
  // s its step holds, in a one-joint monitor of its own designed for five periods a sample. The
  // five-joint monitor is stepped over 1-8 periods at a time (skipped ticks) and must agree.
  const OscillationMonitorSpec spec;
  const OscillationMonitorSpec per_joint{spec.corner_hz, spec.time_constant_s,
                                         spec.sample_time_s * 5};
  OscillationMonitor<double, 5> monitor;
  std::array<OscillationMonitor<double, 1>, 5> oracle;
  REQUIRE(monitor.Configure(spec));
  for (auto& o : oracle) REQUIRE(o.Configure(per_joint));
  long period = 0;
  double largest = 0;
  for (int step = 0; step < 3000; ++step) {
    const int periods = 1 + (step * 7 + step / 13) % 8;
    Eigen::Matrix<double, 5, 1> s;
    for (int i = 0; i < 5; ++i) s[i] = std::sin(2.0 * kPi * (14.0 + 2 * i) * period * kDt + i);
    monitor.SampleInTurn(s, periods);
    for (int r = 0; r < periods; ++r, ++period) {
      const int turn = static_cast<int>(period % 5);
      (void)oracle[static_cast<std::size_t>(turn)].Update(0, s[turn]);
    }
    double largest_now = 0;  // the largest level, found by a scan of the oracle's
    for (int i = 0; i < 5; ++i) {
      const double expected = oracle[static_cast<std::size_t>(i)].level_nm(0);
      largest_now = std::max(largest_now, expected);
      REQUIRE(monitor.level_nm(i) == Approx(expected).margin(1e-12));
    }
    REQUIRE(monitor.largest_level_nm() == Approx(largest_now).margin(1e-12));
    largest = std::max(largest, largest_now);
  }
  CHECK(largest > 0.3);  // the oscillations were seen
  CHECK(monitor.next_joint() == static_cast<int>(period % 5));
  // A reset starts the turn at joint 1 again.
  monitor.SampleInTurn(Eigen::Matrix<double, 5, 1>::Zero(), 2);
  CHECK(monitor.next_joint() == static_cast<int>((period + 2) % 5));
  monitor.Reset();
  CHECK(monitor.next_joint() == 0);
  // The filter is designed for a joint's own sampling: five joints at 1 kHz are each sampled at
  // 200 Hz, where a 10 Hz corner is a twentieth of the rate; 45 Hz (past a fifth) is refused for
  // five joints and accepted for one.
  OscillationMonitor<double, 1> single;
  const OscillationMonitorSpec fast{45.0, 0.1, kDt};
  CHECK_FALSE(monitor.Configure(fast));
  CHECK(single.Configure(fast));
}

TEST_CASE("oscillation monitor: an invalid spec is refused", "[unit][control][oscillation]") {
  OscillationMonitor<double, 1> monitor;
  const auto refused = [&](double corner_hz, double time_constant_s, double sample_time_s) {
    return !monitor.Configure(OscillationMonitorSpec{corner_hz, time_constant_s, sample_time_s});
  };
  CHECK(refused(0.0, 0.03, 1e-3));
  CHECK(refused(-5.0, 0.03, 1e-3));
  CHECK(refused(200.0, 0.03, 1e-3));  // past a fifth of the sampling rate
  CHECK(refused(10.0, 1e-4, 1e-3));   // averages over less than a sample
  CHECK(refused(10.0, 0.03, 0.0));
  CHECK(refused(std::nan(""), 0.03, 1e-3));
  CHECK_FALSE(refused(10.0, 0.03, 1e-3));
}

TEST_CASE("oscillation monitor: a non-finite s restarts its joint, not the others' largest level",
          "[unit][control][oscillation]") {
  OscillationMonitor<float, 3> monitor;
  REQUIRE(monitor.Configure(OscillationMonitorSpec{}));
  float level = 0;
  for (int k = 0; k < 900; ++k) {  // joint 2 oscillates at 20 Hz, sampled every 3 ms
    level = monitor.Update(1, std::sin(2.0F * 3.14159265F * 20.0F * k * 3e-3F));
    (void)monitor.Update(0, 0.0F);
  }
  REQUIRE(level > 0.3F);
  // A NaN on joint 1: its level restarts at 0, and the largest is still joint 2's.
  CHECK(monitor.Update(0, std::numeric_limits<float>::quiet_NaN()) == 0.0F);
  CHECK(monitor.largest_level_nm() == monitor.level_nm(1));
  CHECK(monitor.Update(0, 5.0F) == 0.0F);  // primed again: no step from the first sample
  CHECK(monitor.Update(0, 5.0F) == 0.0F);
  // Joint 2's level falls, so the largest is found again by a scan from joint 1: still its.
  for (int k = 0; k < 10; ++k) (void)monitor.Update(1, 0.0F);
  CHECK(monitor.level_nm(1) < level);
  CHECK(monitor.largest_level_nm() == monitor.level_nm(1));
}
