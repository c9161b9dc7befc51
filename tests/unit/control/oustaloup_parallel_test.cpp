// SPDX-License-Identifier: MIT
// The parallel (modal) form of the fractional operator against what it must equal: the discrete
// frequency response of the cascade's sections (an independent product of first-order factors),
// the reference step samples, and the double cascade over 1000 s, with the same bounds the cascade
// meets (float 1e-5, fixed point 2 LSB + 1e-7 |y|). The naive versions fail the same checks.
#include "exo/control/oustaloup_parallel.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>

#include "alloc_counter.hpp"
#include "oustaloup_alternatives.hpp"
#include "reference_data.hpp"

using Catch::Matchers::WithinAbs;
using exo::Q20;
using exo::control::DecomposeOustaloup;
using exo::control::Discretization;
using exo::control::FractionalOperator;
using exo::control::OustaloupCheck;
using exo::control::OustaloupSpec;
using exo::control::ParallelFractionalOperator;
using exo::control::ParallelOustaloup;

namespace {

constexpr double kTs1k = 1e-3;              // s
constexpr double kLsb = 1.0 / (1 << 20);    // Q11.20
constexpr long kThousandSeconds = 1000000;  // samples at 1 kHz

OustaloupSpec PaperSpec(double order, Discretization method = Discretization::kTustin) {
  return OustaloupSpec{order, 21, 1e-3, 1e3, kTs1k, method};
}
OustaloupSpec WearableSpec(double order) {
  return OustaloupSpec{order, 21, 1.0, 1e3, kTs1k, Discretization::kTustin};
}

// H(w) of the decomposition at w = exp(-j omega Ts): d0 + sum_k g_k delta_k / (1 - (1 - delta_k)
// w).
std::complex<double> ParallelResponse(const ParallelOustaloup<21>& p, double omega, double ts) {
  const std::complex<double> w = std::exp(std::complex<double>(0.0, -omega * ts));
  std::complex<double> h(p.direct_gain, 0.0);
  for (int k = 0; k < p.sections; ++k) {
    h += p.gain[k] * p.delta[k] / (1.0 - (1.0 - p.delta[k]) * w);
  }
  return h;
}

struct Worst {
  double error = 0;    // max |y - y_double|
  double excess = -1;  // max of |error| - bound
  double output = 0;   // |y_double| at the end
};

// A realisation against the double cascade on the same (quantised) input, with the bound
// absolute + relative |y_double| at every sample.
template <typename Operator, typename Input>
Worst Compare(Operator& op, const OustaloupSpec& spec, long samples, Input input, double absolute,
              double relative) {
  FractionalOperator<double, 21> reference;
  REQUIRE(reference.Configure(spec) == OustaloupCheck::kOk);
  REQUIRE(op.Configure(spec) == OustaloupCheck::kOk);
  using Scalar = decltype(op.output());
  Worst w;
  for (long n = 0; n < samples; ++n) {
    const Scalar x(input(n));
    const double y = reference.Step(static_cast<double>(x));
    const double e = std::fabs(static_cast<double>(op.Step(x)) - y);
    w.error = std::max(w.error, e);
    w.excess = std::max(w.excess, e - (absolute + relative * std::fabs(y)));
    w.output = std::fabs(y);
  }
  return w;
}

double Unit(long) {
  return 1.0;
}

}  // namespace

TEST_CASE("parallel form: the partial fractions have the cascade's discrete response",
          "[unit][oustaloup][parallel]") {
  // Signed orders too: the decomposition itself holds for derivatives.
  for (const auto method : {Discretization::kTustin, Discretization::kMatchedPoleZero}) {
    for (const double order : {-0.5, -0.8, 0.3}) {
      for (const auto& spec : {PaperSpec(order, method), WearableSpec(order)}) {
        ParallelOustaloup<21> p;
        REQUIRE(DecomposeOustaloup(spec, &p) == OustaloupCheck::kOk);
        double worst = 0;
        for (double omega = 1e-4; omega < 3000.0; omega *= 1.2) {
          const auto cascade = exo::test::DiscreteResponse(spec, omega);
          worst =
              std::max(worst, std::abs(ParallelResponse(p, omega, spec.sample_time_s) - cascade) /
                                  std::abs(cascade));
        }
        INFO("method " << static_cast<int>(method) << " order " << order << " band from "
                       << spec.band_low_rad_s);
        // The reference's direct-form factors (b0 + b1 w)/(1 + a1 w) cancel near w = 1 and carry
        // about 1e-10 there; an error in the decomposition would be of order one.
        CHECK(worst < 1e-9);
      }
    }
  }
}

