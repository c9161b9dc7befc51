// SPDX-License-Identifier: MIT
// The truth model the controllers never see (DESIGN.md section 3):
//   exoskeleton  (M(q) + A) q'' + C(q, q') q' + G(q) + tau_f(q') = tau_m + J(q)^T f_c
//   hand         m_h x_h'' = f_h(t) - b_h x_h' - k_h (x_h - x_rest) - f_c
//   cuff         f_c = K_c (x_h - x_e) + B_c (x_h' - x_e'),  x_e = FK(q), x_e' = J q'
// with A the actuators' reflected rotor inertia and tau_f viscous plus tanh-smoothed Coulomb
// friction. f_c is the force the human applies to the exoskeleton, in the base frame.
// Integrated by classical RK4 with a fixed sub-step, torques held over the control period.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <functional>

#include "exo/model/dynamics.hpp"

namespace exo::plant {

template <int N>
using Vec = Eigen::Matrix<double, N, 1>;
using Vec3 = Eigen::Vector3d;

template <int N>
struct PlantParams {
  model::Chain<double, N> chain{};
  Vec<N> armature_kgm2 = Vec<N>::Zero();           // reflected rotor inertia at the output
  Vec<N> viscous_nms = Vec<N>::Zero();             // [N m s/rad]
  Vec<N> coulomb_nm = Vec<N>::Zero();              // [N m]
  double coulomb_width_rad_s = 0.02;               // tanh smoothing
  Vec<N> torque_limit_nm = Vec<N>::Constant(1e9);  // actuator saturation
  double hand_mass_kg = 1.5;
  double hand_damping_nsm = 10.0;
  double hand_stiffness_nm = 100.0;
  double cuff_stiffness_nm = 2000.0;
  double cuff_damping_nsm = 20.0;
  bool human_attached = true;  // false: no cuff, no hand (free exoskeleton)
  // The linkage's hard stops: beyond a stop a spring-damper pushes the joint back,
  // -k (q - stop) - d q' while penetrating. Inside the supervisor's +-pi rad position limit.
  Vec<N> stop_low_rad = Vec<N>::Constant(-3.0);
  Vec<N> stop_high_rad = Vec<N>::Constant(3.0);
  double stop_stiffness_nm_rad = 3000.0;
  double stop_damping_nms_rad = 20.0;
};

template <int N>
struct PlantState {
  Vec<N> q = Vec<N>::Zero();
  Vec<N> qd = Vec<N>::Zero();
  Vec3 hand_position = Vec3::Zero();  // x_h [m]
  Vec3 hand_velocity = Vec3::Zero();  // x_h' [m/s]
};

template <int N>
class Plant {
 public:
  using VoluntaryForce = std::function<Vec3(double /*t_s*/)>;

  explicit Plant(const PlantParams<N>& params) : params_(params) {}

  // Starts at rest in the cuff: the hand sits at the cuff point and moves with it (x_h = x_e,
  // x_h' = J q'), and that position is the hand's rest position.
  void Reset(const Vec<N>& q0, const Vec<N>& qd0) {
    state_.q = q0;
    state_.qd = qd0;
    const auto kin = model::ComputeKinematics(params_.chain, q0);
    state_.hand_position = kin.tool;
    state_.hand_velocity = model::ToolJacobian(kin) * qd0;
    hand_rest_ = kin.tool;
    time_s_ = 0;
  }

  // Advances by dt [s] in `substeps` RK4 steps with the motor torques held (zero-order hold);
  // the torques are clamped to the actuator limits first.
  void Advance(const Vec<N>& torque_nm, const VoluntaryForce& human, double dt_s, int substeps) {
    Vec<N> tau = torque_nm;
    for (int i = 0; i < N; ++i) {
      tau[i] = std::max(-params_.torque_limit_nm[i], std::min(params_.torque_limit_nm[i], tau[i]));
    }
    applied_torque_ = tau;
    const double h = dt_s / substeps;
    for (int k = 0; k < substeps; ++k) {
      const double t = time_s_ + k * h;
      const Derivative k1 = Evaluate(state_, t, tau, human);
      const Derivative k2 = Evaluate(Add(state_, k1, h / 2), t + h / 2, tau, human);
      const Derivative k3 = Evaluate(Add(state_, k2, h / 2), t + h / 2, tau, human);
      const Derivative k4 = Evaluate(Add(state_, k3, h), t + h, tau, human);
      state_.q += h / 6 * (k1.q + 2 * k2.q + 2 * k3.q + k4.q);
      state_.qd += h / 6 * (k1.qd + 2 * k2.qd + 2 * k3.qd + k4.qd);
      state_.hand_position += h / 6 * (k1.x + 2 * k2.x + 2 * k3.x + k4.x);
      state_.hand_velocity += h / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v);
    }
    time_s_ += dt_s;
  }

