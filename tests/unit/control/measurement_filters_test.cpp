// SPDX-License-Identifier: MIT
// The cuff force's low-pass (firmware/control/measurement_filters.hpp) against closed forms: the
// continuous first-order lag's step response sampled at the ticks, and the variance a first-order
// recursion leaves of white noise; in double, float and Q11.20; and through the feed-forward, where
// it shapes the interaction error e = J^T f_c every law works on.
#include "exo/control/measurement_filters.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "exo/control/feedforward.hpp"
#include "exo/core/fixed.hpp"
#include "exo/model/exo_model.hpp"

namespace {

using exo::Q20;
using exo::control::CuffForceFilter;

constexpr double kDt = 1e-3;
constexpr double kPi = 3.14159265358979323846;

template <typename Scalar>
Eigen::Matrix<Scalar, 3, 1> Force(double x, double y, double z) {
  return Eigen::Matrix<Scalar, 3, 1>(Scalar(x), Scalar(y), Scalar(z));
}

// y(k T) of a unit-DC first-order lag with corner fc [Hz] after a step at t = 0 from y = 0 (the
// exact discretisation holds the step over each period, so the samples are the continuous ones).
double StepResponse(double cutoff_hz, int ticks, double dt_s = kDt) {
  return 1.0 - std::exp(-2.0 * kPi * cutoff_hz * dt_s * ticks);
}

// Q11.20 holds 1 ms as 1049 LSB, 0.04 % long: the lag is the continuous one for that period.
template <typename Scalar>
void CheckStepResponse(double cutoff_hz, double tolerance_n) {
  const double dt_s = static_cast<double>(Scalar(kDt));
  CuffForceFilter<Scalar> filter;
  filter.Configure(Scalar(cutoff_hz));
  // The first sample passes: the filter starts at the force, not at zero.
  const auto first = filter.Update(Force<Scalar>(0.5, -0.25, 2.0), Scalar(kDt));
  CHECK(static_cast<double>(first[0]) == Approx(0.5).margin(tolerance_n));
  CHECK(static_cast<double>(first[1]) == Approx(-0.25).margin(tolerance_n));
  CHECK(static_cast<double>(first[2]) == Approx(2.0).margin(tolerance_n));
  // A step of +1 N on every axis from there.
  double worst = 0;
  for (int k = 1; k <= 100; ++k) {
    const auto y = filter.Update(Force<Scalar>(1.5, 0.75, 3.0), Scalar(kDt));
    const double rise = StepResponse(cutoff_hz, k, dt_s);
    worst = std::max({worst, std::abs(static_cast<double>(y[0]) - (0.5 + rise)),
                      std::abs(static_cast<double>(y[1]) - (-0.25 + rise)),
                      std::abs(static_cast<double>(y[2]) - (2.0 + rise))});
  }
  INFO("worst deviation from the sampled first-order lag: " << worst << " N");
  CHECK(worst < tolerance_n);
}

// The mean power of 0.02 N white noise per axis after the filter [N^2].
template <typename Scalar>
double FilteredNoisePower(double cutoff_hz) {
  CuffForceFilter<Scalar> filter;
  filter.Configure(Scalar(cutoff_hz));
  std::mt19937 rng(31);
  std::normal_distribution<double> noise(0.0, 0.02);
  double squares = 0;
  const int samples = 400000;
  (void)filter.Update(Force<Scalar>(0, 0, 0), Scalar(kDt));
  for (int k = 0; k < samples; ++k) {
    const auto y = filter.Update(Force<Scalar>(noise(rng), noise(rng), noise(rng)), Scalar(kDt));
    for (int i = 0; i < 3; ++i) squares += static_cast<double>(y[i]) * static_cast<double>(y[i]);
  }
  return squares / samples;
}

}  // namespace

