// SPDX-License-Identifier: MIT
// The parts every controller shares: the nominal model evaluated once per tick, the interaction
// error e = J^T f_c - tau_d (f_c optionally low-passed), the acceleration estimate, nominal
// friction, and the torque limit.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "exo/control/controller_types.hpp"
#include "exo/control/measurement_filters.hpp"
#include "exo/control/port_tank.hpp"
#include "exo/core/scalar.hpp"
#include "exo/drivers/bus_layout.hpp"
#include "exo/model/dynamics.hpp"

namespace exo::control {

// The motors' torque ranges as command limits [N m]: joint i gets actuator i's range (a chain
// longer than the layout repeats the last actuator's).
template <typename Scalar, int N>
JointVector<Scalar, N> ActuatorTorqueLimits(const drivers::BusLayout& layout = {}) {
  JointVector<Scalar, N> limits;
  for (int i = 0; i < N; ++i) {
    limits[i] =
        static_cast<Scalar>(layout.TorqueLimitNm(i < drivers::kJoints ? i : drivers::kJoints - 1));
  }
  return limits;
}

// The default per-joint scale of the joint-space feedback gains of the baselines: 1, and 0.2 on
// joint 5 (the AK60-6 forearm rotation, about a tenth of the other joints' inertia).
template <typename Scalar, int N>
JointVector<Scalar, N> JointGainScale() {
  JointVector<Scalar, N> scale = JointVector<Scalar, N>::Ones();
  if (N == drivers::kJoints) {
    scale[N - 1] = Scalar(0.2);
  }
  return scale;
}

// A per-joint default: `arm` on the AK80-9 joints, `forearm` on joint 5 (the AK60-6).
template <typename Scalar, int N>
JointVector<Scalar, N> NominalFriction(Scalar arm, Scalar forearm) {
  JointVector<Scalar, N> value = JointVector<Scalar, N>::Constant(arm);
  if (N == drivers::kJoints) {
    value[N - 1] = forearm;
  }
  return value;
}

template <typename Scalar, int N>
struct FeedforwardParams {
  // Fraction of M(q) q''^ fed forward. A measured acceleration fed back through the inertia is
  // positive acceleration feedback: 1 cancels the nominal inertia, more than the true inertia
  // destabilises (docs/control.md).
  Scalar inertia_factor{1};
  Scalar acceleration_cutoff_hz{20};
  // Corner of the first-order low-pass on the cuff force before e is formed [Hz]; 0 = the raw
  // sensor sample. The sensor's noise reaches the motors through the law's force gain, and the
  // filter's lag is phase lost at the exoskeleton-cuff mode (docs/control.md).
  Scalar force_cutoff_hz{0};
  // The cuff force averaged over this sample and the last before the low-pass: a zero at the
  // Nyquist frequency for half a period of delay (measurement_filters.hpp).
  bool force_two_sample_mean = false;
  // Nominal joint friction tau_f = viscous q' + coulomb tanh(q' / coulomb_width) [N m]. Below
  // the actuators' own (docs/model.md): compensating more viscous friction than a joint has is
  // negative damping. Joint 5's AK60-6 has less friction than the AK80-9s; its nominal values
  // were the AK80-9's, 2.5 times its viscous friction, and gravity compensation ran it away.
  bool friction = false;
  JointVector<Scalar, N> viscous_nms = NominalFriction<Scalar, N>(Scalar(0.005), Scalar(0.0015));
  JointVector<Scalar, N> coulomb_nm = NominalFriction<Scalar, N>(Scalar(0.2), Scalar(0.15));
  Scalar coulomb_width_rad_s{0.05};
  // Command limit per joint [N m]: the default layout's motors (AK80-9 on joints 1-4, 18 N m;
  // AK60-6 on joint 5, 15 N m). ControlLoop sets it from its own layout.
  JointVector<Scalar, N> torque_limit_nm = ActuatorTorqueLimits<Scalar, N>();
  // The passivity layer on the interaction port (port_tank.hpp): it scales the law's active
  // terms, everything but the nominal gravity torque. Off unless the law turns it on.
  PortTankParams<Scalar> port{};
};

// Everything derived from the measurements in one tick. The model enters only as the torque a law
// feeds forward: M, C q' and G are never formed apart (one Newton-Euler pass gives their sum for
// a fraction of the composite-body M and G; docs/performance.md).
template <typename Scalar, int N>
struct Feedforward {
  JointVector<Scalar, N> error;            // e = J^T f_c - tau_d, f_c rotated into the base [N m]
  Eigen::Matrix<Scalar, 3, 1> force_base;  // f_c rotated into the base [N]
  JointVector<Scalar, N> acceleration;     // q''^ [rad/s^2]
  JointVector<Scalar, N> friction;         // nominal friction torque [N m] (0 when off)
  JointVector<Scalar, N> model_torque;     // kappa M q''^ + C q' + G + tau_f [N m], one pass
  // The passivity layer's scale a of the active terms (1 without the layer): the model torque
  // above is then G + kappa M q''^ + C q' + tau_f with q', q''^ and tau_f scaled by a.
  Scalar active_scale;
};

// Whether every element of the vectors is finite. x 0 is 0 for a finite x and NaN for an infinite
// or NaN one, and a NaN stays in a sum: one multiply-add per element decides, where Eigen's
// allFinite compares and branches on each. Fixed point is always finite.
template <typename Scalar, typename... Vectors>
bool AllElementsFinite(const Vectors&... vectors) {
  if constexpr (!kIsFloatingPoint<Scalar>) {
    return true;
  } else {
    Scalar probe(0);
    const auto add = [&probe](const auto& v) {
      for (int i = 0; i < v.size(); ++i) {
        probe = MulAdd(v[i], Scalar(0), probe);
      }
    };
    (add(vectors), ...);
    return probe == Scalar(0);
  }
}

template <typename Scalar, int N>
bool AllFinite(const Measurements<Scalar, N>& m) {
  return AllElementsFinite<Scalar>(m.q, m.qd, m.cuff_force, m.desired_interaction_nm);
}

// The first and last lines of every controller's Step():
// InvalidInput() refuses non-finite measurements or dt (status kNotFinite, zero torque);
// Emit() refuses a non-finite command the same way, else clamps it to the limits.
template <typename Scalar, int N>
bool InvalidInput(const Measurements<Scalar, N>& m, Scalar dt_s, ControlOutput<Scalar, N>* out) {
  if (AllFinite(m) && IsFinite(dt_s) && dt_s > Scalar(0)) {
    return false;
  }
  out->status = Status::kNotFinite;
  return true;
}

// A reference that moves like a virtual mass-damper driven by the interaction torque,
//   M_v q''_r + B_v q'_r = e  (per joint),
// starting where the arm is at the first update after a reset. Used by the admittance reference
// and by the passivity-based controller's admittance reference. Anti-windup: the reference never
// leads the arm by more than `max_lead_rad`; at that bound its velocity away from the arm is
// dropped. A user pushing against an obstacle (an end stop, a table) would otherwise drive the
// reference on into it, and the tracking torque would grow until it saturates and then release
// that stored push onto the user. Returns q''_r (zero on a joint held at the bound).
template <typename Scalar, int N>
class AdmittanceReference {
 public:
  void Reset() { started_ = false; }
  // q_r and q'_r advance by explicit Euler over dt.
  JointVector<Scalar, N> Update(const JointVector<Scalar, N>& error,
                                const JointVector<Scalar, N>& q, const JointVector<Scalar, N>& qd,
                                const JointVector<Scalar, N>& inertia,
                                const JointVector<Scalar, N>& damping, Scalar max_lead_rad,
                                Scalar dt_s) {
    if (!started_) {
      position_ = q;
      velocity_ = qd;
      started_ = true;
    }
    JointVector<Scalar, N> acceleration =
        ((error - damping.cwiseProduct(velocity_)).array() / inertia.array()).matrix();
    velocity_ += acceleration * dt_s;
    position_ += velocity_ * dt_s;
    for (int i = 0; i < N; ++i) {
      const Scalar lead = position_[i] - q[i];
      if (lead > max_lead_rad || lead < -max_lead_rad) {
        position_[i] = q[i] + (lead > Scalar(0) ? max_lead_rad : -max_lead_rad);
        if ((velocity_[i] > qd[i]) == (lead > Scalar(0))) {
          velocity_[i] = qd[i];
          acceleration[i] = Scalar(0);
        }
      }
    }
    return acceleration;
  }
  const JointVector<Scalar, N>& position() const { return position_; }
  const JointVector<Scalar, N>& velocity() const { return velocity_; }

