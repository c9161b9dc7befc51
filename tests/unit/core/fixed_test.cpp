// SPDX-License-Identifier: MIT
// The fixed-point scalar against double: arithmetic and saturation, conversions, each math
// function over a dense grid of its domain with the bound stated in fixed.hpp, and Eigen use.
#include "exo/core/fixed.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <random>
#include <type_traits>
#include <vector>

#include "exo/core/scalar.hpp"

using Q = exo::Q20;

namespace {

constexpr double kLsb = 1.0 / (1 << 20);

// Largest |f_fixed(x) - f(x)| minus the allowed relative part, over n points in [lo, hi].
double WorstExcess(double lo, double hi, int n, const std::function<Q(Q)>& fixed,
                   const std::function<double(double)>& reference, double relative) {
  double worst = -1.0;
  for (int i = 0; i <= n; ++i) {
    const Q x(lo + (hi - lo) * i / n);
    const double exact = reference(static_cast<double>(x));  // the function at the fixed input
    const double error =
        std::fabs(static_cast<double>(fixed(x)) - exact) - relative * std::fabs(exact);
    worst = std::max(worst, error);
  }
  return worst;
}

}  // namespace

// Trivial, as a double's: Eigen fills a matrix of Fixed without zeroing it first. Value
// initialisation still gives zero.
static_assert(std::is_trivially_default_constructible_v<Q>);
static_assert(Q{}.raw() == 0);

TEST_CASE("fixed: conversions round to nearest and saturate", "[unit][core][fixed]") {
  CHECK(Q(1.5).raw() == 3 << 19);
  CHECK(Q(-0.25).raw() == -(1 << 18));
  CHECK(Q(kLsb * 0.49).raw() == 0);
  CHECK(Q(kLsb * 0.51).raw() == 1);
  CHECK(Q(1e9) == Q::Highest());
  CHECK(Q(-1e9) == Q::Lowest());
  CHECK(Q(std::nan("")).raw() == 0);
  CHECK(Q(3) == Q(3.0));
  CHECK(static_cast<double>(Q(2047.5)) == 2047.5);
  CHECK(static_cast<float>(Q(-1.25)) == -1.25F);
  CHECK(static_cast<int>(Q(-2.75)) == -2);
  CHECK(static_cast<int>(Q(2.75)) == 2);
  CHECK(Q(0.1F) == Q(0.1));
}

TEST_CASE("fixed: arithmetic is exact or rounded, and saturates instead of wrapping",
          "[unit][core][fixed]") {
  CHECK(Q(1.5) + Q(2.25) == Q(3.75));
  CHECK(Q(1.5) - Q(2.25) == Q(-0.75));
  CHECK(Q(1.5) * Q(-2.5) == Q(-3.75));
  CHECK(Q(7.5) / Q(2.5) == Q(3));
  CHECK(Q(2000) + Q(2000) == Q::Highest());
  CHECK(Q(-2000) - Q(2000) == Q::Lowest());
  CHECK(Q(100) * Q(100) == Q::Highest());
  CHECK(Q(-100) * Q(100) == Q::Lowest());
  CHECK(Q(1) / Q(0) == Q::Highest());
  CHECK(Q(-1) / Q(0) == Q::Lowest());
  CHECK(Q(0) / Q(0) == Q(0));
  CHECK(-Q::Lowest() == Q::Highest());
  // Rounded product: 3 LSB x 0.5 = 1.5 LSB -> 2 LSB.
  CHECK((Q::FromRaw(3) * Q(0.5)).raw() == 2);
  CHECK(exo::Floor(Q(-1.25)) == Q(-2));
  CHECK(exo::Floor(Q(1.75)) == Q(1));
  CHECK(exo::Abs(Q(-3.5)) == Q(3.5));
}

// The fast integer paths against their plain 64-bit oracles, bit for bit: the product, the
// quotient (the library's 64-bit division, saturated), the sums (64-bit, clamped) and the integer
// square root (bit by bit), on random raw values of every magnitude and on the range's edges.
namespace {

std::int32_t Saturated(std::int64_t v) {
  return static_cast<std::int32_t>(std::clamp<std::int64_t>(
      v, std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::max()));
}
std::int32_t OracleQuotient(std::int32_t a, std::int32_t b) {
  if (b == 0) return a > 0 ? Q::Highest().raw() : (a < 0 ? Q::Lowest().raw() : 0);
  return Saturated(static_cast<std::int64_t>(a) * (1 << 20) / b);
}
std::int32_t OracleProduct(std::int32_t a, std::int32_t b) {
  return Saturated((static_cast<std::int64_t>(a) * b + (1 << 19)) >> 20);
}
std::uint32_t OracleRoot(std::uint64_t n) {
  std::uint64_t result = 0;
  for (std::uint64_t bit = std::uint64_t{1} << 62; bit != 0; bit >>= 2) {
    if (n >= result + bit) {
      n -= result + bit;
      result = (result >> 1) + bit;
    } else {
      result >>= 1;
    }
  }
  return static_cast<std::uint32_t>(result);
}

}  // namespace

