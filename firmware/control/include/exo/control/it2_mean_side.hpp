// SPDX-License-Identifier: MIT
// Eq. (52)'s side of a weighted mean for the adaptive gains' in-place reduction
// (adaptive_gain.hpp): floating point divides, fixed point compares with the same quotient without
// dividing.
#pragma once

#include <cstdint>

#include "exo/core/fixed.hpp"

namespace exo::control {

// The side of the weighted mean num / den (den > 0) a centre lies on, eq. (52)'s sgn(y_i - mean):
// +1, -1 or 0, with the mean exactly as the scalar's division gives it. Floating point divides.
template <typename Scalar>
class MeanSide {
 public:
  MeanSide(Scalar num, Scalar den) : mean_(num / den) {}
  int Of(Scalar centre) const { return centre > mean_ ? 1 : (centre < mean_ ? -1 : 0); }

 private:
  Scalar mean_;
};
// Fixed point compares with the quotient q = trunc(n / d), n = num raw 2^F, d = den raw, without
// computing it (a 64-bit division is a library call of about 70 instructions on a Cortex-M3). For
// an integer c and n >= 0, q = floor(n / d): c > q iff c d >= n + 1, c < q iff c d <= n - d; for
// n < 0, q = ceil(n / d): c > q iff c d >= n + d, c < q iff c d <= n - 1. The division saturates
// only for |mean| >= 2^(31 - F), and the means here are within 1/2 of the centres' range
// (the box, below 2^(30 - F)): the same answers, bit for bit. |c d| < 2^62, |n| < 2^(31 + F).
template <int F>
class MeanSide<Fixed<F>> {
 public:
  MeanSide(Fixed<F> num, Fixed<F> den) : den_(den.raw()) {
    const std::int64_t n = static_cast<std::int64_t>(num.raw()) * Fixed<F>::kRawOne;
    above_from_ = n >= 0 ? n + 1 : n + den_;
    below_to_ = n >= 0 ? n - den_ : n - 1;
  }
  int Of(Fixed<F> centre) const {
    const std::int64_t scaled = WideProduct(centre.raw(), den_);
    return scaled >= above_from_ ? 1 : (scaled <= below_to_ ? -1 : 0);
  }

 private:
  std::int32_t den_;
  std::int64_t above_from_;  // c d from here up: c above q
  std::int64_t below_to_;    // c d up to here: c below q
};

}  // namespace exo::control
