// SPDX-License-Identifier: MIT
// Adaptive passivity-based zero-force control: Slotine-Li with an admittance reference.
// RECONSTRUCTION: the law of Khan et al. 2016, the paper's baseline, was not available; this is the
// standard form those authors build on (docs/control.md):
//   reference   M_d q''_d + B_d q'_d = e                (e = J^T f_c, per joint)
//   q~ = q - q_d,  q'_r = q'_d - L q~,  q''_r = q''_d - L q~',  s = q' - q'_r
//   tau = Y(q, q', q'_r, q''_r) theta^ - K_D s
//   theta^' = -Gamma Y^T s                               (projected onto its bounds)
// with theta^ = per-link scale of the nominal inertial parameters (5) and per-joint viscous and
// Coulomb friction (5 + 5): Y theta = M q''_r + C q'_r + G + F.
#pragma once

#include <cmath>

#include "exo/control/feedforward.hpp"
#include "exo/control/model_based_controller.hpp"

namespace exo::control {

template <typename Scalar, int N>
struct PassivityParams {
  JointVector<Scalar, N> virtual_inertia =
      JointVector<Scalar, N>::Constant(Scalar(0.05));  // M_d [kg m^2]
  JointVector<Scalar, N> virtual_damping =
      JointVector<Scalar, N>::Constant(Scalar(0.5));  // B_d [N m s/rad]
  Scalar lambda{10};                                  // L [1/s]
  // The admittance reference's largest lead over the arm (anti-windup, feedforward.hpp): with
  // K_D L = 20 N m/rad it bounds the stored tracking torque near 2 N m [rad].
  Scalar reference_lead_rad{0.1};
  Scalar damping{2};  // K_D [N m s/rad]
  // K_D per joint = damping x this. Joint 5 (forearm rotation) has about a tenth of the others'
  // inertia (2e-3 kg m^2): K_D dt / I must stay well below 1 at 1 kHz, or the joint chatters
  // between its torque limits.
  JointVector<Scalar, N> joint_gain_scale = JointGainScale<Scalar, N>();
  Scalar rate_links{0.5};     // Gamma for the link scales
  Scalar rate_viscous{0.05};  // Gamma for viscous friction
  Scalar rate_coulomb{0.5};   // Gamma for Coulomb friction
  Scalar scale_min{0.5};      // bounds of the link scales
  Scalar scale_max{2.0};
  Scalar viscous_max{0.1};  // [N m s/rad]
  Scalar coulomb_max{1.0};  // [N m]
  Scalar coulomb_width_rad_s{0.05};
};

template <typename Scalar, int N>
class PassivityController : public ModelBasedController<PassivityController<Scalar, N>, Scalar, N,
                                                        PassivityParams<Scalar, N>> {
  using Base =
      ModelBasedController<PassivityController<Scalar, N>, Scalar, N, PassivityParams<Scalar, N>>;
  friend Base;
  using Base::feedforward_;
  using Base::params_;

  static bool Valid(const PassivityParams<Scalar, N>& p) {
    return (p.virtual_inertia.array() > Scalar(0)).all() &&
           (p.virtual_damping.array() >= Scalar(0)).all() && p.lambda >= Scalar(0) &&
           p.reference_lead_rad > Scalar(0) && p.damping >= Scalar(0) &&
           (p.joint_gain_scale.array() >= Scalar(0)).all() && p.rate_links >= Scalar(0) &&
           p.scale_min > Scalar(0) && p.scale_max >= p.scale_min &&
           p.coulomb_width_rad_s > Scalar(0);
  }

  void ResetLaw() {
    reference_.Reset();
    link_scale_.setOnes();
    viscous_ = feedforward_.params().viscous_nms;
    coulomb_ = feedforward_.params().coulomb_nm;
  }

  JointVector<Scalar, N> Law(const Measurements<Scalar, N>& m, const Feedforward<Scalar, N>& f,
                             Scalar dt_s, ControlOutput<Scalar, N>* out) {
    const JointVector<Scalar, N> qdd_ref =
        reference_.Update(f.error, m.q, m.qd, params_.virtual_inertia, params_.virtual_damping,
                          params_.reference_lead_rad, dt_s);
    const JointVector<Scalar, N> position_error = m.q - reference_.position();
    const JointVector<Scalar, N> velocity_error = m.qd - reference_.velocity();
    const JointVector<Scalar, N> qd_r = reference_.velocity() - params_.lambda * position_error;
    const JointVector<Scalar, N> qdd_r = qdd_ref - params_.lambda * velocity_error;
    const JointVector<Scalar, N> s = m.qd - qd_r;

    const model::MatrixN<Scalar, N> y = model::LinkContributions(
        feedforward_.chain(), feedforward_.kinematics(), m.qd, qd_r, qdd_r);
    JointVector<Scalar, N> coulomb_regressor;
    for (int i = 0; i < N; ++i) {
      coulomb_regressor[i] = Tanh(m.qd[i] / params_.coulomb_width_rad_s);
    }
    const JointVector<Scalar, N> u = y * link_scale_ + viscous_.cwiseProduct(qd_r) +
                                     coulomb_.cwiseProduct(coulomb_regressor) -
                                     params_.damping * params_.joint_gain_scale.cwiseProduct(s);

    // Gradient adaptation, then projection onto the box of admissible parameters.
    link_scale_ -= dt_s * params_.rate_links * (y.transpose() * s);
    viscous_ -= dt_s * params_.rate_viscous * qd_r.cwiseProduct(s);
    coulomb_ -= dt_s * params_.rate_coulomb * coulomb_regressor.cwiseProduct(s);
    for (int i = 0; i < N; ++i) {
      link_scale_[i] = Clamp(link_scale_[i], params_.scale_min, params_.scale_max);
      viscous_[i] = Clamp(viscous_[i], Scalar(0), params_.viscous_max);
      coulomb_[i] = Clamp(coulomb_[i], Scalar(0), params_.coulomb_max);
    }
    out->surface = s;
    out->gain1 = link_scale_;
    out->gain2 = coulomb_;
    return u;
  }

  AdmittanceReference<Scalar, N> reference_;
  JointVector<Scalar, N> link_scale_ = JointVector<Scalar, N>::Ones();
  JointVector<Scalar, N> viscous_ = JointVector<Scalar, N>::Zero();
  JointVector<Scalar, N> coulomb_ = JointVector<Scalar, N>::Zero();
};

}  // namespace exo::control