  // The cuff force now (base frame) [N]; the interaction torque J^T f_c [N m].
  Vec3 CuffForce() const { return CuffForceAt(state_); }
  Vec<N> InteractionTorque() const {
    const auto kin = model::ComputeKinematics(params_.chain, state_.q);
    return model::ToolJacobian(kin).transpose() * CuffForce();
  }
  // Orientation of the sensor (last) frame in the base.
  Eigen::Matrix3d SensorRotation() const {
    return model::ComputeKinematics(params_.chain, state_.q).rotation[N];
  }

  // Mechanical energy of the exoskeleton alone: kinetic (with armature) plus gravitational [J].
  double ExoskeletonEnergy() const {
    const auto kin = model::ComputeKinematics(params_.chain, state_.q);
    const auto comp = model::ComputeComposites(params_.chain, kin);
    const auto mass = model::MassMatrix(kin, comp);
    double potential = 0;
    for (int k = 0; k < N; ++k) {
      potential -= params_.chain.links[k].mass * params_.chain.gravity.dot(kin.com[k]);
    }
    const Vec<N> momentum =
        (mass + Eigen::Matrix<double, N, N>(params_.armature_kgm2.asDiagonal())) * state_.qd;
    return 0.5 * state_.qd.dot(momentum) + potential;
  }

  const PlantState<N>& state() const { return state_; }
  void set_state(const PlantState<N>& s) { state_ = s; }
  const PlantParams<N>& params() const { return params_; }
  const Vec<N>& applied_torque() const { return applied_torque_; }
  double time_s() const { return time_s_; }

 private:
  struct Derivative {
    Vec<N> q, qd;
    Vec3 x, v;
  };

  static PlantState<N> Add(const PlantState<N>& s, const Derivative& d, double h) {
    PlantState<N> out;
    out.q = s.q + h * d.q;
    out.qd = s.qd + h * d.qd;
    out.hand_position = s.hand_position + h * d.x;
    out.hand_velocity = s.hand_velocity + h * d.v;
    return out;
  }

  Vec3 CuffForceAt(const PlantState<N>& s) const {
    if (!params_.human_attached) {
      return Vec3::Zero();
    }
    const auto kin = model::ComputeKinematics(params_.chain, s.q);
    const Vec3 cuff_velocity = model::ToolJacobian(kin) * s.qd;
    return params_.cuff_stiffness_nm * (s.hand_position - kin.tool) +
           params_.cuff_damping_nsm * (s.hand_velocity - cuff_velocity);
  }

  Derivative Evaluate(const PlantState<N>& s, double t, const Vec<N>& tau,
                      const VoluntaryForce& human) const {
    const auto kin = model::ComputeKinematics(params_.chain, s.q);
    const auto jacobian = model::ToolJacobian(kin);
    const auto composites = model::ComputeComposites(params_.chain, kin);
    Eigen::Matrix<double, N, N> inertia = model::MassMatrix(kin, composites);
    inertia.diagonal() += params_.armature_kgm2;
    const Vec<N> bias = model::InverseDynamics(params_.chain, kin, s.qd, Vec<N>(Vec<N>::Zero()));
    Vec<N> friction;
    for (int i = 0; i < N; ++i) {
      friction[i] = params_.viscous_nms[i] * s.qd[i] +
                    params_.coulomb_nm[i] * std::tanh(s.qd[i] / params_.coulomb_width_rad_s);
    }
    Vec3 cuff = Vec3::Zero();
    Vec3 hand_acceleration = Vec3::Zero();
    if (params_.human_attached) {
      const Vec3 cuff_velocity = jacobian * s.qd;
      cuff = params_.cuff_stiffness_nm * (s.hand_position - kin.tool) +
             params_.cuff_damping_nsm * (s.hand_velocity - cuff_velocity);
      const Vec3 voluntary = human ? human(t) : Vec3::Zero();
      hand_acceleration = (voluntary - params_.hand_damping_nsm * s.hand_velocity -
                           params_.hand_stiffness_nm * (s.hand_position - hand_rest_) - cuff) /
                          params_.hand_mass_kg;
    }
    Vec<N> stop = Vec<N>::Zero();
    for (int i = 0; i < N; ++i) {
      const double beyond = s.q[i] > params_.stop_high_rad[i]  ? s.q[i] - params_.stop_high_rad[i]
                            : s.q[i] < params_.stop_low_rad[i] ? s.q[i] - params_.stop_low_rad[i]
                                                               : 0.0;
      stop[i] = beyond != 0.0 ? -params_.stop_stiffness_nm_rad * beyond -
                                    params_.stop_damping_nms_rad * s.qd[i]
                              : 0.0;
    }
    Derivative d;
    d.q = s.qd;
    d.qd = inertia.ldlt().solve(tau + jacobian.transpose() * cuff - bias - friction + stop);
    d.x = s.hand_velocity;
    d.v = hand_acceleration;
    return d;
  }

  PlantParams<N> params_;
  PlantState<N> state_{};
  Vec3 hand_rest_ = Vec3::Zero();
  Vec<N> applied_torque_ = Vec<N>::Zero();
  double time_s_ = 0;
};

}  // namespace exo::plant
