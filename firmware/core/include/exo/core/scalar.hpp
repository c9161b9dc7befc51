// SPDX-License-Identifier: MIT
// Scalar helpers the kernels use for every scalar type (double, float; the fixed-point type adds
// its own overloads in fixed.hpp). Each one is total: defined, finite and odd where it should be,
// at zero too. Kernels call the math unqualified (Sqrt(x), not std::sqrt(x)) so that the
// overload of the scalar type is found, the fixed-point one included.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace exo {

template <typename Scalar>
constexpr bool kIsFloatingPoint = std::is_floating_point_v<Scalar>;

template <typename Scalar>
inline bool IsFinite(Scalar x) {
  return std::isfinite(x);
}

inline double Abs(double x) {
  return std::fabs(x);
}
inline float Abs(float x) {
  return std::fabs(x);
}
inline double Sqrt(double x) {
  return std::sqrt(x);
}
inline float Sqrt(float x) {
  return std::sqrt(x);
}
inline double Sin(double x) {
  return std::sin(x);
}
inline float Sin(float x) {
  return std::sin(x);
}
inline double Cos(double x) {
  return std::cos(x);
}
inline float Cos(float x) {
  return std::cos(x);
}
inline double Log(double x) {
  return std::log(x);
}
inline float Log(float x) {
  return std::log(x);
}
inline double Tanh(double x) {
  return std::tanh(x);
}
inline float Tanh(float x) {
  return std::tanh(x);
}
inline double Floor(double x) {
  return std::floor(x);
}
inline float Floor(float x) {
  return std::floor(x);
}
inline double Pow(double x, double p) {
  return std::pow(x, p);
}
inline float Pow(float x, float p) {
  return std::pow(x, p);
}

// sign(x) with sign(0) = 0.
template <typename Scalar>
inline Scalar Sign(Scalar x) {
  return x > Scalar(0) ? Scalar(1) : (x < Scalar(0) ? Scalar(-1) : Scalar(0));
}

// |x|^p with exact fast paths for the exponents the sliding-mode laws use (0.5, 1, 1.5, 2): one
// square root instead of exp(p log x), and exactly 0 at x = 0. Tested in the order of use per
// joint and tick: 1.5 (the surface's gamma, K2's law), 1 (K1's law).
template <typename Scalar>
inline Scalar PowAbs(Scalar x, Scalar p) {
  const Scalar a = Abs(x);
  if (a == Scalar(0)) {
    return Scalar(0);
  }
  if (p == Scalar(1.5)) {
    return a * Sqrt(a);
  }
  if (p == Scalar(1)) {
    return a;
  }
  if (p == Scalar(0.5)) {
    return Sqrt(a);
  }
  if (p == Scalar(2)) {
    return a * a;
  }
  return Pow(a, p);
}

// |x|^p sign(x), the odd power of the terminal sliding surface and reaching laws; 0 at x = 0 for
// every p > 0 (std::pow(0, p) is 0 there). The sign is a negation, not a product with Sign(x):
// the same value, NaN in giving NaN out.
template <typename Scalar>
inline Scalar SignedPow(Scalar x, Scalar p) {
  const Scalar magnitude = PowAbs(x, p);
  return x < Scalar(0) ? -magnitude : magnitude;
}

// An exponent told apart once, for a caller that raises many values to the same p: PowAbs's
// fast paths for 1 and 1.5 (the sliding-mode laws') without its tests of p.
enum class ExponentKind : std::uint8_t { kOne, kThreeHalves, kOther };
template <typename Scalar>
ExponentKind KindOfExponent(Scalar p) {
  return p == Scalar(1) ? ExponentKind::kOne
                        : (p == Scalar(1.5) ? ExponentKind::kThreeHalves : ExponentKind::kOther);
}
// x^p for x > 0 and p of that kind: PowAbs(x, p), bit for bit.
template <typename Scalar>
inline Scalar PowerOfPositive(Scalar x, ExponentKind kind, Scalar p) {
  return kind == ExponentKind::kOne           ? x
         : kind == ExponentKind::kThreeHalves ? x * Sqrt(x)
                                              : PowAbs(x, p);
}

// |x|^1.5 sgn x: SignedPow's value for p = 1.5, bit for bit, without its tests of p (for a caller
// that told its exponent apart once).
template <typename Scalar>
inline Scalar SignedThreeHalves(Scalar x) {
  const Scalar a = Abs(x);
  const Scalar magnitude = a * Sqrt(a);
  return x < Scalar(0) ? -magnitude : magnitude;
}

