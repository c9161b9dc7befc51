// SPDX-License-Identifier: MIT
// Scalar helpers against the C library (double, evaluated at many points) and their edge cases.
#include "exo/core/scalar.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "exo/core/fixed.hpp"

using Catch::Matchers::WithinAbs;

TEST_CASE("float Exp is within 3e-7 relative of exp over the whole float range", "[unit][scalar]") {
  double worst = 0;
  for (int i = 0; i <= 200000; ++i) {
    const float x = -86.9F + 174.8F * static_cast<float>(i) / 200000.0F;
    const double exact = std::exp(static_cast<double>(x));
    const double relative = std::fabs(static_cast<double>(exo::Exp(x)) - exact) / exact;
    worst = std::max(worst, relative);
  }
  INFO("max relative error " << worst);
  CHECK(worst < 3e-7);
  CHECK(exo::Exp(0.0F) == 1.0F);
  CHECK(exo::Exp(-1e30F) == 0.0F);
  CHECK(exo::Exp(-std::numeric_limits<float>::infinity()) == 0.0F);
  CHECK(std::isfinite(exo::Exp(1e30F)));
  CHECK(std::isnan(exo::Exp(std::numeric_limits<float>::quiet_NaN())));
  CHECK(exo::Exp(2.0) == std::exp(2.0));
}

TEST_CASE("PowAbs and SignedPow: fast paths agree with pow, and zero is exact", "[unit][scalar]") {
  for (const double p : {0.5, 1.0, 1.5, 2.0, 0.7, 2.5}) {
    for (const double x : {-3.0, -0.25, 1e-12, 0.5, 7.0}) {
      INFO("p " << p << " x " << x);
      CHECK_THAT(exo::PowAbs(x, p), WithinAbs(std::pow(std::fabs(x), p), 1e-14));
      CHECK_THAT(exo::SignedPow(x, p),
                 WithinAbs((x < 0 ? -1 : 1) * std::pow(std::fabs(x), p), 1e-14));
    }
    CHECK(exo::PowAbs(0.0, p) == 0.0);
    CHECK(exo::SignedPow(0.0, p) == 0.0);
    CHECK(exo::SignedPow(-0.0, p) == 0.0);
  }
  CHECK(exo::Sign(0.0) == 0.0);
  CHECK(exo::Sign(-2.0F) == -1.0F);
  CHECK(exo::Clamp(5, 0, 3) == 3);
}

namespace {

// SignedThreeHalves against SignedPow(x, 1.5), the value it stands in for, bit for bit.
template <typename Scalar>
void CheckThreeHalves() {
  for (int i = -20000; i <= 20000; ++i) {
    const Scalar x = static_cast<Scalar>(i * 7.3e-4);
    INFO("x " << static_cast<double>(x));
    REQUIRE(exo::SignedThreeHalves(x) == exo::SignedPow(x, Scalar(1.5)));
  }
}

}  // namespace

TEST_CASE("float ExpMinusOneInRange: expm1 within 3e-7 of e^x, and of itself below 1/8",
          "[unit][scalar]") {
  // From 1/8 on it is ExpInRange(x) - 1, whose error is ExpInRange's, relative to e^x (the
  // subtraction is exact there); below, the polynomial is within about an ulp of expm1 itself.
  double worst = 0, worst_small = 0;
  for (int i = 1; i <= 200000; ++i) {
    // Dense near 0 and around the switch at 1/8, then out to the range's end.
    const float x = i < 100000 ? 0.25F * static_cast<float>(i) / 100000.0F
                               : 0.25F + 79.75F * static_cast<float>(i - 100000) / 100000.0F;
    const double exact = std::expm1(static_cast<double>(x));
    const double error = std::fabs(static_cast<double>(exo::ExpMinusOneInRange(x)) - exact);
    worst = std::max(worst, error / (exact + 1.0));
    if (x < 0.125F) worst_small = std::max(worst_small, error / exact);
  }
  INFO("max error relative to e^x " << worst << ", relative to expm1 below 1/8 " << worst_small);
  CHECK(worst < 3e-7);
  CHECK(worst_small < 2e-7);
  CHECK(exo::ExpMinusOneInRange(0.0F) == 0.0F);
  CHECK(exo::ExpMinusOneInRange(2.0) == Approx(std::expm1(2.0)).epsilon(1e-15));
  CHECK(exo::ExpMinusOneInRange(1e-3) == Approx(std::expm1(1e-3)).epsilon(1e-12));
}

