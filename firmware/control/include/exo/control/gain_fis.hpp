// SPDX-License-Identifier: MIT
// The IT2 FIS that adapts the AFITSM switching gains (paper section 3.4: "the fuzzy input is the
// error"). The paper gives no membership functions; this is the documented choice
// (docs/control.md): one input, the joint's interaction-torque error e [N m], five Gaussian sets
// with uncertain mean (NB, NS, Z, PS, PB) centred at -2, -1, 0, 1, 2 times `error_scale_nm`, each
// mean uncertain by +/- 10 % of the scale, width 0.5 scale; rule i fires on set i.
#pragma once

#include <array>

#include "exo/control/it2_fis.hpp"
#include "exo/core/scalar.hpp"
#include "exo/status.hpp"

namespace exo::control {

constexpr int kGainFisSets = 5;
constexpr int kGainFisRules = 5;

template <typename Scalar, ReducerSet kReducers = kAllReducers>
using GainFis = It2Fis<Scalar, 1, kGainFisSets, kGainFisRules, kReducers>;

// GainFisFiring below is built on this layout (spacing, spread and width in units of the scale);
// its test compares the two, so a change here that it does not follow fails there.
template <typename Scalar>
typename GainFis<Scalar>::Sets MakeGainFisSets(Scalar error_scale_nm) {
  typename GainFis<Scalar>::Sets sets{};
  for (int m = 0; m < kGainFisSets; ++m) {
    const Scalar centre = static_cast<Scalar>(m - 2) * error_scale_nm;
    const Scalar spread = Scalar(0.1) * error_scale_nm;
    sets[0][m] = It2Membership<Scalar>::GaussianUncertainMean(centre - spread, centre + spread,
                                                              Scalar(0.5) * error_scale_nm);
  }
  return sets;
}

inline GainFis<float>::Antecedents MakeGainFisRules() {
  GainFis<float>::Antecedents rules{};
  for (int j = 0; j < kGainFisRules; ++j) {
    rules[j][0] = static_cast<std::uint8_t>(j);
  }
  return rules;
}

// The firing of the gain FIS, the same function as It2Fis::Fire on MakeGainFisSets, computed
// from the sets' structure. In units of the scale (v = x / scale) the ten Gaussians (two extreme
// means per set) lie on two grids of unit spacing, m1_k = k - 2 - 0.1 and m2_k = k - 2 + 0.1, with
// sigma = 1/2, and neighbours on a grid differ by a factor that changes geometrically along it:
//   A_{k+1} / A_k = exp(4 (v - m1_k) - 2),  the next factor = this one times exp(-4),
// the second grid's factor being the first's times exp(-0.8) (exp(+0.8) downwards). Four
// exponentials at the set nearest v (its two Gaussians, the factor up and the factor down) give
// all ten, where the sets take ten. The recurrence runs outwards from that set, so the values
// fall away from it (only the first factor can exceed 1, by at most e^0.4), and outside the grid
// only the decaying direction runs: nothing overflows. The normalised
// input makes every constant of the recurrence exact and the rounding independent of the scale:
// within 1e-12 of the sets' firing in double, 1e-6 in float and 8 LSB in Q11.20 (tested over
// the whole input range).
template <typename Scalar>
class GainFisFiring {
 public:
  using Firing = std::array<Scalar, kGainFisSets>;

  // The sets of MakeGainFisSets(error_scale_nm) [N m].
  Status Configure(Scalar error_scale_nm) {
    if (!IsFinite(error_scale_nm) || !(error_scale_nm > Scalar(0))) {
      return Status::kInvalidArgument;
    }
    const Scalar inverse_scale = Scalar(1) / error_scale_nm;
    if (!IsFinite(inverse_scale)) {  // a scale so small that every error would be out of the grid
      return Status::kInvalidArgument;
    }
    inverse_scale_ = inverse_scale;
    return Status::kOk;
  }