// a b + c. float: fused, with one rounding, as the Cortex-M4F's VFMA computes it (-ffp-contract=off
// keeps the compiler from fusing anything on its own) and as the C library's fmaf does on any
// host: the same bits everywhere, so the boards and the host still agree bit for bit, in fewer
// instructions on the board. Every other scalar: the product, then the sum.
template <typename Scalar>
inline Scalar MulAdd(Scalar a, Scalar b, Scalar c) {
  return a * b + c;
}
inline float MulAdd(float a, float b, float c) {
  return std::fma(a, b, c);
}

// a0 b0 + a1 b1 (+ a2 b2), and a b - c d: the model's sums of products (fused_products.hpp), as
// MulAdd chains (fused in float).
template <typename Scalar>
inline Scalar SumOfProducts(Scalar a0, Scalar b0, Scalar a1, Scalar b1, Scalar a2, Scalar b2) {
  return MulAdd(a2, b2, MulAdd(a1, b1, a0 * b0));
}
template <typename Scalar>
inline Scalar SumOfProducts(Scalar a0, Scalar b0, Scalar a1, Scalar b1) {
  return MulAdd(a1, b1, a0 * b0);
}
template <typename Scalar>
inline Scalar DifferenceOfProducts(Scalar a, Scalar b, Scalar c, Scalar d) {
  return MulAdd(a, b, -(c * d));
}

// 1 / x (fixed point has a faster exact one in fixed_math.hpp).
template <typename Scalar>
inline Scalar Reciprocal(Scalar x) {
  return Scalar(1) / x;
}

// exp(x). double: the C library. float: Cody-Waite reduction x = n ln2 + r, |r| <= ln2/2, and a
// degree-6 Taylor polynomial (truncation below 1.3e-7 relative), then 2^n through the exponent
// bits; about 25 instructions on a Cortex-M4F instead of a library call. Saturates to 0 below
// -87 and to FLT_MAX above 88; NaN in, NaN out. Always inlined: in an image with every
// controller GCC's inlining budget ran out and left it a call (docs/performance.md, fourth round).
inline double Exp(double x) {
  return std::exp(x);
}
// Exp of an x known to lie in [-87, 88] (so not NaN), as a caller with a bounded argument has it:
// float skips the range checks (the same polynomial, the same bits); other scalars call Exp.
template <typename Scalar>
[[gnu::always_inline]] inline Scalar ExpInRange(Scalar x) {
  return Exp(x);
}
[[gnu::always_inline]] inline float ExpInRange(float x);
[[gnu::always_inline]] inline float Exp(float x) {
  if (!(x > -87.0F)) {
    return x != x ? x : 0.0F;
  }
  if (x > 88.0F) {
    return 3.4028235e38F;
  }
  return ExpInRange(x);
}
// (e^x - 1) / x by its Taylor polynomial to x^5, in Horner's form (the small-argument kernel of
// ExpInRange and ExpMinusOneInRange).
[[gnu::always_inline]] inline float ExpMinusOneOverX(float x) {
  float p = 1.0F / 720.0F;
  p = MulAdd(p, x, 1.0F / 120.0F);
  p = MulAdd(p, x, 1.0F / 24.0F);
  p = MulAdd(p, x, 1.0F / 6.0F);
  p = MulAdd(p, x, 0.5F);
  return MulAdd(p, x, 1.0F);
}
[[gnu::always_inline]] inline float ExpInRange(float x) {
  constexpr float kLog2e = 1.44269504F;
  constexpr float kLn2High = 0.693145752F;  // ln 2 split so that n * kLn2High is exact
  constexpr float kLn2Low = 1.42860677e-06F;
  // Round to nearest by truncation of t +/- 0.5 (one VCVT, where floorf is a library call).
  const float t = x * kLog2e;
  const std::int32_t exponent = static_cast<std::int32_t>(t + (t >= 0.0F ? 0.5F : -0.5F));
  const float n = static_cast<float>(exponent);
  const float r = (x - n * kLn2High) - n * kLn2Low;
  const float p = MulAdd(ExpMinusOneOverX(r), r, 1.0F);
  // Scale by 2^n: n in [-126, 127] here, so the biased exponent stays normal.
  std::int32_t bits = 0;
  std::memcpy(&bits, &p, sizeof bits);
  bits += static_cast<std::int32_t>(static_cast<std::uint32_t>(exponent) << 23);
  float result = 0;
  std::memcpy(&result, &bits, sizeof result);
  return result;
}

