// SPDX-License-Identifier: MIT
// Two references the paper lacks:
//   gravity     u = G(q) + tau_f(q') - tau_d: gravity and nominal friction compensation alone,
//               the transparency floor any zero-force controller must beat (it has no force
//               feedback, so it renders a virtual wall's tau_d open loop).
//   admittance  M_v q''_r + B_v q'_r = e drives a reference velocity (and position), tracked by a
//               joint-space PD with model feedforward:
//               u = M q''_r + C q' + G + tau_f + K_p (q_r - q) + K_d (q'_r - q'),
//               the scheme industrial exoskeletons use.
#pragma once

#include "exo/control/feedforward.hpp"
#include "exo/control/model_based_controller.hpp"

namespace exo::control {

template <typename Scalar, int N>
struct AdmittanceParams {
  JointVector<Scalar, N> virtual_inertia =
      JointVector<Scalar, N>::Constant(Scalar(0.05));  // M_v [kg m^2]
  JointVector<Scalar, N> virtual_damping =
      JointVector<Scalar, N>::Constant(Scalar(0.5));  // B_v [N m s/rad]
  Scalar stiffness{30};                               // K_p [N m/rad]
  // The reference's largest lead over the arm (anti-windup, feedforward.hpp): K_p x 0.1 rad
  // bounds the stored tracking torque near 3 N m [rad].
  Scalar reference_lead_rad{0.1};
  Scalar damping{2};  // K_d [N m s/rad]
  // K_p and K_d per joint = the gains x this (joint 5's small inertia, as PassivityParams).
  JointVector<Scalar, N> joint_gain_scale = JointGainScale<Scalar, N>();
};

// Both references compensate the nominal friction.
template <typename Scalar, int N>
FeedforwardParams<Scalar, N> WithFriction(FeedforwardParams<Scalar, N> p) {
  p.friction = true;
  return p;
}

template <typename Scalar, int N>
class GravityCompensation
    : public ModelBasedController<GravityCompensation<Scalar, N>, Scalar, N, NoParams> {
  using Base = ModelBasedController<GravityCompensation<Scalar, N>, Scalar, N, NoParams>;
  friend Base;
  using Base::feedforward_;

  static bool Valid(const NoParams&) { return true; }
  FeedforwardParams<Scalar, N> AdjustFeedforward(const FeedforwardParams<Scalar, N>& p,
                                                 const NoParams&) const {
    return WithFriction(p);
  }
  JointVector<Scalar, N> Law(const Measurements<Scalar, N>& m, const Feedforward<Scalar, N>& f,
                             Scalar, ControlOutput<Scalar, N>*) {
    const JointVector<Scalar, N> still = JointVector<Scalar, N>::Zero();
    return feedforward_.InverseDynamics(still, still) + f.friction - m.desired_interaction_nm;
  }
};

template <typename Scalar, int N>
class AdmittanceController : public ModelBasedController<AdmittanceController<Scalar, N>, Scalar, N,
                                                         AdmittanceParams<Scalar, N>> {
  using Base =
      ModelBasedController<AdmittanceController<Scalar, N>, Scalar, N, AdmittanceParams<Scalar, N>>;
  friend Base;
  using Base::feedforward_;
  using Base::params_;

  static bool Valid(const AdmittanceParams<Scalar, N>& p) {
    return (p.virtual_inertia.array() > Scalar(0)).all() &&
           (p.virtual_damping.array() >= Scalar(0)).all() && p.stiffness >= Scalar(0) &&
           p.damping >= Scalar(0) && (p.joint_gain_scale.array() >= Scalar(0)).all() &&
           p.reference_lead_rad > Scalar(0);
  }
  FeedforwardParams<Scalar, N> AdjustFeedforward(const FeedforwardParams<Scalar, N>& p,
                                                 const AdmittanceParams<Scalar, N>&) const {
    return WithFriction(p);
  }
  void ResetLaw() { reference_.Reset(); }

  JointVector<Scalar, N> Law(const Measurements<Scalar, N>& m, const Feedforward<Scalar, N>& f,
                             Scalar dt_s, ControlOutput<Scalar, N>* out) {
    const JointVector<Scalar, N> qdd_ref =
        reference_.Update(f.error, m.q, m.qd, params_.virtual_inertia, params_.virtual_damping,
                          params_.reference_lead_rad, dt_s);
    out->surface = reference_.velocity() - m.qd;
    return feedforward_.InverseDynamics(m.qd, qdd_ref) + f.friction +
           params_.joint_gain_scale.cwiseProduct(params_.stiffness * (reference_.position() - m.q) +
                                                 params_.damping * (reference_.velocity() - m.qd));
  }

  AdmittanceReference<Scalar, N> reference_;
};

}  // namespace exo::control