TEST_CASE("fixed: fast products, quotients, sums and roots equal their 64-bit oracles",
          "[unit][core][fixed]") {
  std::mt19937 random(2026);
  std::vector<std::int32_t> values = {0,
                                      1,
                                      -1,
                                      2,
                                      -2,
                                      1 << 20,
                                      -(1 << 20),
                                      (1 << 20) + 1,
                                      65535,
                                      65536,
                                      65537,
                                      -65536,
                                      0x7FFF0000,
                                      0xFFFF,
                                      Q::Highest().raw(),
                                      Q::Lowest().raw(),
                                      Q::Lowest().raw() + 1};
  for (int i = 0; i < 4000; ++i) {
    values.push_back(static_cast<std::int32_t>(random()) >> (random() % 31));
  }
  long mismatches = 0;
  for (const std::int32_t a : values) {
    for (int k = 0; k < 60; ++k) {
      const std::int32_t b =
          k < 17 ? values[k] : static_cast<std::int32_t>(random()) >> (random() % 31);
      const Q x = Q::FromRaw(a), y = Q::FromRaw(b);
      mismatches += (x / y).raw() != OracleQuotient(a, b);
      mismatches += (x * y).raw() != OracleProduct(a, b);
      mismatches += (x + y).raw() != Saturated(static_cast<std::int64_t>(a) + b);
      mismatches += (x - y).raw() != Saturated(static_cast<std::int64_t>(a) - b);
    }
    mismatches += (-Q::FromRaw(a)).raw() != Saturated(-static_cast<std::int64_t>(a));
  }
  CHECK(mismatches == 0);
  long root_mismatches = 0;
  for (int i = 0; i < 200000; ++i) {
    const std::uint64_t n =
        (static_cast<std::uint64_t>(random()) << 32 | random()) >> (2 + random() % 62);
    root_mismatches += exo::fixed_detail::IntegerSqrt(n) != OracleRoot(n);
  }
  for (std::uint64_t r = 1; r < 200000; r += 7) {  // around perfect squares, where a floor slips
    for (const std::uint64_t n : {r * r - 1, r * r, r * r + 1}) {
      root_mismatches += exo::fixed_detail::IntegerSqrt(n) != OracleRoot(n);
    }
  }
  const std::uint64_t top = (std::uint64_t{1} << 62) - 1;
  root_mismatches += exo::fixed_detail::IntegerSqrt(top) != OracleRoot(top);
  CHECK(root_mismatches == 0);
}

TEST_CASE("fixed: Reciprocal is 1 / x bit for bit, exhaustively over its fast path",
          "[unit][core][fixed]") {
  // Every raw magnitude up to 2^24 + 2^12 (the fast path ends at 2^24 - 1, the division's
  // saturation at 2^9), both signs for every 16th, and the ends of the range.
  long mismatches = 0, checked = 0;
  for (std::int32_t raw = 1; raw <= (1 << 24) + (1 << 12); ++raw) {
    mismatches += exo::Reciprocal(Q::FromRaw(raw)).raw() != OracleQuotient(Q(1).raw(), raw);
    if (raw % 16 == 0) {
      mismatches += exo::Reciprocal(Q::FromRaw(-raw)).raw() != OracleQuotient(Q(1).raw(), -raw);
    }
    ++checked;
  }
  for (const std::int32_t raw : {0, Q::Highest().raw(), Q::Lowest().raw(), Q::Lowest().raw() + 1}) {
    mismatches += exo::Reciprocal(Q::FromRaw(raw)).raw() != OracleQuotient(Q(1).raw(), raw);
  }
  CHECK(checked > (1 << 24));
  CHECK(mismatches == 0);
}

