// SPDX-License-Identifier: MIT
// The sliding-mode family's reaching law, per joint, as a pure kernel (sliding_mode.hpp runs it):
//   SMC      K1 sgn s
//   FITSMC   K1 sgn s + K2 |s|^0.5 sgn s + (K3^|s| - 1) sgn s, with |s| capped in the exponential
//            where the term alone reaches the joint's ceiling, so it never overflows
//   wearable the same with sat(s / layer) for sgn s, plus g (|s| - layer) beyond the layer, the
//            excess clamped to a width; the layer is phi, widened by the force gain limit and the
//            oscillation monitor (LayerWidth; docs/control.md, "The wearable law, re-derived")
// Heap-free; Configure holds every division but the widened layer's one.
#pragma once

#include <cstdint>

#include "exo/control/sliding_mode_params.hpp"
#include "exo/core/scalar.hpp"

namespace exo::control {

enum class ReachingForm : std::uint8_t { kSign, kFractional, kWearable };

template <typename Scalar>
class ReachingLaw {
 public:
  // `params` valid (ValidParams).
  void Configure(ReachingForm form, const SlidingModeParams<Scalar>& params) {
    form_ = form;
    log_k3_ = params.k3 > Scalar(1) ? Log(params.k3) : Scalar(0);
    boundary_layer_nm_ = params.boundary_layer_nm;
    inverse_boundary_layer_ = Scalar(1) / params.boundary_layer_nm;
    inverse_force_gain_limit_ = Scalar(1) / params.force_gain_limit;
    oscillation_threshold_nm_ = params.oscillation_threshold_nm;
    inverse_oscillation_threshold_ = Scalar(1) / params.oscillation_threshold_nm;
    // phi / (K1(0) r0): the layer's width per unit of K1 times the monitor's level; in double, as
    // the product of two small parameters can round to nothing in Q11.20.
    oscillation_width_per_gain_level_ =
        Scalar(static_cast<double>(params.boundary_layer_nm) /
               (static_cast<double>(params.wearable_k1_initial) *
                static_cast<double>(params.oscillation_threshold_nm)));
    outside_width_nm_ = params.outside_layer_width_nm;
  }

  // The cap on |s| in the exponential term for a joint whose ceiling is `ceiling_nm` [N m]: the
  // exponent |s| ln K3 then stays within [0, 80], so Switching needs no range checks of Exp (80
  // binds only for a ceiling above e^80 N m). 0 without an exponential term (K3 = 1).
  Scalar ExponentialCap(Scalar ceiling_nm) const {
    const Scalar log_ceiling = Log(Scalar(1) + ceiling_nm);
    return log_k3_ > Scalar(0) ? (log_ceiling < Scalar(80) ? log_ceiling : Scalar(80)) / log_k3_
                               : Scalar(0);
  }

  // The wearable law's boundary layer [N m] for K1 = k1 and the oscillation monitor's level
  // [N m]: phi, widened so that K1 / layer never exceeds the force gain limit; and from a level
  // of twice the threshold on, so that K1 / layer is at most K1(0) / phi times threshold / level.
  // Between one and two thresholds the width moves linearly from the one to the other, so the
  // command has no step when the level crosses the threshold, whatever K1 has adapted to.
  // Multiplications only.
  Scalar LayerWidth(Scalar k1, Scalar level_nm) const {
    Scalar width_nm = boundary_layer_nm_;
    const Scalar gain_limited_nm = k1 * inverse_force_gain_limit_;
    if (gain_limited_nm > width_nm) {
      width_nm = gain_limited_nm;
    }
    if (level_nm > oscillation_threshold_nm_) {
      const Scalar oscillation_nm = level_nm * k1 * oscillation_width_per_gain_level_;
      if (oscillation_nm > width_nm) {
        const Scalar blend =
            Clamp((level_nm - oscillation_threshold_nm_) * inverse_oscillation_threshold_,
                  Scalar(0), Scalar(1));
        width_nm = MulAdd(blend, oscillation_nm - width_nm, width_nm);
      }
    }
    return width_nm;
  }

  // The command's reaching term [N m] for s [N m], the gains K1, K2, the joint's exponential cap
  // [N m] and, for the wearable form, its layer [N m] (LayerWidth) and outside-layer gain [1].
  Scalar Switching(Scalar s, Scalar k1, Scalar k2, Scalar exponential_cap_nm, Scalar layer_nm,
                   Scalar outside_gain) const {
    const Scalar magnitude = Abs(s);
    Scalar sign;        // sgn s, or for the wearable form sat(s / layer)
    Scalar outside(0);  // the wearable form's share beyond the layer [N m]
    if (form_ == ReachingForm::kWearable) {
      if (magnitude < layer_nm) {  // inside: s / layer, no outside share
        sign = s * (layer_nm > boundary_layer_nm_ ? Scalar(1) / layer_nm : inverse_boundary_layer_);
      } else {
        sign = s < Scalar(0) ? Scalar(-1) : Scalar(1);
        const Scalar excess_nm = magnitude - layer_nm;
        outside = (excess_nm < outside_width_nm_ ? excess_nm : outside_width_nm_) * outside_gain;
        outside = s < Scalar(0) ? -outside : outside;
      }
    } else {
      sign = Sign(s);
    }
    if (form_ == ReachingForm::kSign) {
      return k1 * sign;
    }
    const Scalar exponential = ExpMinusOneInRange(
        (magnitude < exponential_cap_nm ? magnitude : exponential_cap_nm) * log_k3_);
    return MulAdd(MulAdd(k2, Sqrt(magnitude), k1) + exponential, sign, outside);  // fused in float
  }

 private:
  ReachingForm form_ = ReachingForm::kFractional;
  Scalar log_k3_{0};
  Scalar boundary_layer_nm_{1};         // phi [N m]
  Scalar inverse_boundary_layer_{1};    // 1 / phi [1/(N m)]
  Scalar inverse_force_gain_limit_{0};  // [1]
  Scalar oscillation_threshold_nm_{0};
  Scalar inverse_oscillation_threshold_{0};     // [1/(N m)]
  Scalar oscillation_width_per_gain_level_{0};  // [1/(N m)]
  Scalar outside_width_nm_{0};
};

}  // namespace exo::control