namespace {

// PowerOfPositive against PowAbs, the value it stands in for, bit for bit, for each kind.
template <typename Scalar>
void CheckPowerOfPositive() {
  for (const double p : {1.0, 1.5, 0.7}) {
    const exo::ExponentKind kind = exo::KindOfExponent(Scalar(p));
    for (int i = 1; i <= 20000; ++i) {
      const Scalar x = static_cast<Scalar>(i * 7.3e-4);
      INFO("p " << p << " x " << static_cast<double>(x));
      REQUIRE(exo::PowerOfPositive(x, kind, Scalar(p)) == exo::PowAbs(x, Scalar(p)));
    }
  }
}

}  // namespace

TEST_CASE("PowerOfPositive is PowAbs for its kind of exponent, bit for bit", "[unit][scalar]") {
  CHECK(exo::KindOfExponent(1.0) == exo::ExponentKind::kOne);
  CHECK(exo::KindOfExponent(1.5F) == exo::ExponentKind::kThreeHalves);
  CHECK(exo::KindOfExponent(0.7) == exo::ExponentKind::kOther);
  CheckPowerOfPositive<double>();
  CheckPowerOfPositive<float>();
  CheckPowerOfPositive<exo::Q20>();
}

TEST_CASE("SignedThreeHalves is SignedPow's p = 1.5, bit for bit", "[unit][scalar]") {
  CheckThreeHalves<double>();
  CheckThreeHalves<float>();
  CheckThreeHalves<exo::Q20>();
  CHECK(std::signbit(exo::SignedThreeHalves(-0.0)) == std::signbit(exo::SignedPow(-0.0, 1.5)));
  CHECK(std::isnan(exo::SignedThreeHalves(std::numeric_limits<float>::quiet_NaN())));
  CHECK(exo::SignedThreeHalves(-std::numeric_limits<double>::infinity()) ==
        -std::numeric_limits<double>::infinity());
}

TEST_CASE("float SinCos is within 1.5e-7 of sin and cos, and the library's beyond its range",
          "[unit][scalar]") {
  double worst = 0;
  const auto check = [&worst](float x) {
    float s = 0, c = 0;
    exo::SinCos(x, &s, &c);
    const double xd = static_cast<double>(x);
    worst = std::max({worst, std::fabs(static_cast<double>(s) - std::sin(xd)),
                      std::fabs(static_cast<double>(c) - std::cos(xd))});
  };
  for (int i = 0; i <= 400000; ++i) {  // joint angles, densely
    check(-8.0F + 16.0F * static_cast<float>(i) / 400000.0F);
  }
  for (int i = 0; i <= 200000; ++i) {  // the whole reduced range
    check(-8192.0F + 16384.0F * static_cast<float>(i) / 200000.0F);
  }
  for (int k = -5215; k <= 5215; k += 7) {  // next to the quadrant boundaries
    const float boundary = static_cast<float>(k * 1.5707963267948966);
    check(std::nextafter(boundary, -1e9F));
    check(boundary);
    check(std::nextafter(boundary, 1e9F));
  }
  INFO("max absolute error " << worst);
  CHECK(worst < 1.5e-7);
  float s = 1, c = 0;
  exo::SinCos(0.0F, &s, &c);
  CHECK(s == 0.0F);
  CHECK(c == 1.0F);
  exo::SinCos(1e6F, &s, &c);
  CHECK(s == std::sin(1e6F));
  CHECK(c == std::cos(1e6F));
  exo::SinCos(std::numeric_limits<float>::quiet_NaN(), &s, &c);
  CHECK((std::isnan(s) && std::isnan(c)));
  double sd = 0, cd = 0;
  exo::SinCos(0.7, &sd, &cd);
  CHECK((sd == std::sin(0.7) && cd == std::cos(0.7)));
}