  // Firing interval of each rule (rule k fires on set k) for the error x [N m]; a non-finite x
  // fires nothing, as It2Membership::Evaluate.
  [[gnu::noinline]] void Fire(Scalar x, Firing* lower, Firing* upper) const {
    if (!IsFinite(x)) {
      lower->fill(Scalar(0));
      upper->fill(Scalar(0));
      return;
    }
    const Scalar v = x * inverse_scale_;
    const int nearest = Nearest(v);  // the set whose centre k - 2 is nearest v
    // Offsets from the nearest set's two means: a from m1 = c - 0.1, b from m2 = c + 0.1.
    const Scalar u = v - Scalar(nearest - 2);
    const Scalar a = u + kHalfSpread;
    const Scalar b = u - kHalfSpread;
    Firing first, second;  // Gaussians about every m1 and every m2: exp(-2 d^2)
    const Scalar a_term = Scalar(4) * a;
    const bool upwards = nearest + 1 < kGainFisSets;
    const bool downwards = nearest > 0;
    Scalar ratio_up(0);
    if (kIsFloatingPoint<Scalar> && Abs(u) <= Scalar(0.5)) {
      // Within half a unit of a centre, a lies in [-0.4, 0.6] and one exponential g = exp(0.8 a)
      // gives both the other Gaussian, exp(-2 b^2) = exp(-2 a^2) g exp(-0.08), and the upward
      // factor exp(4 a - 2) = g^5 exp(-2). Both exponents lie in [-0.72, 0.48]: no range checks.
      first[nearest] = ExpInRange(Scalar(-2) * (a * a));
      const Scalar g = ExpInRange(Scalar(0.8) * a);
      const Scalar g2 = g * g;
      second[nearest] = first[nearest] * g * kExpMinusSquaredSpread;
      ratio_up = upwards ? g2 * g2 * g * kExpMinusTwo : Scalar(0);
    } else {
      first[nearest] = Exp(Scalar(-2) * (a * a));
      second[nearest] = Exp(Scalar(-2) * (b * b));
      ratio_up = upwards ? Exp(a_term - Scalar(2)) : Scalar(0);
    }
    // Both factors exist only inside the grid, where 4a - 2 lies in [-3.6, 0.4]: there the
    // downward one is exp(-4) / the upward one, a division instead of an exponential in floating
    // point (fixed point's division is a 64-bit one and keeps the exponential).
    const Scalar ratio_down = !downwards                              ? Scalar(0)
                              : (kIsFloatingPoint<Scalar> && upwards) ? kRatioStep / ratio_up
                                                                      : Exp(-a_term - Scalar(2));
    if (upwards) {
      Scalar ratio = ratio_up;
      Scalar ratio_second = ratio * kSecondGridUp;
      for (int k = nearest + 1; k < kGainFisSets; ++k) {
        first[k] = first[k - 1] * ratio;
        second[k] = second[k - 1] * ratio_second;
        ratio = ratio * kRatioStep;
        ratio_second = ratio_second * kRatioStep;
      }
    }
    if (downwards) {
      Scalar ratio = ratio_down;
      Scalar ratio_second = ratio * kSecondGridDown;
      for (int k = nearest - 1; k >= 0; --k) {
        first[k] = first[k + 1] * ratio;
        second[k] = second[k + 1] * ratio_second;
        ratio = ratio * kRatioStep;
        ratio_second = ratio_second * kRatioStep;
      }
    }
    // As It2Membership::Evaluate: the upper grade is 1 between the means, else the nearer mean's
    // Gaussian; the lower grade the farther mean's, never above the upper. A set below the
    // nearest one has its centre more than half a unit under v (so v is past both its means) and
    // a set above it more than half a unit over v: only the nearest set needs the comparisons.
    const auto store = [lower, upper](int k, Scalar up, Scalar lo) {
      (*upper)[k] = up;
      (*lower)[k] = lo < up ? lo : up;
    };
    for (int k = 0; k < nearest; ++k) {
      store(k, second[k], first[k]);
    }
    const Scalar centre = Scalar(nearest - 2);
    if (v <= centre) {
      store(nearest, v < centre - kHalfSpread ? first[nearest] : Scalar(1), second[nearest]);
    } else {
      store(nearest, v > centre + kHalfSpread ? second[nearest] : Scalar(1), first[nearest]);
    }
    for (int k = nearest + 1; k < kGainFisSets; ++k) {
      store(k, first[k], second[k]);
    }
  }

 private:
  static constexpr Scalar kHalfSpread = Scalar(0.1);                             // of a mean
  static constexpr Scalar kRatioStep = Scalar(0.018315638888734179);             // exp(-4)
  static constexpr Scalar kSecondGridUp = Scalar(0.44932896411722156);           // exp(-0.8)
  static constexpr Scalar kSecondGridDown = Scalar(2.2255409284924676);          // exp(0.8)
  static constexpr Scalar kExpMinusSquaredSpread = Scalar(0.92311634638663578);  // exp(-0.08)
  static constexpr Scalar kExpMinusTwo = Scalar(0.13533528323661270);            // exp(-2)

  // How many of the boundaries k - 1.5 (k = 0 .. 3) lie below v [units of the scale]. Floating
  // point truncates x = v + 1.5 to t and compares once: the rounded sum is within an ulp of the
  // true one, so the count is t or t + 1, and v > t - 1.5 (exact) decides. Four compares cost
  // the Cortex-M4F about 13 instructions a firing more. Fixed point counts.
  static int Nearest(Scalar v) {
    constexpr int kLast = kGainFisSets - 1;
    if constexpr (kIsFloatingPoint<Scalar>) {
      const Scalar x = v + Scalar(1.5);
      // Converted only inside [0, kLast): a NaN (which Fire's check keeps out) takes set 0.
      const int t = x > Scalar(0) ? (x < Scalar(kLast) ? static_cast<int>(x) : kLast) : 0;
      return t < kLast && v > Scalar(t) - Scalar(1.5) ? t + 1 : t;
    } else {
      int nearest = 0;
      for (int k = 0; k < kLast; ++k) {
        nearest += v > Scalar(k) - Scalar(1.5) ? 1 : 0;
      }
      return nearest;
    }
  }

  Scalar inverse_scale_{1};  // [1/(N m)]
};

}  // namespace exo::control