TEST_CASE("parallel form: integrals have positive terms and a unit-DC state range",
          "[unit][oustaloup][parallel]") {
  for (const double order : {-0.5, -0.8}) {
    ParallelOustaloup<21> p;
    REQUIRE(DecomposeOustaloup(PaperSpec(order), &p) == OustaloupCheck::kOk);
    CHECK(p.direct_gain > 0.0);
    double dc = p.direct_gain;
    for (int k = 0; k < p.sections; ++k) {
      CHECK(p.gain[k] > 0.0);
      CHECK(p.delta[k] > 0.0);
      CHECK(p.delta[k] < 1.0);
      dc += p.gain[k];
    }
    // H(0) = wb^r: the design's DC gain, which the fixed-point range check relies on.
    CHECK_THAT(dc, Catch::Matchers::WithinRel(std::pow(1e-3, order), 1e-9));
  }
}

TEST_CASE("parallel form: double step samples match the reference to 1e-9",
          "[unit][oustaloup][parallel]") {
  for (const double order : {-0.5, -0.8}) {
    const auto table = exo::test::LoadOustaloupTable(order);
    ParallelFractionalOperator<double, 21> op;
    REQUIRE(op.Configure(PaperSpec(order)) == OustaloupCheck::kOk);
    std::size_t seen = 0;
    for (int n = 1; n <= 1000; ++n) {
      const double y = op.Step(1.0);
      if (auto it = table.step.find(n); it != table.step.end()) {
        INFO("order " << order << " n " << n);
        CHECK_THAT(y, WithinAbs(it->second, 1e-9));
        ++seen;
      }
    }
    CHECK(seen == table.step.size());
  }
}

TEST_CASE("parallel form: float with compensation within 1e-5 of double over 1000 s",
          "[unit][oustaloup][parallel][precision]") {
  // D^-0.5: the bound the cascade meets (oustaloup_test.cpp). D^-0.8 grows to 181, where half an
  // ulp of float is 7.6e-6 and the cascade itself is 5e-5 off: there, no worse than the cascade.
  for (const double order : {-0.5, -0.8}) {
    ParallelFractionalOperator<float, 21, true> compensated;
    FractionalOperator<float, 21, true> cascade;
    const Worst w = Compare(compensated, PaperSpec(order), kThousandSeconds, Unit, 1e-5, 0.0);
    const Worst c = Compare(cascade, PaperSpec(order), kThousandSeconds, Unit, 1e-5, 0.0);
    std::printf(
        "oustaloup parallel float: D^%.1f, 1000 s step: max |error| %.3g, cascade %.3g (output "
        "%.4g)\n",
        order, w.error, c.error, w.output);
    INFO("order " << order << ": max error " << w.error << ", cascade " << c.error);
    CHECK(w.error < (order == -0.5 ? 1e-5 : c.error));
    CHECK(w.output > 10.0);  // the test saw the long memory
  }
  // Without compensation the slow states stall (a step of 2e-6 of the distance is below half an
  // ulp): the bound is missed by far.
  ParallelFractionalOperator<float, 21, false> plain;
  const Worst w = Compare(plain, PaperSpec(-0.5), kThousandSeconds, Unit, 1e-5, 0.0);
  INFO("uncompensated: max error " << w.error);
  CHECK(w.error > 1e-3);
}

