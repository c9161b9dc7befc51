// SPDX-License-Identifier: MIT
// Scalar helpers the kernels use for every scalar type (double, float; the fixed-point type adds
// its own overloads). Each one is total: defined, finite and odd where it should be, at zero too.
#pragma once

#include <cmath>
#include <type_traits>

namespace exo {

template <typename Scalar>
constexpr bool kIsFloatingPoint = std::is_floating_point_v<Scalar>;

template <typename Scalar>
inline bool IsFinite(Scalar x) {
  return std::isfinite(x);
}

// sign(x) with sign(0) = 0.
template <typename Scalar>
inline Scalar Sign(Scalar x) {
  return x > Scalar(0) ? Scalar(1) : (x < Scalar(0) ? Scalar(-1) : Scalar(0));
}

// |x|^p sign(x), the odd power of the terminal sliding surface and reaching laws; 0 at x = 0 for
// every p > 0 (std::pow(0, p) is 0 there, and the sign factor makes it exactly 0).
template <typename Scalar>
inline Scalar SignedPow(Scalar x, Scalar p) {
  if (x == Scalar(0)) {
    return Scalar(0);
  }
  return Sign(x) * std::pow(std::fabs(x), p);
}

template <typename Scalar>
constexpr Scalar Clamp(Scalar x, Scalar low, Scalar high) {
  return x < low ? low : (x > high ? high : x);
}

}  // namespace exo
