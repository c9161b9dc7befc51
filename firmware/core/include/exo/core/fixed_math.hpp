// SPDX-License-Identifier: MIT
// The math of Fixed<F> (fixed.hpp has the bounds of each function against double): Q2.30
// polynomial kernels, Sqrt, Exp, Log, Sin, Cos, Tanh, Pow. Included by fixed.hpp; include that.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "exo/core/fixed.hpp"

namespace exo {

namespace fixed_detail {

// Q2.30 helpers for the polynomial kernels: values in (-2, 2), products rounded. Signed values
// are scaled up by multiplying (a left shift of a negative value is undefined before C++20) and
// down by an arithmetic right shift (floor; what GCC and Clang do, and the rounding assumes).
inline constexpr int kQ30 = 30;
constexpr std::int32_t MulQ30(std::int32_t a, std::int32_t b) {
  return static_cast<std::int32_t>((static_cast<std::int64_t>(a) * b + (std::int64_t{1} << 29)) >>
                                   kQ30);
}
constexpr std::int32_t Q30(double v) {
  return static_cast<std::int32_t>(v * 1073741824.0 + (v >= 0 ? 0.5 : -0.5));
}

// IntegerSqrt's 1/sqrt(x / 2^30) in Q31 at the geometric middle of each interval of the top six
// bits k = 16..63 of x: at most 1.5 % off. At namespace scope: a table local to the function was
// copied to the stack on every call (192 bytes, 129 of its 212 instructions on a Cortex-M3).
inline constexpr std::uint32_t kInverseRootQ31[48] = {
    2115181459U, 2053806388U, 1997484097U, 1945556994U, 1897481430U, 1852803502U, 1811140857U,
    1772168805U, 1735609603U, 1701224066U, 1668804948U, 1638171658U, 1609166007U, 1581648755U,
    1555496792U, 1530600810U, 1506863375U, 1484197319U, 1462524387U, 1441774103U, 1421882800U,
    1402792795U, 1384451691U, 1366811762U, 1349829437U, 1333464844U, 1317681415U, 1302445543U,
    1287726281U, 1273495077U, 1259725540U, 1246393235U, 1233475500U, 1220951284U, 1208801003U,
    1197006413U, 1185550488U, 1174417326U, 1163592048U, 1153060720U, 1142810274U, 1132828443U,
    1123103694U, 1113625178U, 1104382676U, 1095366553U, 1086567716U, 1077977574U,
};

// floor(sqrt(n)) for n < 2^62, exact. n is normalised by an even shift into [2^62, 2^64), its top
// word x (x / 2^30 in [1, 4)) gets 1/sqrt from a 48-entry table (under 1.5 % off) and three
// Newton steps y <- y (3 - x y^2) / 2 in 32-bit unsigned multiplies (relative error 1.5e-2 ->
// 3.4e-4 -> 1.7e-7, then the 32-bit products' own 1e-9); x y is then sqrt(n) within a few units,
// which the last loops, bounded, correct to the exact floor with 64-bit squares. Sqrt costs 83
// instructions on a Cortex-M3 this way, 542 with the 32 bit-by-bit iterations of 64-bit shifts
// and compares it replaces (`bench: math sqrt cm3`); tested against that oracle in fixed_test.
constexpr std::uint32_t IntegerSqrt(std::uint64_t n) {
  if (n == 0) return 0;
  const int even_shift = __builtin_clzll(n) & ~1;
  const std::uint64_t m = n << even_shift;
  const auto x = static_cast<std::uint32_t>(m >> 32);  // Q30, [1, 4)
  std::uint32_t y = kInverseRootQ31[(x >> 26) - 16];   // Q31, (0.5, 1]
  for (int step = 0; step < 3; ++step) {
    const auto y2 = static_cast<std::uint32_t>((static_cast<std::uint64_t>(y) * y) >> 31);  // Q31
    const auto t = static_cast<std::uint32_t>((static_cast<std::uint64_t>(x) * y2) >> 31);  // Q30
    y = static_cast<std::uint32_t>((static_cast<std::uint64_t>(y) * ((3U << 30) - t)) >> 31);
  }
  // sqrt(m) = sqrt(x / 2^30) 2^31 = x y / 2^30; then undo the normalisation.
  const std::uint64_t root_m = (static_cast<std::uint64_t>(x) * y) >> 30;
  std::uint64_t r = root_m >> (even_shift / 2);
  for (int fix = 0; fix < 8 && r * r > n; ++fix) --r;
  for (int fix = 0; fix < 8 && (r + 1) * (r + 1) <= n; ++fix) ++r;
  return static_cast<std::uint32_t>(r);
}

// Converts a Q2.30 value to Q(31-F).F, rounded.
template <int F>
constexpr std::int32_t FromQ30(std::int64_t q30) {
  return static_cast<std::int32_t>((q30 + (std::int64_t{1} << (kQ30 - F - 1))) >> (kQ30 - F));
}

}  // namespace fixed_detail

template <int F>
constexpr bool IsFinite(Fixed<F>) {
  return true;
}

template <int F>
constexpr Fixed<F> Abs(Fixed<F> x) {
  return x.raw() < 0 ? -x : x;
}

// 1 / x, the same bits as Fixed's division 2^(2F) / raw (truncated, saturated), by 32-bit
// divisions where the quotient is below 2^31 and raw below 2^24: 2^31 / raw, then the remainder
// and the dividend's remaining 2F - 31 zero bits, at most eight at a time, so that remainder x 2^k
// stays below 2^32 (a Cortex-M3's UDIV is 2 to 12 cycles; the library's 64-bit division about 70
// instructions). Other inputs take the division.
template <int F>
inline Fixed<F> Reciprocal(Fixed<F> x) {
  static_assert(2 * F >= 31, "the first quotient digit is 2^31 / raw");
  const std::int32_t raw = x.raw();
  const std::uint32_t magnitude =
      raw < 0 ? 0U - static_cast<std::uint32_t>(raw) : static_cast<std::uint32_t>(raw);
  constexpr std::uint32_t kSmallest = (std::uint32_t{1} << (2 * F - 31)) + 1;  // quotient < 2^31
  constexpr std::uint32_t kLargest = (std::uint32_t{1} << 24) - 1;
  if (magnitude < kSmallest || magnitude > kLargest) {
    return Fixed<F>(1) / x;
  }
  std::uint32_t quotient = 0x80000000U / magnitude;
  std::uint32_t remainder = 0x80000000U - quotient * magnitude;
  for (int bits = 2 * F - 31; bits > 0; bits -= 8) {
    const int k = bits < 8 ? bits : 8;
    const std::uint32_t dividend = remainder << k;
    const std::uint32_t digit = dividend / magnitude;
    remainder = dividend - digit * magnitude;
    quotient = (quotient << k) + digit;
  }
  const auto magnitude_quotient = static_cast<std::int32_t>(quotient);
  return Fixed<F>::FromRaw(raw < 0 ? -magnitude_quotient : magnitude_quotient);
}

// a b - c d by a subtraction, not the negation the generic MulAdd chain needs for a fused float:
// the same bits unless c d saturates at the bottom of the range, where this one is exact.
// Always inlined: the model's cross products call it about 130 times a step, and out of line
// (as GCC left it in the production image) each call cost as much again in its call and spills.
template <int F>
[[gnu::always_inline]] inline Fixed<F> DifferenceOfProducts(Fixed<F> a, Fixed<F> b, Fixed<F> c,
                                                            Fixed<F> d) {
  return a * b - c * d;
}

template <int F>
constexpr Fixed<F> Floor(Fixed<F> x) {
  return Fixed<F>::FromRaw(static_cast<std::int32_t>(x.raw() & ~(Fixed<F>::kRawOne - 1)));
}

template <int F>
constexpr Fixed<F> Sqrt(Fixed<F> x) {
  if (x.raw() <= 0) return Fixed<F>(0);
  return Fixed<F>::FromRaw(static_cast<std::int32_t>(
      fixed_detail::IntegerSqrt(static_cast<std::uint64_t>(x.raw()) << F)));
}

// Always inlined, as Exp(float): in the image with every controller GCC's inlining budget ran out
// and the gain FIS's four exponentials per firing became calls.
template <int F>
[[gnu::always_inline]] constexpr Fixed<F> Exp(Fixed<F> x) {
  using namespace fixed_detail;
  constexpr double kLn2 = 0.69314718055994530942;
  // Below this e^x is under half an LSB; above ln(highest) it saturates.
  if (x < Fixed<F>(-(F + 1) * kLn2)) return Fixed<F>(0);
  if (x > Fixed<F>(static_cast<double>(31 - F) * kLn2 - 1e-6)) return Fixed<F>::Highest();
  // n = round(x / ln 2), r = x - n ln 2 in [-ln2/2, ln2/2], in Q2.30.
  const std::int64_t x_q30 = static_cast<std::int64_t>(x.raw()) * (std::int64_t{1} << (kQ30 - F));
  const std::int64_t ln2_q30 = Q30(kLn2);
  // round(x / ln 2) by a multiply with 1/ln 2 in Q30 (a 64-bit division cost about 130
  // instructions on a Cortex-M3); near a tie n may differ from the exact rounding by one, which
  // leaves |r| within 1e-8 of ln2/2, inside the polynomial's bound.
  constexpr std::int64_t kInverseLn2Q30 = Q30(1.0 / kLn2);
  const std::int64_t n =
      (static_cast<std::int64_t>(x.raw()) * kInverseLn2Q30 + (std::int64_t{1} << (F + kQ30 - 1))) >>
      (F + kQ30);
  const std::int32_t r = static_cast<std::int32_t>(x_q30 - n * ln2_q30);
  // e^r = sum r^k / k!, k <= 7 (remainder below 2e-9 for |r| <= 0.347), Horner in Q2.30.
  std::int32_t p = Q30(1.0 / 5040.0);
  p = MulQ30(p, r) + Q30(1.0 / 720.0);
  p = MulQ30(p, r) + Q30(1.0 / 120.0);
  p = MulQ30(p, r) + Q30(1.0 / 24.0);
  p = MulQ30(p, r) + Q30(1.0 / 6.0);
  p = MulQ30(p, r) + Q30(0.5);
  p = MulQ30(p, r) + Q30(1.0);
  p = MulQ30(p, r) + Q30(1.0);  // e^r in [0.70, 1.42]: fits Q2.30
  // e^x = e^r 2^n, rounded into Q(31-F).F.
  const int shift = kQ30 - F - static_cast<int>(n);
  std::int64_t raw = 0;
  if (shift > 0) {
    raw = (static_cast<std::int64_t>(p) + (std::int64_t{1} << (shift - 1))) >> shift;
  } else {
    raw = static_cast<std::int64_t>(p) << (-shift);
  }
  return Fixed<F>::FromRaw(Fixed<F>::Saturate(raw));
}

template <int F>
constexpr Fixed<F> Log(Fixed<F> x) {
  using namespace fixed_detail;
  if (x.raw() <= 0) return Fixed<F>::Lowest();
  // x = m 2^e with m in [1, 2): e from the leading bit.
  std::uint32_t v = static_cast<std::uint32_t>(x.raw());
  int leading = 0;  // index of the highest set bit
  for (int b = 30; b >= 0; --b) {
    if ((v >> b) & 1U) {
      leading = b;
      break;
    }
  }
  const int e = leading - F;
  // m in Q2.30.
  const std::int64_t m = leading <= kQ30 ? static_cast<std::int64_t>(v) << (kQ30 - leading)
                                         : static_cast<std::int64_t>(v) >> (leading - kQ30);
  // log m = 2 atanh(u), u = (m - 1)/(m + 1) in [0, 1/3].
  const std::int32_t u = static_cast<std::int32_t>(((m - (std::int64_t{1} << kQ30)) << kQ30) /
                                                   (m + (std::int64_t{1} << kQ30)));
  const std::int32_t u2 = MulQ30(u, u);
  std::int32_t s = Q30(1.0 / 13.0);
  s = MulQ30(s, u2) + Q30(1.0 / 11.0);
  s = MulQ30(s, u2) + Q30(1.0 / 9.0);
  s = MulQ30(s, u2) + Q30(1.0 / 7.0);
  s = MulQ30(s, u2) + Q30(1.0 / 5.0);
  s = MulQ30(s, u2) + Q30(1.0 / 3.0);
  s = MulQ30(s, u2) + Q30(1.0);
  const std::int64_t log_m = 2 * static_cast<std::int64_t>(MulQ30(s, u));
  const std::int64_t total = static_cast<std::int64_t>(e) * Q30(0.69314718055994530942) + log_m;
  return Fixed<F>::FromRaw(
      Fixed<F>::Saturate((total + (std::int64_t{1} << (kQ30 - F - 1))) >> (kQ30 - F)));
}

namespace fixed_detail {

// sin(r) for r in [-pi/2, pi/2] (Q30 in 64 bits: r^2 reaches 2.47, beyond Q2.30), Taylor to
// r^13 (remainder below 6e-10).
constexpr std::int64_t Mul30(std::int64_t a, std::int64_t b) {
  return (a * b + (std::int64_t{1} << 29)) >> kQ30;
}
constexpr std::int64_t SinQ30(std::int64_t r) {
  const std::int64_t r2 = Mul30(r, r);
  std::int64_t p = Q30(-1.0 / 6227020800.0);
  p = Mul30(p, r2) + Q30(1.0 / 39916800.0);
  p = Mul30(p, r2) + Q30(-1.0 / 362880.0);
  p = Mul30(p, r2) + Q30(1.0 / 5040.0);
  p = Mul30(p, r2) + Q30(-1.0 / 120.0);
  p = Mul30(p, r2) + Q30(1.0 / 6.0);
  // sin r = r (1 - r^2 p)
  return Mul30(r, Q30(1.0) - Mul30(r2, p));
}

}  // namespace fixed_detail

template <int F>
constexpr Fixed<F> Sin(Fixed<F> x) {
  using namespace fixed_detail;
  constexpr double kPi = 3.14159265358979323846;
  // Reduce x to [-pi, pi] in Q(2^-40) precision: x - round(x / 2 pi) 2 pi.
  constexpr std::int64_t kTwoPiQ40 = static_cast<std::int64_t>(2.0 * kPi * 1099511627776.0 + 0.5);
  const std::int64_t x_q40 = static_cast<std::int64_t>(x.raw()) * (std::int64_t{1} << (40 - F));
  // Joint angles are within a turn: the 64-bit division only runs beyond it.
  const std::int64_t turns =
      x_q40 > kTwoPiQ40 || x_q40 < -kTwoPiQ40 ? x_q40 / kTwoPiQ40 : std::int64_t{0};
  std::int64_t rest = x_q40 - turns * kTwoPiQ40;
  if (rest > kTwoPiQ40 / 2) rest -= kTwoPiQ40;
  if (rest < -kTwoPiQ40 / 2) rest += kTwoPiQ40;
  // Fold to [-pi/2, pi/2]: sin(pi - r) = sin r.
  constexpr std::int64_t kPiQ40 = kTwoPiQ40 / 2;
  if (rest > kPiQ40 / 2) rest = kPiQ40 - rest;
  if (rest < -kPiQ40 / 2) rest = -kPiQ40 - rest;
  const std::int64_t r = (rest + (std::int64_t{1} << 9)) >> 10;  // Q30
  return Fixed<F>::FromRaw(FromQ30<F>(SinQ30(r)));
}

template <int F>
constexpr Fixed<F> Cos(Fixed<F> x) {
  // cos x = sin(x + pi/2), the shift added at Q(2^-40) inside Sin would need a wider argument;
  // adding pi/2 in Q(31-F).F costs half an LSB of phase, below the kernel's bound.
  constexpr double kHalfPi = 1.57079632679489661923;
  const std::int64_t shifted = static_cast<std::int64_t>(x.raw()) + Fixed<F>(kHalfPi).raw();
  // Keep the argument in range: subtract a full turn when adding would overflow.
  constexpr std::int64_t kTwoPi =
      static_cast<std::int64_t>(6.28318530717958647692 * (1 << F) + 0.5);
  const std::int64_t wrapped =
      shifted > std::numeric_limits<std::int32_t>::max() ? shifted - kTwoPi : shifted;
  return Sin(Fixed<F>::FromRaw(static_cast<std::int32_t>(wrapped)));
}

template <int F>
constexpr Fixed<F> Tanh(Fixed<F> x) {
  const Fixed<F> a = Abs(x);
  if (a > Fixed<F>(8)) return x.raw() < 0 ? Fixed<F>(-1) : Fixed<F>(1);
  // tanh a = (1 - e^(-2a)) / (1 + e^(-2a)): e^(-2a) is in (0, 1], where Exp is most accurate.
  const Fixed<F> e = Exp(-(a + a));
  const Fixed<F> t = (Fixed<F>(1) - e) / (Fixed<F>(1) + e);
  return x.raw() < 0 ? -t : t;
}

template <int F>
constexpr Fixed<F> Pow(Fixed<F> a, Fixed<F> p) {
  if (a.raw() <= 0) return Fixed<F>(0);
  return Exp(p * Log(a));
}

// The names Eigen's internals look up by argument-dependent lookup.
template <int F>
constexpr Fixed<F> abs(Fixed<F> x) {
  return Abs(x);
}
template <int F>
constexpr Fixed<F> sqrt(Fixed<F> x) {
  return Sqrt(x);
}
template <int F>
constexpr bool isfinite(Fixed<F>) {
  return true;
}
template <int F>
constexpr bool isnan(Fixed<F>) {
  return false;
}
template <int F>
constexpr bool isinf(Fixed<F>) {
  return false;
}

}  // namespace exo