 private:
  bool started_ = false;
  JointVector<Scalar, N> position_ = JointVector<Scalar, N>::Zero();
  JointVector<Scalar, N> velocity_ = JointVector<Scalar, N>::Zero();
};

template <typename Scalar, int N>
class ModelFeedforward {
 public:
  static bool Valid(const FeedforwardParams<Scalar, N>& p) {
    return p.inertia_factor >= Scalar(0) && p.acceleration_cutoff_hz > Scalar(0) &&
           p.acceleration_cutoff_hz <= Scalar(kMaxFilterCutoffHz) &&
           p.force_cutoff_hz >= Scalar(0) && p.force_cutoff_hz <= Scalar(kMaxFilterCutoffHz) &&
           p.coulomb_width_rad_s > Scalar(0) && (p.torque_limit_nm.array() > Scalar(0)).all() &&
           PortTank<Scalar, N>::Valid(p.port);
  }

  // Refused parameters leave the previous configuration.
  Status Configure(const model::Chain<Scalar, N>& nominal, const FeedforwardParams<Scalar, N>& p) {
    if (!Valid(p)) {
      return Status::kInvalidArgument;
    }
    chain_ = nominal;
    structure_ = model::FindChainStructure(nominal);
    params_ = p;
    estimator_.Configure(p.acceleration_cutoff_hz);
    force_filter_.Configure(p.force_cutoff_hz, p.force_two_sample_mean);
    port_.Configure(p.port);
    Reset();
    return Status::kOk;
  }
  void Reset() {
    estimator_.Reset();
    force_filter_.Reset();
    port_.Reset();
  }

