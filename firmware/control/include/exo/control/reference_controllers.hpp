// SPDX-License-Identifier: MIT
// Two references the paper lacks:
//   gravity     u = G(q) + tau_f(q'): gravity and nominal friction compensation alone, the
//               transparency floor any zero-force controller must beat.
//   admittance  M_v q''_r + B_v q'_r = e drives a reference velocity (and position), tracked by a
//               joint-space PD with model feedforward:
//               u = M q''_r + C q' + G + tau_f + K_p (q_r - q) + K_d (q'_r - q'),
//               the scheme industrial exoskeletons use.
#pragma once

#include "exo/control/feedforward.hpp"

namespace exo::control {

template <typename Scalar, int N>
struct AdmittanceParams {
  JointVector<Scalar, N> virtual_inertia = JointVector<Scalar, N>::Constant(Scalar(0.05));  // M_v [kg m^2]
  JointVector<Scalar, N> virtual_damping = JointVector<Scalar, N>::Constant(Scalar(0.5));   // B_v [N m s/rad]
  Scalar stiffness{30};  // K_p [N m/rad]
  Scalar damping{2};     // K_d [N m s/rad]
};

template <typename Scalar, int N>
class GravityCompensation {
 public:
  Status Configure(const model::Chain<Scalar, N>& nominal, const FeedforwardParams<Scalar, N>& ff) {
    FeedforwardParams<Scalar, N> with_friction = ff;
    with_friction.friction = true;
    return feedforward_.Configure(nominal, with_friction);
  }
  void Reset() { feedforward_.Reset(); }

  ControlOutput<Scalar, N> Step(const Measurements<Scalar, N>& m, Scalar dt_s) {
    ControlOutput<Scalar, N> out;
    if (InvalidInput(m, dt_s, &out)) {
      return out;
    }
    const Feedforward<Scalar, N> f = feedforward_.Evaluate(m, dt_s);
    out.error = f.error;
    feedforward_.Emit(f.terms.gravity + f.friction, &out);
    return out;
  }

 private:
  ModelFeedforward<Scalar, N> feedforward_;
};

template <typename Scalar, int N>
class AdmittanceController {
 public:
  Status Configure(const model::Chain<Scalar, N>& nominal, const FeedforwardParams<Scalar, N>& ff,
                   const AdmittanceParams<Scalar, N>& p) {
    if (!((p.virtual_inertia.array() > Scalar(0)).all() &&
          (p.virtual_damping.array() >= Scalar(0)).all() && p.stiffness >= Scalar(0) &&
          p.damping >= Scalar(0))) {
      return Status::kInvalidArgument;
    }
    FeedforwardParams<Scalar, N> with_friction = ff;
    with_friction.friction = true;
    const Status status = feedforward_.Configure(nominal, with_friction);
    if (status != Status::kOk) {
      return status;
    }
    params_ = p;
    Reset();
    return Status::kOk;
  }
  void Reset() {
    feedforward_.Reset();
    reference_.Reset();
  }

  ControlOutput<Scalar, N> Step(const Measurements<Scalar, N>& m, Scalar dt_s) {
    ControlOutput<Scalar, N> out;
    if (InvalidInput(m, dt_s, &out)) {
      return out;
    }
    const Feedforward<Scalar, N> f = feedforward_.Evaluate(m, dt_s);
    out.error = f.error;
    const JointVector<Scalar, N> qdd_ref = reference_.Update(
        f.error, m.q, m.qd, params_.virtual_inertia, params_.virtual_damping, dt_s);
    feedforward_.Emit(f.terms.mass * qdd_ref + f.terms.coriolis + f.terms.gravity + f.friction +
                          params_.stiffness * (reference_.position() - m.q) +
                          params_.damping * (reference_.velocity() - m.qd),
                      &out);
    out.surface = reference_.velocity() - m.qd;
    return out;
  }

 private:
  AdmittanceParams<Scalar, N> params_{};
  ModelFeedforward<Scalar, N> feedforward_;
  AdmittanceReference<Scalar, N> reference_;
};

}  // namespace exo::control
