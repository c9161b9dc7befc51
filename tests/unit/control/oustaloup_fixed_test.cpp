// SPDX-License-Identifier: MIT
// The fixed-point fractional operator (64-bit Q40 cascade) against the double realisation of the
// same design: a unit step for 1000 s at 1 kHz (10^6 samples) through D^-0.5 and D^-0.8 with the
// paper's 21 sections over [1e-3, 1e3] rad/s, and a sine. The stated bound (docs/fractional.md):
// |y_fixed - y_double| <= 2 LSB of Q11.20 (1.9e-6) + 1e-7 |y_double| at every sample.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>

#include "exo/control/oustaloup.hpp"

using exo::Q20;
using exo::control::FractionalOperator;
using exo::control::OustaloupCheck;
using exo::control::OustaloupSpec;

namespace {

struct Worst {
  double excess = -1;  // max of |error| - bound
  double error = 0;    // max |error|
  double output = 0;   // |y| at the end
};

template <typename Input>
Worst Compare(double order, long samples, Input input) {
  OustaloupSpec spec;
  spec.order = order;
  FractionalOperator<Q20, 21> fixed;
  FractionalOperator<double, 21> reference;
  REQUIRE(fixed.Configure(spec) == OustaloupCheck::kOk);
  REQUIRE(reference.Configure(spec) == OustaloupCheck::kOk);
  Worst w;
  constexpr double kLsb = 1.0 / (1 << 20);
  for (long n = 0; n < samples; ++n) {
    const Q20 x(input(n));
    const double y = reference.Step(static_cast<double>(x));  // the same quantised input
    const double e = std::fabs(static_cast<double>(fixed.Step(x)) - y);
    w.error = std::max(w.error, e);
    w.excess = std::max(w.excess, e - (2 * kLsb + 1e-7 * std::fabs(y)));
    w.output = std::fabs(y);
  }
  return w;
}

}  // namespace

TEST_CASE("fixed-point Oustaloup: 1000 s step through D^-0.5 and D^-0.8 within the bound",
          "[unit][control][fixed]") {
  for (const double order : {-0.5, -0.8}) {
    const Worst w = Compare(order, 1000000, [](long) { return 1.0; });
    std::printf("oustaloup fixed: D^%.1f, 1000 s step: max |error| %.3g (output %.4g)\n", order,
                w.error, w.output);
    INFO("order " << order << ": max error " << w.error);
    CHECK(w.excess <= 0.0);
    CHECK(w.output > 10.0);  // the integral did grow: the test saw the long memory
  }
}

TEST_CASE("fixed-point Oustaloup: a sine and a small signal within the bound",
          "[unit][control][fixed]") {
  const Worst sine = Compare(
      -0.5, 200000, [](long n) { return 3.0 * std::sin(2.0 * 3.14159265358979 * 0.7 * n * 1e-3); });
  CHECK(sine.excess <= 0.0);
  const Worst small = Compare(-0.8, 200000, [](long n) { return 1e-3 * std::cos(1e-3 * n); });
  CHECK(small.excess <= 0.0);
}

TEST_CASE("fixed-point Oustaloup: reset forgets, and a bad specification keeps the old one",
          "[unit][control][fixed]") {
  FractionalOperator<Q20, 21> op;
  OustaloupSpec spec;
  REQUIRE(op.Configure(spec) == OustaloupCheck::kOk);
  for (int n = 0; n < 100; ++n) (void)op.Step(Q20(1));
  const Q20 after_100 = op.output();
  op.Reset();
  CHECK(op.output() == Q20(0));
  for (int n = 0; n < 100; ++n) (void)op.Step(Q20(1));
  CHECK(op.output() == after_100);
  OustaloupSpec bad = spec;
  bad.order = 2.5;
  CHECK(op.Configure(bad) == OustaloupCheck::kOrderOutOfRange);
  CHECK(op.sections() == 21);
}