  // Call with finite measurements only (AllFinite).
  Feedforward<Scalar, N> Evaluate(const Measurements<Scalar, N>& m, Scalar dt_s) {
    Feedforward<Scalar, N> f;
    model::ComputeKinematics(chain_, structure_, m.q, &kinematics_);
    f.force_base = model::Product(
        kinematics_.rotation[N],
        force_filter_.enabled() ? force_filter_.UpdateFinite(m.cuff_force, dt_s) : m.cuff_force);
    jacobian_ = model::ToolJacobian(kinematics_);
    for (int i = 0; i < N; ++i) {
      f.error[i] = model::Dot(model::Vector3<Scalar>(jacobian_.col(i)), f.force_base) -
                   m.desired_interaction_nm[i];
    }
    // The estimator runs only for a law that feeds the inertia forward.
    f.acceleration = params_.inertia_factor > Scalar(0) ? estimator_.Update(m.qd, dt_s)
                                                        : JointVector<Scalar, N>::Zero();
    f.friction = JointVector<Scalar, N>::Zero();
    if (params_.friction) {
      for (int i = 0; i < N; ++i) {
        f.friction[i] = params_.viscous_nms[i] * m.qd[i] +
                        params_.coulomb_nm[i] * Tanh(m.qd[i] / params_.coulomb_width_rad_s);
      }
    }
    if (!port_.enabled()) {
      f.active_scale = Scalar(1);
      f.model_torque = ModelTorque(m.qd, Scalar(1), f);
      return f;
    }
    // J^T f_c: the error without the wall's desired torque.
    f.active_scale = port_.Update(f.error + m.desired_interaction_nm, m.qd, dt_s);
    if (f.active_scale == Scalar(1)) {  // the tank above its fade: nothing to scale
      f.model_torque = ModelTorque(m.qd, Scalar(1), f);
      return f;
    }
    f.friction = f.active_scale * f.friction;
    f.model_torque = ModelTorque(JointVector<Scalar, N>(f.active_scale * m.qd), f.active_scale, f);
    return f;
  }

