// SPDX-License-Identifier: MIT
// Interval type-2 membership functions: each returns the interval [lower, upper] of membership
// grades (LMF, UMF) of a crisp input, with 0 <= lower <= upper <= 1 guaranteed, finite for every
// finite input and 0 for non-finite ones. Product t-norm firing intervals, paper eqs. (45)-(47).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "exo/core/scalar.hpp"

namespace exo::control {

template <typename Scalar>
struct Interval {
  Scalar lower{0};
  Scalar upper{0};
};

enum class MembershipKind : std::uint8_t {
  kGaussianUncertainMean,   // p = {m1, m2, sigma}: mean anywhere in [m1, m2]
  kGaussianUncertainWidth,  // p = {m, sigma_lower, sigma_upper}: sigma_lower <= sigma_upper
  kTriangular,   // p = {a, b, c, la, lb, lc, lh}: UMF triangle a<=b<=c, LMF la<=lb<=lc of height lh
  kTrapezoidal,  // p = {a, b, c, d, la, lb, lc, ld, lh}: UMF and LMF trapezoids, LMF height lh
};

template <typename Scalar>
struct It2Membership {
  MembershipKind kind = MembershipKind::kGaussianUncertainMean;
  std::array<Scalar, 9> p{};
  // Derived by the factories, so that Evaluate() divides by nothing: 1/sigma of the lower and the
  // upper Gaussian [1/input units] and the middle of an uncertain mean.
  Scalar inverse_sigma_lower{0};
  Scalar inverse_sigma_upper{0};
  Scalar mean_midpoint{0};

  static It2Membership GaussianUncertainMean(Scalar m1, Scalar m2, Scalar sigma) {
    const Scalar inverse = Scalar(1) / sigma;
    return {MembershipKind::kGaussianUncertainMean,
            {m1, m2, sigma},
            inverse,
            inverse,
            (m1 + m2) / Scalar(2)};
  }
  static It2Membership GaussianUncertainWidth(Scalar mean, Scalar sigma_lower, Scalar sigma_upper) {
    return {MembershipKind::kGaussianUncertainWidth,
            {mean, sigma_lower, sigma_upper},
            Scalar(1) / sigma_lower,
            Scalar(1) / sigma_upper,
            mean};
  }
  static It2Membership Triangular(Scalar a, Scalar b, Scalar c, Scalar la, Scalar lb, Scalar lc,
                                  Scalar lower_height) {
    return {MembershipKind::kTriangular, {a, b, c, la, lb, lc, lower_height}};
  }
  static It2Membership Trapezoidal(Scalar a, Scalar b, Scalar c, Scalar d, Scalar la, Scalar lb,
                                   Scalar lc, Scalar ld, Scalar lower_height) {
    return {MembershipKind::kTrapezoidal, {a, b, c, d, la, lb, lc, ld, lower_height}};
  }

  // Checks the parameters once, at configuration: widths positive, corners ordered, heights in
  // (0, 1], LMF inside the UMF's support, the derived values consistent.
  bool Valid() const {
    auto ordered = [](Scalar a, Scalar b) { return a <= b; };
    for (const Scalar value : p) {
      if (!IsFinite(value)) {
        return false;
      }
    }
    switch (kind) {
      // The derived values must be the factories' (a set built without them would evaluate to 1).
      case MembershipKind::kGaussianUncertainMean:
        return ordered(p[0], p[1]) && p[2] > Scalar(0) && inverse_sigma_upper == Scalar(1) / p[2] &&
               inverse_sigma_lower == inverse_sigma_upper &&
               mean_midpoint == (p[0] + p[1]) / Scalar(2);
      case MembershipKind::kGaussianUncertainWidth:
        return p[1] > Scalar(0) && ordered(p[1], p[2]) && inverse_sigma_lower == Scalar(1) / p[1] &&
               inverse_sigma_upper == Scalar(1) / p[2] && mean_midpoint == p[0];
      case MembershipKind::kTriangular:
        return ordered(p[0], p[1]) && ordered(p[1], p[2]) && p[0] < p[2] && ordered(p[3], p[4]) &&
               ordered(p[4], p[5]) && p[3] < p[5] && ordered(p[0], p[3]) && ordered(p[5], p[2]) &&
               p[6] > Scalar(0) && p[6] <= Scalar(1);
      case MembershipKind::kTrapezoidal:
        return ordered(p[0], p[1]) && ordered(p[1], p[2]) && ordered(p[2], p[3]) && p[0] < p[3] &&
               ordered(p[4], p[5]) && ordered(p[5], p[6]) && ordered(p[6], p[7]) && p[4] < p[7] &&
               ordered(p[0], p[4]) && ordered(p[7], p[3]) && p[8] > Scalar(0) && p[8] <= Scalar(1);
    }
    return false;
  }