TEST_CASE("cuff force filter: a step follows the sampled first-order lag",
          "[unit][control][filters]") {
  for (const double cutoff_hz : {60.0, 400.0}) {  // 400 Hz: 2 pi fc alone overflows Q11.20
    INFO("corner " << cutoff_hz << " Hz");
    CheckStepResponse<double>(cutoff_hz, 1e-12);
    CheckStepResponse<float>(cutoff_hz, 2e-6);
    CheckStepResponse<Q20>(cutoff_hz, 2e-5);  // 100 roundings of one LSB (1e-6 N) at most
  }
}

TEST_CASE("cuff force filter: a reset, a new period, a bad period or a non-finite sample",
          "[unit][control][filters]") {
  CuffForceFilter<double> filter;
  filter.Configure(60);
  (void)filter.Update(Force<double>(0, 0, 0), kDt);
  (void)filter.Update(Force<double>(1, 1, 1), kDt);
  // After a reset the first sample passes unchanged again.
  filter.Reset();
  CHECK(filter.Update(Force<double>(3, -1, 2), kDt)[0] == 3.0);
  // A new period: the lag is the continuous one sampled at that period.
  const double slow_dt = 4e-3;
  for (int k = 1; k <= 10; ++k) {
    const double y = filter.Update(Force<double>(4, -1, 2), slow_dt)[0];
    CHECK(y == Approx(3.0 + StepResponse(60, k, slow_dt)).margin(1e-12));
  }
  // A period that is not positive passes the sample and starts again from it.
  CHECK(filter.Update(Force<double>(7, 0, 0), 0.0)[0] == 7.0);
  CHECK(filter.Update(Force<double>(7, 0, 0), -kDt)[0] == 7.0);
  // A NaN is returned as it is, and the next finite sample passes: no NaN is held.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK(std::isnan(filter.Update(Force<double>(nan, 0, 0), kDt)[0]));
  CHECK(filter.Update(Force<double>(5, 5, 5), kDt)[0] == 5.0);
  CHECK(filter.Update(Force<double>(6, 5, 5), kDt)[0] == Approx(5.0 + StepResponse(60, 1)));
  const double inf = std::numeric_limits<double>::infinity();  // Force() takes doubles
  CuffForceFilter<float> single;
  single.Configure(60.0F);
  (void)single.Update(Force<float>(1, 1, 1), 1e-3F);
  const float y_after_inf = single.Update(Force<float>(1, inf, 1), 1e-3F)[1];
  CHECK(std::isinf(y_after_inf));
  CHECK(single.Update(Force<float>(2, 2, 2), 1e-3F)[1] == 2.0F);
}

TEST_CASE("cuff force filter: white noise keeps alpha / (2 - alpha) of its variance",
          "[unit][control][filters]") {
  // y+ = (1 - a) y + a x with white x of variance s^2: var y = a^2 s^2 / (1 - (1 - a)^2).
  for (const double cutoff_hz : {40.0, 60.0, 120.0}) {
    INFO("corner " << cutoff_hz << " Hz");
    const double alpha = 1.0 - std::exp(-2.0 * kPi * cutoff_hz * kDt);
    const double expected = alpha / (2.0 - alpha) * 3.0 * 0.02 * 0.02;
    CHECK(FilteredNoisePower<double>(cutoff_hz) == Approx(expected).epsilon(0.02));
    CHECK(FilteredNoisePower<float>(cutoff_hz) == Approx(expected).epsilon(0.02));
    CHECK(FilteredNoisePower<Q20>(cutoff_hz) == Approx(expected).epsilon(0.02));
  }
}