TEST_CASE("parallel form: float on the wearable band, its fast half uncompensated",
          "[unit][oustaloup][parallel][precision]") {
  // On [1, 1000] rad/s every delta from section 11 on is at least 0.03, and those sections run
  // without compensation; on the paper's band they do not qualify.
  ParallelFractionalOperator<float, 21> op;
  REQUIRE(op.Configure(WearableSpec(-0.5)) == OustaloupCheck::kOk);
  CHECK(op.compensated_sections() == 11);
  REQUIRE(op.Configure(PaperSpec(-0.5)) == OustaloupCheck::kOk);
  CHECK(op.compensated_sections() == 21);
  ParallelFractionalOperator<float, 21, false> plain;
  REQUIRE(plain.Configure(WearableSpec(-0.5)) == OustaloupCheck::kOk);
  CHECK(plain.compensated_sections() == 0);

  for (const double order : {-0.5, -0.8}) {
    const Worst step = Compare(op, WearableSpec(order), kThousandSeconds, Unit, 1e-5, 0.0);
    const Worst sine = Compare(
        op, WearableSpec(order), 200000,
        [](long n) { return 3.0 * std::sin(2.0 * 3.14159265358979 * 0.7 * n * 1e-3); }, 1e-5, 0.0);
    std::printf("oustaloup parallel float, wearable band: D^%.1f: 1000 s step %.3g, sine %.3g\n",
                order, step.error, sine.error);
    INFO("order " << order << ": step " << step.error << ", sine " << sine.error);
    CHECK(step.error < 1e-5);
    CHECK(sine.error < 1e-5);
  }
  // Without any compensation the same band misses the bound: the slow half needs it.
  const Worst naive = Compare(plain, WearableSpec(-0.8), kThousandSeconds, Unit, 1e-5, 0.0);
  INFO("uncompensated: " << naive.error);
  CHECK(naive.error > 1e-5);
}

TEST_CASE("parallel form: fixed point within 2 LSB + 1e-7 |y| of double over 1000 s",
          "[unit][oustaloup][parallel][fixed]") {
  for (const double order : {-0.5, -0.8}) {
    ParallelFractionalOperator<Q20, 21> fixed;
    const Worst w = Compare(fixed, PaperSpec(order), kThousandSeconds, Unit, 2 * kLsb, 1e-7);
    std::printf("oustaloup parallel fixed: D^%.1f, 1000 s step: max |error| %.3g (output %.4g)\n",
                order, w.error, w.output);
    INFO("order " << order << ": max error " << w.error);
    CHECK(w.excess <= 0.0);
    CHECK(w.output > 10.0);
  }
  ParallelFractionalOperator<Q20, 21> fixed;
  const Worst sine = Compare(
      fixed, PaperSpec(-0.5), 200000,
      [](long n) { return 3.0 * std::sin(2.0 * 3.14159265358979 * 0.7 * n * 1e-3); }, 2 * kLsb,
      1e-7);
  CHECK(sine.excess <= 0.0);
  const Worst small = Compare(
      fixed, PaperSpec(-0.8), 200000, [](long n) { return 1e-3 * std::cos(1e-3 * n); }, 2 * kLsb,
      1e-7);
  CHECK(small.excess <= 0.0);
  const Worst wearable = Compare(fixed, WearableSpec(-0.8), 200000, Unit, 2 * kLsb, 1e-7);
  CHECK(wearable.excess <= 0.0);
}

TEST_CASE("parallel form: fixed point at the ends of Q11.20, where the range proof is tight",
          "[unit][oustaloup][parallel][fixed]") {
  // A full-scale square wave of +-2048 (the lowest and highest raw values): x - v reaches
  // 2^63 - 2^31 in Q51. On the wearable band H(0) = 1 for any order, so the output never
  // saturates and must follow the double cascade.
  ParallelFractionalOperator<Q20, 21> fixed;
  const Worst w = Compare(
      fixed, WearableSpec(-0.5), 20000,
      [](long n) {
        return (n / 1500) % 2 == 0 ? static_cast<double>(Q20::Highest())
                                   : static_cast<double>(Q20::Lowest());
      },
      2 * kLsb, 1e-7);
  INFO("max error " << w.error);
  CHECK(w.excess <= 0.0);
}

