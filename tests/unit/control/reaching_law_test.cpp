// SPDX-License-Identifier: MIT
// The sliding-mode family's reaching law (firmware/control/reaching_law.hpp) against its formulas
// written out here: SMC's K1 sgn s; FITSMC's K1 sgn s + K2 |s|^0.5 sgn s + (K3^|s| - 1) sgn s with
// |s| capped in the exponential where the term reaches the ceiling; the wearable form's
// sat(s / layer) and g (|s| - layer) beyond it, clamped to the width; and the layer's width from
// phi, the force gain limit and the oscillation monitor's level. In double and Q11.20.
#include "exo/control/reaching_law.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "exo/core/fixed.hpp"

namespace {

using exo::control::ReachingForm;
using exo::control::ReachingLaw;
using Params = exo::control::SlidingModeParams<double>;

double Sgn(double x) {
  return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0);
}

// The formulas, in double.
double Expected(ReachingForm form, const Params& p, double s, double k1, double k2, double cap_nm,
                double layer_nm, double outside_gain) {
  if (form == ReachingForm::kSign) return k1 * Sgn(s);
  const double m = std::abs(s);
  const double exponential = std::pow(p.k3, std::min(m, cap_nm)) - 1.0;
  if (form == ReachingForm::kFractional) return (k1 + k2 * std::sqrt(m) + exponential) * Sgn(s);
  const double sat = std::clamp(s / layer_nm, -1.0, 1.0);
  const double outside = outside_gain * std::clamp(m - layer_nm, 0.0, p.outside_layer_width_nm);
  return (k1 + k2 * std::sqrt(m) + exponential) * sat + outside * Sgn(s);
}

template <typename Scalar>
void CheckSwitching(double tolerance_nm) {
  Params p;
  ReachingLaw<Scalar> law;
  for (const auto form :
       {ReachingForm::kSign, ReachingForm::kFractional, ReachingForm::kWearable}) {
    law.Configure(form, exo::control::SlidingModeParams<Scalar>{});
    for (const double cap_nm : {1.0, 2.8}) {
      for (const double layer_nm : {p.boundary_layer_nm, 0.4}) {
        for (const double s : {-3.0, -1.2, -0.3, -0.05, 0.0, 0.02, 0.1, 0.2, 0.7, 1.5, 4.0}) {
          const double k1 = 0.6, k2 = 0.8, gain = 5.0;
          INFO("form " << static_cast<int>(form) << ", s " << s << ", cap " << cap_nm << ", layer "
                       << layer_nm);
          const double got = static_cast<double>(law.Switching(
              Scalar(s), Scalar(k1), Scalar(k2), Scalar(cap_nm), Scalar(layer_nm), Scalar(gain)));
          CHECK(got ==
                Approx(Expected(form, p, s, k1, k2, cap_nm, layer_nm, gain)).margin(tolerance_nm));
        }
      }
    }
  }
}

}  // namespace

TEST_CASE("reaching law: each form is its formula", "[unit][control][reaching]") {
  CheckSwitching<double>(1e-12);
  CheckSwitching<exo::Q20>(2e-4);
}

TEST_CASE("reaching law: the exponential cap is where the term reaches the ceiling",
          "[unit][control][reaching]") {
  ReachingLaw<double> law;
  Params p;
  law.Configure(ReachingForm::kFractional, p);
  for (const double ceiling_nm : {1.0, 6.0, 18.0}) {
    const double cap = law.ExponentialCap(ceiling_nm);
    CHECK(std::pow(p.k3, cap) - 1.0 == Approx(ceiling_nm).epsilon(1e-12));
  }
  p.k3 = 1.0;  // no exponential term
  law.Configure(ReachingForm::kFractional, p);
  CHECK(law.ExponentialCap(6.0) == 0.0);
}

TEST_CASE("reaching law: the layer widens with K1 past the force gain limit and with the level",
          "[unit][control][reaching]") {
  Params p;
  ReachingLaw<double> law;
  law.Configure(ReachingForm::kWearable, p);
  const double phi = p.boundary_layer_nm;
  const double initial_ratio = p.wearable_k1_initial / phi;  // K1(0) / phi
  const double r0 = p.oscillation_threshold_nm;
  for (const double k1 : {0.5, 2.0, 10.0}) {
    for (const double level : {0.0, 0.04, 0.05, 0.07, 0.1, 0.2, 2.0}) {
      // K1 / width never above the limit; from 2 r0 on never above K1(0)/phi r0/level; between
      // r0 and 2 r0 the width moves linearly from the one to the other.
      const double base = std::max(phi, k1 / p.force_gain_limit);
      const double monitored = std::max(base, k1 / (initial_ratio * r0 / level));
      const double blend = std::clamp((level - r0) / r0, 0.0, 1.0);
      const double width = base + blend * (monitored - base);
      INFO("K1 " << k1 << ", level " << level);
      CHECK(law.LayerWidth(k1, level) == Approx(width).epsilon(1e-12));
    }
    // No step as the level crosses the threshold, whatever K1 has adapted to.
    const double below = law.LayerWidth(k1, r0 * (1 - 1e-6));
    const double above = law.LayerWidth(k1, r0 * (1 + 1e-6));
    CHECK(above == Approx(below).epsilon(1e-4));
  }
}