  Interval<Scalar> Evaluate(Scalar x) const {
    if (!IsFinite(x)) {
      return {};
    }
    Interval<Scalar> grade;
    switch (kind) {
      case MembershipKind::kGaussianUncertainMean: {
        const Scalar m1 = p[0], m2 = p[1], inverse_sigma = inverse_sigma_upper;
        grade.upper = x < m1   ? Gaussian(x, m1, inverse_sigma)
                      : x > m2 ? Gaussian(x, m2, inverse_sigma)
                               : Scalar(1);
        // The lower grade is the smaller of the two extreme Gaussians: the farther mean.
        grade.lower = Gaussian(x, x <= mean_midpoint ? m2 : m1, inverse_sigma);
        break;
      }
      case MembershipKind::kGaussianUncertainWidth:
        grade.upper = Gaussian(x, p[0], inverse_sigma_upper);
        grade.lower = Gaussian(x, p[0], inverse_sigma_lower);
        break;
      case MembershipKind::kTriangular:
        grade.upper = Trapezoid(x, p[0], p[1], p[1], p[2], Scalar(1));
        grade.lower = Trapezoid(x, p[3], p[4], p[4], p[5], p[6]);
        break;
      case MembershipKind::kTrapezoidal:
        grade.upper = Trapezoid(x, p[0], p[1], p[2], p[3], Scalar(1));
        grade.lower = Trapezoid(x, p[4], p[5], p[6], p[7], p[8]);
        break;
    }
    // Rounding must not invert the interval.
    grade.lower = grade.lower < grade.upper ? grade.lower : grade.upper;
    return grade;
  }

 private:
  static Scalar Gaussian(Scalar x, Scalar mean, Scalar inverse_sigma) {
    const Scalar z = (x - mean) * inverse_sigma;
    return Exp(Scalar(-0.5) * z * z);  // underflows to 0, never NaN, for finite x
  }
  // Trapezoid with feet a, d, shoulders b, c and height h; vertical edges where a == b or c == d.
  static Scalar Trapezoid(Scalar x, Scalar a, Scalar b, Scalar c, Scalar d, Scalar h) {
    if (x < a || x > d) {
      return Scalar(0);
    }
    if (x < b) {
      return h * (x - a) / (b - a);  // b > a here since a <= x < b
    }
    if (x <= c) {
      return h;
    }
    return h * (d - x) / (d - c);  // d > c here since c < x <= d
  }
};

// Firing interval of each rule by the product t-norm, eqs. (45)-(47):
//   lower_j = prod_i lower grade of input i in rule j's set, upper_j likewise.
// `antecedents[j][i]` is the index of rule j's set on input i.
template <typename Scalar, int kInputs, int kSets, int kRules>
void FiringIntervals(const std::array<std::array<It2Membership<Scalar>, kSets>, kInputs>& sets,
                     const std::array<std::array<std::uint8_t, kInputs>, kRules>& antecedents,
                     const std::array<Scalar, kInputs>& inputs, std::array<Scalar, kRules>* lower,
                     std::array<Scalar, kRules>* upper) {
  if constexpr (kInputs == 1) {
    // One input (the gain FIS): a rule's firing is its set's grade, the product of one factor.
    for (int j = 0; j < kRules; ++j) {
      const Interval<Scalar> g = sets[0][antecedents[j][0]].Evaluate(inputs[0]);
      (*lower)[j] = g.lower;
      (*upper)[j] = g.upper;
    }
    return;
  }
  std::array<std::array<Interval<Scalar>, kSets>, kInputs> grades;
  for (int i = 0; i < kInputs; ++i) {
    for (int m = 0; m < kSets; ++m) {
      grades[i][m] = sets[i][m].Evaluate(inputs[i]);
    }
  }
  for (int j = 0; j < kRules; ++j) {
    Scalar lo(1);
    Scalar hi(1);
    for (int i = 0; i < kInputs; ++i) {
      const Interval<Scalar>& g = grades[i][antecedents[j][i]];
      lo = lo * g.lower;
      hi = hi * g.upper;
    }
    (*lower)[j] = lo;
    (*upper)[j] = hi;
  }
}

}  // namespace exo::control