TEST_CASE("parallel form: refusals keep the previous configuration",
          "[unit][oustaloup][parallel]") {
  ParallelFractionalOperator<Q20, 21> fixed;
  REQUIRE(fixed.Configure(PaperSpec(-0.5)) == OustaloupCheck::kOk);
  for (int n = 0; n < 100; ++n) {
    (void)fixed.Step(Q20(1.0));
  }
  const Q20 held = fixed.output();
  // A derivative has negative terms, which the fixed-point form does not realise.
  CHECK(fixed.Configure(PaperSpec(0.5)) == OustaloupCheck::kOrderNotIntegral);
  CHECK(ParallelFractionalOperator<Q20, 21>::Check(PaperSpec(0.5)) ==
        OustaloupCheck::kOrderNotIntegral);
  // H(0) = (1e-6)^-0.8 = 6.3e4: beyond the output sum's range.
  CHECK(fixed.Configure(OustaloupSpec{-0.8, 21, 1e-6, 1e3, kTs1k}) == OustaloupCheck::kBandInvalid);
  CHECK(fixed.Configure(PaperSpec(-2.5)) == OustaloupCheck::kOrderOutOfRange);
  CHECK(fixed.output() == held);
  CHECK(fixed.sections() == 21);

  ParallelFractionalOperator<float, 21> op;
  CHECK(op.Configure(OustaloupSpec{-0.5, 22, 1e-3, 1e3, kTs1k}) ==
        OustaloupCheck::kTooManySections);
  REQUIRE(op.Configure(PaperSpec(0.5)) == OustaloupCheck::kOk);  // float realises derivatives
}

TEST_CASE("parallel form: a non-finite input is refused and the memory survives it",
          "[unit][oustaloup][parallel]") {
  ParallelFractionalOperator<double, 21> op, twin;
  REQUIRE(op.Configure(PaperSpec(-0.5)) == OustaloupCheck::kOk);
  REQUIRE(twin.Configure(PaperSpec(-0.5)) == OustaloupCheck::kOk);
  for (int n = 0; n < 100; ++n) {
    CHECK(op.Step(1.0) == twin.Step(1.0));
  }
  const double held = op.output();
  CHECK(op.Step(std::numeric_limits<double>::quiet_NaN()) == held);
  CHECK(op.Step(std::numeric_limits<double>::infinity()) == held);
  CHECK(op.refused_inputs() == 2);
  for (int n = 0; n < 100; ++n) {
    CHECK(op.Step(1.0) == twin.Step(1.0));
  }
  op.Reset();
  CHECK(op.Step(0.0) == 0.0);
}

TEST_CASE("parallel form: fewer sections than the capacity", "[unit][oustaloup][parallel]") {
  // The unused sections have zero coefficients: M = 10 in a 21-section operator is the M = 10
  // operator.
  ParallelFractionalOperator<double, 21> wide;
  ParallelFractionalOperator<double, 10> exact;
  const OustaloupSpec spec{-0.5, 10, 1e-3, 1e3, kTs1k};
  REQUIRE(wide.Configure(spec) == OustaloupCheck::kOk);
  REQUIRE(exact.Configure(spec) == OustaloupCheck::kOk);
  CHECK(wide.sections() == 10);
  for (int n = 0; n < 1000; ++n) {
    const double x = std::sin(0.01 * n);
    CHECK(wide.Step(x) == exact.Step(x));
  }
}

TEST_CASE("parallel form: stepping allocates nothing", "[unit][oustaloup][parallel]") {
  ParallelFractionalOperator<float, 21> op_float;
  ParallelFractionalOperator<Q20, 21> op_fixed;
  REQUIRE(op_float.Configure(PaperSpec(-0.8)) == OustaloupCheck::kOk);
  REQUIRE(op_fixed.Configure(PaperSpec(-0.8)) == OustaloupCheck::kOk);
  exo::test::AllocationScope scope;
  float sum = 0;
  for (int n = 0; n < 100000; ++n) {
    sum += op_float.Step(std::sin(0.001F * static_cast<float>(n)));
    sum += static_cast<float>(op_fixed.Step(Q20(1.0)));
  }
  CHECK(scope.Allocations() == 0);
  CHECK(std::isfinite(sum));
}