TEST_CASE("cuff force filter: the feed-forward's error is the filtered force's, or the raw one's",
          "[unit][control][filters]") {
  const auto chain = exo::model::MakeExoChain<double>();
  exo::control::Measurements<double, 5> m;
  m.q << 0.4, 0.4, -0.1, -0.1, 0.1;
  const auto jacobian = exo::model::ToolJacobian(exo::model::ComputeKinematics(chain, m.q));
  const auto rotation = exo::model::ComputeKinematics(chain, m.q).rotation[5];

  const exo::control::FeedforwardParams<double, 5> raw_params;
  exo::control::FeedforwardParams<double, 5> filtered_params = raw_params;
  filtered_params.force_cutoff_hz = 60;
  exo::control::ModelFeedforward<double, 5> raw, filtered;
  REQUIRE(raw.Configure(chain, raw_params) == exo::Status::kOk);
  REQUIRE(filtered.Configure(chain, filtered_params) == exo::Status::kOk);
  (void)raw.Evaluate(m, kDt);
  (void)filtered.Evaluate(m, kDt);  // zero force, the filter primed at zero
  m.cuff_force << 1.0, -2.0, 0.5;
  const Eigen::Vector3d force_base = rotation * m.cuff_force;
  for (int k = 1; k <= 20; ++k) {
    const auto fr = raw.Evaluate(m, kDt);
    const auto ff = filtered.Evaluate(m, kDt);
    const Eigen::Matrix<double, 5, 1> step = jacobian.transpose() * force_base;
    INFO("tick " << k);
    CHECK((fr.error - step).norm() < 1e-12);
    CHECK((ff.error - StepResponse(60, k) * step).norm() < 1e-12 * step.norm());
  }
  for (const double refused : {-1.0, 401.0}) {
    filtered_params.force_cutoff_hz = refused;
    CHECK(filtered.Configure(chain, filtered_params) == exo::Status::kInvalidArgument);
  }
}

namespace {

// The mean of each sample with the one before, on forces that are multiples of 1/64 N: every sum
// and half is exact in double, float and Q11.20, so the mean is checked bit for bit.
template <typename Scalar>
void CheckTwoSampleMean() {
  CuffForceFilter<Scalar> filter;
  filter.Configure(Scalar(0), true);
  REQUIRE(filter.enabled());
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> sixty_fourths(-640, 640);
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d x(sixty_fourths(rng) / 64.0, sixty_fourths(rng) / 64.0,
                            sixty_fourths(rng) / 64.0);
    const auto y = filter.Update(Force<Scalar>(x[0], x[1], x[2]), Scalar(kDt));
    // The first sample passes: the filter starts where the force is.
    const Eigen::Vector3d expected = k == 0 ? x : Eigen::Vector3d(0.5 * (x + previous));
    INFO("sample " << k);
    for (int i = 0; i < 3; ++i) CHECK(static_cast<double>(y[i]) == expected[i]);
    previous = x;
  }
}

}  // namespace

TEST_CASE("cuff force filter: the two-sample mean, bit for bit", "[unit][control][filters]") {
  CheckTwoSampleMean<double>();
  CheckTwoSampleMean<float>();
  CheckTwoSampleMean<Q20>();
  CuffForceFilter<double> off;
  off.Configure(0.0, false);
  CHECK_FALSE(off.enabled());
}

TEST_CASE("cuff force filter: the mean cancels the Nyquist frequency and halves white noise",
          "[unit][control][filters]") {
  CuffForceFilter<float> filter;
  filter.Configure(0.0F, true);
  for (int k = 0; k <= 50; ++k) {  // +-0.3 N alternating about a 0.3 N push: the push is left
    const double sign = k % 2 == 0 ? 1.0 : -1.0;
    const float y = filter.Update(Force<float>(0.3 + 0.3 * sign, 0.3, 0.3), 1e-3F)[0];
    if (k > 0) CHECK(y == 0.3F);
  }
  // White noise of variance s^2 keeps (1/4 + 1/4) s^2.
  CuffForceFilter<double> noisy;
  noisy.Configure(0.0, true);
  std::mt19937 rng(31);
  std::normal_distribution<double> noise(0.0, 0.02);
  double squares = 0;
  const int samples = 400000;
  for (int k = 0; k < samples; ++k) {
    const auto y = noisy.Update(Force<double>(noise(rng), noise(rng), noise(rng)), kDt);
    for (int i = 0; i < 3; ++i) squares += y[i] * y[i];
  }
  CHECK(squares / samples == Approx(0.5 * 3.0 * 0.02 * 0.02).epsilon(0.02));
}