// e^x - 1 for an x known to lie in [0, 88] (the caller's: the reaching law's |s| ln K3, K3 >= 1
// checked with its parameters), whose argument is small inside the boundary layer. Other
// scalars: ExpInRange(x) - 1. float: below 1/8 its Taylor polynomial to x^6 (truncation
// x^7 / 5040 < 1e-9 of x there), in 6 multiply-adds where ExpInRange takes its range reduction
// as well; from 1/8 on ExpInRange(x) - 1. The error stays within ExpInRange's relative to e^x,
// which is what the term adds to K1 + K2 sqrt|s| (tested).
template <typename Scalar>
[[gnu::always_inline]] inline Scalar ExpMinusOneInRange(Scalar x) {
  return ExpInRange(x) - Scalar(1);
}
[[gnu::always_inline]] inline float ExpMinusOneInRange(float x) {
  if (x < 0.125F) {
    return ExpMinusOneOverX(x) * x;
  }
  return ExpInRange(x) - 1.0F;
}

// sin and cos of one angle [rad], as the kinematics need them for every joint. Any scalar: its
// own Sin and Cos. float: one Cody-Waite reduction r = x - n pi/2 (pi/2 in three parts, the
// first of 8 bits so that n * part is exact for |x| < 8192) shared by both, Taylor polynomials on
// |r| <= pi/4 (sin to r^9, cos to r^10: truncation below 3e-8) and the quadrant n mod 4 to pick
// and sign them: within 1.5e-7 of the exact values (tested); on a Cortex-M4F the pair costs about
// half the C library's two calls beyond pi/4 (below pi/4 the library's fast path is as cheap).
// Beyond |x| = 8192, and for NaN, the C library's.
template <typename Scalar>
inline void SinCos(Scalar x, Scalar* sine, Scalar* cosine) {
  *sine = Sin(x);
  *cosine = Cos(x);
}
inline void SinCos(float x, float* sine, float* cosine) {
  if (!(x <= 8192.0F && x >= -8192.0F)) {
    *sine = std::sin(x);
    *cosine = std::cos(x);
    return;
  }
  constexpr float kTwoOverPi = 0.636619772F;
  constexpr float kHalfPiHigh = 1.5703125F;  // 8 significant bits
  constexpr float kHalfPiMiddle = 4.83751296997070312e-4F;
  constexpr float kHalfPiLow = 7.54978995489188216e-8F;
  const float t = x * kTwoOverPi;
  const std::int32_t quadrant = static_cast<std::int32_t>(t + (t >= 0.0F ? 0.5F : -0.5F));
  const float n = static_cast<float>(quadrant);
  const float r = ((x - n * kHalfPiHigh) - n * kHalfPiMiddle) - n * kHalfPiLow;
  const float r2 = r * r;
  float sp = -1.0F / 362880.0F;  // sin r = r (1 - r^2/3! + r^4/5! - ...)
  sp = MulAdd(sp, r2, 1.0F / 5040.0F);
  sp = MulAdd(sp, r2, -1.0F / 120.0F);
  sp = MulAdd(sp, r2, 1.0F / 6.0F);
  const float sin_r = MulAdd(-r * r2, sp, r);
  float cp = -1.0F / 3628800.0F;  // cos r = 1 - r^2/2! + r^4/4! - ...
  cp = MulAdd(cp, r2, 1.0F / 40320.0F);
  cp = MulAdd(cp, r2, -1.0F / 720.0F);
  cp = MulAdd(cp, r2, 1.0F / 24.0F);
  cp = MulAdd(cp, r2, -0.5F);
  const float cos_r = MulAdd(r2, cp, 1.0F);
  switch (static_cast<std::uint32_t>(quadrant) & 3U) {
    case 0:
      *sine = sin_r;
      *cosine = cos_r;
      break;
    case 1:
      *sine = cos_r;
      *cosine = -sin_r;
      break;
    case 2:
      *sine = -sin_r;
      *cosine = -cos_r;
      break;
    default:
      *sine = -cos_r;
      *cosine = sin_r;
      break;
  }
}

template <typename Scalar>
constexpr Scalar Clamp(Scalar x, Scalar low, Scalar high) {
  return x < low ? low : (x > high ? high : x);
}

}  // namespace exo