  // M q'' + C(q, q') q' + G [N m] at the last Evaluate()'s q, by Newton-Euler: G alone for
  // q' = q'' = 0.
  JointVector<Scalar, N> InverseDynamics(const JointVector<Scalar, N>& qd,
                                         const JointVector<Scalar, N>& qdd) const {
    return model::InverseDynamics(chain_, kinematics_, qd, qdd);
  }

  // The command of a tick: zero and kNotFinite if any joint is not finite, else clamped.
  void Emit(JointVector<Scalar, N> torque, ControlOutput<Scalar, N>* out) const {
    if (!AllElementsFinite<Scalar>(torque)) {
      out->torque.setZero();
      out->status = Status::kNotFinite;
      return;
    }
    out->saturated = Limit(&torque);
    out->torque = torque;
  }

  // Clamps to the torque limit; true if any joint was clamped.
  bool Limit(JointVector<Scalar, N>* torque) const {
    bool clamped = false;
    for (int i = 0; i < N; ++i) {
      const Scalar limit = params_.torque_limit_nm[i];
      const Scalar t = Clamp((*torque)[i], -limit, limit);
      clamped = clamped || t != (*torque)[i];
      (*torque)[i] = t;
    }
    return clamped;
  }

  const model::Chain<Scalar, N>& chain() const { return chain_; }
  // The kinematics of the last Evaluate(), for controllers that need more of the model.
  const model::Kinematics<Scalar, N>& kinematics() const { return kinematics_; }
  // The tool Jacobian at the last Evaluate()'s q [m/rad].
  const model::Jacobian<Scalar, N>& jacobian() const { return jacobian_; }
  const FeedforwardParams<Scalar, N>& params() const { return params_; }
  // The cuff force filter's share for the next Evaluate()s (CuffForceFilter::set_weight).
  void set_force_filter_weight(Scalar weight) { force_filter_.set_weight(weight); }
  const PortTank<Scalar, N>& port() const { return port_; }
  PortTank<Scalar, N>& port() { return port_; }

 private:
  // kappa scale M q''^ + C q' + G + tau_f at the tick's q for this q' (f's q''^ and tau_f, the
  // latter already scaled). Without inertia feed-forward (kappa = 0: q''^ is zero) Newton-Euler
  // skips the acceleration's terms, and without friction its zero is not added: the same values
  // (an exact zero added changes nothing but the sign of a zero).
  JointVector<Scalar, N> ModelTorque(const JointVector<Scalar, N>& qd, Scalar scale,
                                     const Feedforward<Scalar, N>& f) const {
    JointVector<Scalar, N> torque =
        params_.inertia_factor > Scalar(0)
            ? InverseDynamics(
                  qd, JointVector<Scalar, N>((params_.inertia_factor * scale) * f.acceleration))
            : model::VelocityDynamics(chain_, kinematics_, qd);
    if (params_.friction) {
      torque += f.friction;
    }
    return torque;
  }

  model::Chain<Scalar, N> chain_{};
  model::ChainStructure<N> structure_{};  // the chain's quarter turns and axis-aligned offsets
  model::Kinematics<Scalar, N> kinematics_{};
  model::Jacobian<Scalar, N> jacobian_ = model::Jacobian<Scalar, N>::Zero();
  FeedforwardParams<Scalar, N> params_{};
  AccelerationEstimator<Scalar, N> estimator_;
  CuffForceFilter<Scalar> force_filter_;
  PortTank<Scalar, N> port_;
};

}  // namespace exo::control
