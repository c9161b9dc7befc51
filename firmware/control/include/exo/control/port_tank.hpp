// SPDX-License-Identifier: MIT
// The passivity layer on the interaction port (docs/control.md, "The passivity layer"): an energy
// tank filled by what the wearer gives the device through the port, f_c . v = sum_i (J^T f_c)_i
// q'_i (each joint's share), and capped. While the tank holds energy the controller's active terms
// run at full strength; as it empties they fade to their slow part, held: with the tank empty the
// device is its mechanism under the nominal gravity torque and a constant torque per joint, which
// is passive (both are potential fields). A controller then gives the wearer at most the tank's
// capacity, plus what the mechanism and those fields store, beyond what the wearer gave it
// (Franken et al., IEEE T-RO 27(4), 2011: the controller spends only what the tank holds).
// One tank for the port, not one per joint: a joint's share can flow out while the port takes
// energy in (the cuff's one force drives every joint), and a tank per joint then cut the law in
// the middle of an ordinary movement (docs/control.md).
#pragma once

#include "exo/control/controller_types.hpp"
#include "exo/core/scalar.hpp"

namespace exo::control {

template <typename Scalar>
struct PortTankParams {
  bool enabled = false;
  // The tank holds at most this [J] and starts full. What the wearer gives beyond it is not kept,
  // so energy given long ago cannot pay for a burst now.
  Scalar capacity_j{0.5};
  // The active terms fade linearly as the tank falls from this level [J] to empty.
  Scalar fade_j{0.1};
  // The slow part of a law's active terms, which the layer holds when it fades them: a first-order
  // low-pass with this time constant [s], advancing only as fast as the layer lets the law act.
  Scalar hold_time_constant_s{0.5};
  // A joint's share counts only above this speed [rad/s]: the MIT reply's velocity is truncated
  // (a bias of half its 0.024 rad/s LSB), which at rest against a steady push would otherwise
  // drain or fill the tank by about 0.01 W per N m.
  Scalar velocity_deadband_rad_s{0.025};
};

template <typename Scalar, int N>
class PortTank {
 public:
  static bool Valid(const PortTankParams<Scalar>& p) {
    return !p.enabled ||
           (p.fade_j > Scalar(0) && p.capacity_j >= p.fade_j &&
            p.hold_time_constant_s > Scalar(0) && p.velocity_deadband_rad_s >= Scalar(0));
  }

  void Configure(const PortTankParams<Scalar>& p) {
    params_ = p;
    inverse_fade_per_j_ = p.enabled ? Scalar(1) / p.fade_j : Scalar(0);
    inverse_hold_time_constant_per_s_ = p.enabled ? Scalar(1) / p.hold_time_constant_s : Scalar(0);
    Reset();
  }

  void Reset() {
    level_j_ = params_.enabled ? params_.capacity_j : Scalar(0);
    scale_ = Scalar(1);
    held_nm_.setZero();
  }

  // One tick, before the law: interaction_nm = J^T f_c [N m], qd [rad/s], dt_s [s]. Returns the
  // scale of the active terms for this tick, in [0, 1].
  Scalar Update(const JointVector<Scalar, N>& interaction_nm, const JointVector<Scalar, N>& qd,
                Scalar dt_s) {
    if (!params_.enabled) {
      return scale_;
    }
    Scalar power_w(0);
    for (int i = 0; i < N; ++i) {
      if (Abs(qd[i]) > params_.velocity_deadband_rad_s) {
        power_w = MulAdd(interaction_nm[i], qd[i], power_w);
      }
    }
    const Scalar level = MulAdd(power_w, dt_s, level_j_);
    level_j_ = level < params_.capacity_j ? level : params_.capacity_j;
    scale_ = Clamp(level_j_ * inverse_fade_per_j_, Scalar(0), Scalar(1));
    return scale_;
  }

  // After the law: active_nm is what the law adds to the nominal gravity torque [N m]. Returns
  // what the layer lets through: the held slow part plus the scale times the rest.
  JointVector<Scalar, N> Limit(const JointVector<Scalar, N>& active_nm, Scalar dt_s) {
    const Scalar rate =
        Clamp(scale_ * dt_s * inverse_hold_time_constant_per_s_, Scalar(0), Scalar(1));
    for (int i = 0; i < N; ++i) {  // held += rate (active - held), fused in float
      held_nm_[i] = MulAdd(rate, active_nm[i] - held_nm_[i], held_nm_[i]);
    }
    if (scale_ == Scalar(1)) {
      return active_nm;
    }
    return held_nm_ + scale_ * (active_nm - held_nm_);
  }

  bool enabled() const { return params_.enabled; }
  Scalar level_j() const { return level_j_; }  // [J]
  Scalar scale() const { return scale_; }

 private:
  PortTankParams<Scalar> params_{};
  Scalar inverse_fade_per_j_{0};
  Scalar inverse_hold_time_constant_per_s_{0};
  Scalar level_j_{0};
  Scalar scale_{1};
  JointVector<Scalar, N> held_nm_ = JointVector<Scalar, N>::Zero();
};

}  // namespace exo::control