TEST_CASE("fixed: math functions within their stated bounds", "[unit][core][fixed]") {
  const auto sqrt_fixed = [](Q x) { return exo::Sqrt(x); };
  const auto exp_fixed = [](Q x) { return exo::Exp(x); };
  const auto log_fixed = [](Q x) { return exo::Log(x); };
  const auto sin_fixed = [](Q x) { return exo::Sin(x); };
  const auto cos_fixed = [](Q x) { return exo::Cos(x); };
  const auto tanh_fixed = [](Q x) { return exo::Tanh(x); };
  CHECK(WorstExcess(
            0, 2047, 200000, sqrt_fixed, [](double x) { return std::sqrt(x); }, 0) <= 1 * kLsb);
  CHECK(WorstExcess(
            0, 1e-3, 20000, sqrt_fixed, [](double x) { return std::sqrt(x); }, 0) <= 1 * kLsb);
  CHECK(WorstExcess(
            -16, 7.6, 200000, exp_fixed, [](double x) { return std::exp(x); }, 2e-8) <= 2 * kLsb);
  CHECK(WorstExcess(
            1e-5, 2047, 200000, log_fixed, [](double x) { return std::log(x); }, 0) <= 3 * kLsb);
  CHECK(WorstExcess(
            -2047, 2047, 400000, sin_fixed, [](double x) { return std::sin(x); }, 0) <= 2 * kLsb);
  CHECK(WorstExcess(
            -2047, 2047, 400000, cos_fixed, [](double x) { return std::cos(x); }, 0) <= 2 * kLsb);
  CHECK(WorstExcess(
            -10, 10, 200000, tanh_fixed, [](double x) { return std::tanh(x); }, 0) <= 3 * kLsb);
  // SinCos shares one reduction between the two.
  const auto sincos_sin = [](Q x) {
    Q s, c;
    exo::SinCos(x, &s, &c);
    return s;
  };
  const auto sincos_cos = [](Q x) {
    Q s, c;
    exo::SinCos(x, &s, &c);
    return c;
  };
  CHECK(WorstExcess(
            -2047, 2047, 400000, sincos_sin, [](double x) { return std::sin(x); }, 0) <= 2 * kLsb);
  CHECK(WorstExcess(
            -2047, 2047, 400000, sincos_cos, [](double x) { return std::cos(x); }, 0) <= 2 * kLsb);
  // The exponents PowAbs takes the general path for.
  for (const double p : {0.3, 0.8, 1.2, 1.7}) {
    const double worst = WorstExcess(
        1e-3, 50, 50000, [p](Q x) { return exo::PowAbs(x, Q(p)); },
        [p](double x) { return std::pow(x, static_cast<double>(Q(p))); }, 4e-7 * 40);
    INFO("p = " << p);
    CHECK(worst <= 4 * kLsb);
  }
  CHECK(exo::Exp(Q(-20)) == Q(0));
  CHECK(exo::Exp(Q(8)) == Q::Highest());
  CHECK(exo::Log(Q(0)) == Q::Lowest());
  CHECK(exo::Sqrt(Q(-1)) == Q(0));
  CHECK(exo::PowAbs(Q(0), Q(0.3)) == Q(0));
}

TEST_CASE("fixed: an Eigen scalar (fixed-size products, transpose, norms)", "[unit][core][fixed]") {
  Eigen::Matrix<double, 5, 5> a;
  Eigen::Matrix<double, 5, 1> x;
  for (int i = 0; i < 5; ++i) {
    x[i] = 0.3 * i - 0.7;
    for (int j = 0; j < 5; ++j) a(i, j) = std::sin(1.0 + i * 5 + j);
  }
  const Eigen::Matrix<Q, 5, 5> a_fixed = a.cast<Q>();
  const Eigen::Matrix<Q, 5, 1> x_fixed = x.cast<Q>();
  const Eigen::Matrix<double, 5, 1> y = (a_fixed.transpose() * x_fixed).cast<double>();
  const Eigen::Matrix<double, 5, 1> y_exact =
      a.cast<Q>().cast<double>().transpose() * x.cast<Q>().cast<double>();
  CHECK((y - y_exact).cwiseAbs().maxCoeff() <= 5 * kLsb);  // one rounding per product term
  CHECK(std::fabs(static_cast<double>(x_fixed.norm()) - x.cast<Q>().cast<double>().norm()) <=
        8 * kLsb);
  CHECK(x_fixed.allFinite());
  CHECK(Eigen::Matrix<Q, 3, 1>::Zero().squaredNorm() == Q(0));
}