TEST_CASE("cuff force filter: the mean, then the low-pass; a non-finite sample restarts both",
          "[unit][control][filters]") {
  // A step of 1 N after rest: the mean gives 1/2 then 1, and the lag's closed form from there is
  // 1 - y_k = (1 - alpha)^(k - 1) (1 - alpha / 2) for k >= 1.
  const double cutoff_hz = 60;
  const double alpha = 1.0 - std::exp(-2.0 * kPi * cutoff_hz * kDt);
  CuffForceFilter<double> filter;
  filter.Configure(cutoff_hz, true);
  (void)filter.Update(Force<double>(0, 0, 0), kDt);
  for (int k = 1; k <= 40; ++k) {
    const double y = filter.Update(Force<double>(1, 1, 1), kDt)[2];
    INFO("tick " << k);
    CHECK(1.0 - y == Approx(std::pow(1.0 - alpha, k - 1) * (1.0 - 0.5 * alpha)).margin(1e-12));
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK(std::isnan(filter.Update(Force<double>(0, nan, 0), kDt)[1]));
  // The next finite sample passes unchanged: neither the old sample nor the NaN is averaged in.
  const auto restarted = filter.Update(Force<double>(4, -2, 8), kDt);
  CHECK(restarted[0] == 4.0);
  CHECK(restarted[1] == -2.0);
  CHECK(restarted[2] == 8.0);
  CHECK(filter.Update(Force<double>(6, -2, 8), kDt)[0] == Approx(4.0 + alpha));
  // After a reset, the same.
  filter.Reset();
  CHECK(filter.Update(Force<double>(-3, 0, 0), kDt)[0] == -3.0);
}

TEST_CASE("cuff force filter: the feed-forward's error is the mean force's with the mean on",
          "[unit][control][filters]") {
  const auto chain = exo::model::MakeExoChain<double>();
  exo::control::Measurements<double, 5> m;
  m.q << 0.4, 0.4, -0.1, -0.1, 0.1;
  const auto kinematics = exo::model::ComputeKinematics(chain, m.q);
  const auto jacobian = exo::model::ToolJacobian(kinematics);
  exo::control::FeedforwardParams<double, 5> params;
  params.force_two_sample_mean = true;
  exo::control::ModelFeedforward<double, 5> feedforward;
  REQUIRE(feedforward.Configure(chain, params) == exo::Status::kOk);
  (void)feedforward.Evaluate(m, kDt);  // zero force
  m.cuff_force << 1.0, -2.0, 0.5;
  const Eigen::Matrix<double, 5, 1> step =
      jacobian.transpose() * (kinematics.rotation[5] * m.cuff_force);
  CHECK((feedforward.Evaluate(m, kDt).error - 0.5 * step).norm() < 1e-12);
  CHECK((feedforward.Evaluate(m, kDt).error - step).norm() < 1e-12);
}

TEST_CASE("cuff force filter: the filtered share, from the sample to the whole filter",
          "[unit][control][filters]") {
  CuffForceFilter<double> filter;
  filter.Configure(0.0, true);
  (void)filter.Update(Force<double>(1, 2, 4), kDt);
  // w = 0: the sample itself, without delay; w = 1/2: a quarter of the step held back.
  filter.set_weight(0.0);
  CHECK(filter.Update(Force<double>(3, 2, 4), kDt)[0] == 3.0);
  filter.set_weight(0.5);
  CHECK(filter.Update(Force<double>(7, 2, 4), kDt)[0] == 7.0 - 0.25 * (7.0 - 3.0));
  filter.set_weight(1.0);
  CHECK(filter.Update(Force<double>(9, 2, 4), kDt)[0] == 8.0);
  // A reset takes the whole mean again.
  filter.set_weight(0.0);
  filter.Reset();
  (void)filter.Update(Force<double>(0, 0, 0), kDt);
  CHECK(filter.Update(Force<double>(2, 0, 0), kDt)[0] == 1.0);
}
