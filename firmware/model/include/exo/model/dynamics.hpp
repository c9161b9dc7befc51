// SPDX-License-Identifier: MIT
// Rigid-body dynamics of a Chain, fixed-size and allocation-free, in base-frame coordinates
// (Newton-Euler applies each link's inertia in the link's own frame), on the kinematics of
// kinematics.hpp (every frame, the tool point, its Jacobian):
//   M(q) q'' + C(q, q') q' + G(q) = tau
// - inverse dynamics by recursive Newton-Euler (one forward, one backward pass),
// - M(q) by the composite-rigid-body method (O(N^2), no calls of the inverse dynamics),
// - G(q) from the same composite bodies, C(q, q') q' by Newton-Euler with gravity and q'' off.
// Joint i (0-based) turns about the z axis of frame i through its origin o_i; link i is the body
// of frame i + 1. Units: rad, rad/s, rad/s^2, m, N, N m.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "exo/model/chain.hpp"
#include "exo/model/fused_products.hpp"
#include "exo/model/kinematics.hpp"

namespace exo::model {

// Inertia of a link about its centre of mass in base axes, R I R^T for the link frame's
// orientation R. For the composite bodies (M, G) and the Slotine-Li terms; Newton-Euler uses the
// link-frame inertia as it is.
template <typename Scalar>
Matrix3<Scalar> WorldInertia(const Link<Scalar>& link, const Matrix3<Scalar>& rotation) {
  return rotation * link.inertia * rotation.transpose();
}

namespace dynamics_detail {

// Recursive Newton-Euler; without kAcceleration, q'' = 0 and its terms z q''_i are not formed
// (they would add exact zeros: the same bits as with a zero q'').
template <bool kAcceleration, typename Scalar, int N>
VectorN<Scalar, N> NewtonEuler(const Chain<Scalar, N>& chain, const Kinematics<Scalar, N>& kin,
                               const VectorN<Scalar, N>& qd, const VectorN<Scalar, N>& qdd,
                               bool with_gravity) {
  std::array<Vector3<Scalar>, N> omega, domega, com_acceleration;
  Vector3<Scalar> w = Vector3<Scalar>::Zero();
  Vector3<Scalar> dw = Vector3<Scalar>::Zero();
  // Gravity as an upward acceleration of the base (the usual Newton-Euler trick).
  Vector3<Scalar> origin_acceleration =
      with_gravity ? Vector3<Scalar>(-chain.gravity) : Vector3<Scalar>::Zero();
  for (int i = 0; i < N; ++i) {
    const Vector3<Scalar> z = kin.axis(i);
    const Vector3<Scalar> joint_rate = z * qd[i];
    if constexpr (kAcceleration) {
      dw = dw + z * qdd[i];
    }
    if (i > 0) {  // the base does not turn: w x z q' is an exact zero at the first joint
      dw = CrossAdd(dw, w, joint_rate);
    }
    w = w + joint_rate;
    const Vector3<Scalar> to_com = kin.com[i] - kin.origin[i];
    const Vector3<Scalar> to_next = kin.origin[i + 1] - kin.origin[i];
    com_acceleration[i] = CrossAdd(origin_acceleration, dw, to_com, w, Cross(w, to_com));
    origin_acceleration = CrossAdd(origin_acceleration, dw, to_next, w, Cross(w, to_next));
    omega[i] = w;
    domega[i] = dw;
  }
  VectorN<Scalar, N> tau;
  Vector3<Scalar> child_force = Vector3<Scalar>::Zero();   // exerted on the child, at o_{i+1}
  Vector3<Scalar> child_moment = Vector3<Scalar>::Zero();  // about o_{i+1}
  for (int i = N - 1; i >= 0; --i) {
    const Link<Scalar>& link = chain.links[i];
    const Matrix3<Scalar>& rotation = kin.rotation[i + 1];
    const Vector3<Scalar> f = link.mass * com_acceleration[i];
    // Euler's equation in the link's frame, where the inertia is constant: three rotations of a
    // vector instead of R I R^T per link and tick.
    const Vector3<Scalar> w_link = TransposedProduct(rotation, omega[i]);
    const Vector3<Scalar> n_link =
        CrossAdd(Product(link.inertia, TransposedProduct(rotation, domega[i])), w_link,
                 Product(link.inertia, w_link));
    const Vector3<Scalar> n_com = Product(rotation, n_link);
    const Vector3<Scalar> force = f + child_force;
    Vector3<Scalar> moment =
        CrossAdd(n_com, Vector3<Scalar>(kin.com[i] - kin.origin[i]), f) + child_moment;
    if (i < N - 1) {  // the last link has no child: its force's moment is an exact zero
      moment = CrossAdd(moment, Vector3<Scalar>(kin.origin[i + 1] - kin.origin[i]), child_force);
    }
    tau[i] = Dot(kin.axis(i), moment);
    child_force = force;
    child_moment = moment;
  }
  return tau;
}

}  // namespace dynamics_detail

// Recursive Newton-Euler: tau = M q'' + C q' + G (with_gravity) or M q'' + C q' (without).
template <typename Scalar, int N>
VectorN<Scalar, N> InverseDynamics(const Chain<Scalar, N>& chain, const Kinematics<Scalar, N>& kin,
                                   const VectorN<Scalar, N>& qd, const VectorN<Scalar, N>& qdd,
                                   bool with_gravity = true) {
  return dynamics_detail::NewtonEuler<true>(chain, kin, qd, qdd, with_gravity);
}

// C q' + G (with_gravity) or C q' (without): InverseDynamics for q'' = 0, bit for bit, without
// forming the zero acceleration's terms.
template <typename Scalar, int N>
VectorN<Scalar, N> VelocityDynamics(const Chain<Scalar, N>& chain, const Kinematics<Scalar, N>& kin,
                                    const VectorN<Scalar, N>& qd, bool with_gravity = true) {
  return dynamics_detail::NewtonEuler<false>(chain, kin, qd, qd, with_gravity);
}

// The bodies downstream of each joint lumped together: composite k = links k..N-1.
template <typename Scalar, int N>
struct Composites {
  std::array<Scalar, N> mass;
  std::array<Vector3<Scalar>, N> com;
  std::array<Matrix3<Scalar>, N> inertia;  // about the composite CoM, base axes
};

template <typename Scalar, int N>
Composites<Scalar, N> ComputeComposites(const Chain<Scalar, N>& chain,
                                        const Kinematics<Scalar, N>& kin) {
  Composites<Scalar, N> c;
  Scalar mass(0);
  Vector3<Scalar> com = Vector3<Scalar>::Zero();
  Matrix3<Scalar> inertia = Matrix3<Scalar>::Zero();
  for (int k = N - 1; k >= 0; --k) {
    const Scalar m = chain.links[k].mass;
    const Scalar total = mass + m;
    // One reciprocal for the three coordinates (three divisions in fixed point are 64-bit ones).
    const Vector3<Scalar> joined =
        total > Scalar(0) ? Vector3<Scalar>((mass * com + m * kin.com[k]) * (Scalar(1) / total))
                          : kin.com[k];
    inertia = WorldInertia(chain.links[k], kin.rotation[k + 1]) +
              m * ParallelAxis<Scalar>(kin.com[k] - joined) + inertia +
              mass * ParallelAxis<Scalar>(com - joined);
    mass = total;
    com = joined;
    c.mass[k] = mass;
    c.com[k] = com;
    c.inertia[k] = inertia;
  }
  return c;
}

// M(q): column j is the torque each joint i <= j feels when the composite body j accelerates at
// 1 rad/s^2 about axis j (and M is symmetric).
template <typename Scalar, int N>
MatrixN<Scalar, N> MassMatrix(const Kinematics<Scalar, N>& kin, const Composites<Scalar, N>& c) {
  MatrixN<Scalar, N> mass_matrix;
  for (int j = 0; j < N; ++j) {
    const Vector3<Scalar> z = kin.axis(j);
    const Vector3<Scalar> force = c.mass[j] * z.cross(c.com[j] - kin.origin[j]);
    const Vector3<Scalar> moment_at_com = c.inertia[j] * z;
    for (int i = 0; i <= j; ++i) {
      const Vector3<Scalar> moment = moment_at_com + (c.com[j] - kin.origin[i]).cross(force);
      mass_matrix(i, j) = mass_matrix(j, i) = kin.axis(i).dot(moment);
    }
  }
  return mass_matrix;
}

// G(q): torque that holds the composite bodies against gravity.
template <typename Scalar, int N>
VectorN<Scalar, N> Gravity(const Chain<Scalar, N>& chain, const Kinematics<Scalar, N>& kin,
                           const Composites<Scalar, N>& c) {
  VectorN<Scalar, N> g;
  for (int i = 0; i < N; ++i) {
    const Vector3<Scalar> weight = -c.mass[i] * chain.gravity;
    g[i] = kin.axis(i).dot((c.com[i] - kin.origin[i]).cross(weight));
  }
  return g;
}

// C(q, q') q': Newton-Euler with q'' = 0 and no gravity.
template <typename Scalar, int N>
VectorN<Scalar, N> CoriolisTimesVelocity(const Chain<Scalar, N>& chain,
                                         const Kinematics<Scalar, N>& kin,
                                         const VectorN<Scalar, N>& qd) {
  return InverseDynamics(chain, kin, qd, VectorN<Scalar, N>(VectorN<Scalar, N>::Zero()), false);
}

// Contribution of each link to M(q) a + C(q, q') v + G(q), for a reference velocity v and
// acceleration a (the Slotine-Li terms M q''_r + C q'_r + G): column k holds link k's share, so
// the row sums give the whole vector and scaling column k scales link k's inertial parameters.
// C is the factorisation sum_k m J_v^T J_v' + J_w^T I J_w' + J_w^T [w] I J_w, for which M' - 2C
// is skew-symmetric (tested), with C(q, q') q' equal to Newton-Euler's.
template <typename Scalar, int N>
MatrixN<Scalar, N> LinkContributions(const Chain<Scalar, N>& chain,
                                     const Kinematics<Scalar, N>& kin, const VectorN<Scalar, N>& qd,
                                     const VectorN<Scalar, N>& v, const VectorN<Scalar, N>& a,
                                     bool with_gravity = true) {
  MatrixN<Scalar, N> y = MatrixN<Scalar, N>::Zero();
  Vector3<Scalar> w = Vector3<Scalar>::Zero();       // actual angular velocity
  Vector3<Scalar> w_ref = Vector3<Scalar>::Zero();   // J_w v
  Vector3<Scalar> dw_ref = Vector3<Scalar>::Zero();  // J_w a + J_w' v
  Vector3<Scalar> origin_acceleration =
      with_gravity ? Vector3<Scalar>(-chain.gravity) : Vector3<Scalar>::Zero();
  for (int k = 0; k < N; ++k) {
    const Vector3<Scalar> z = kin.axis(k);
    dw_ref = dw_ref + z * a[k] + w.cross(z * v[k]);
    w = w + z * qd[k];
    w_ref = w_ref + z * v[k];
    const Vector3<Scalar> to_com = kin.com[k] - kin.origin[k];
    const Vector3<Scalar> to_next = kin.origin[k + 1] - kin.origin[k];
    const Vector3<Scalar> com_acceleration =
        origin_acceleration + dw_ref.cross(to_com) + w_ref.cross(w.cross(to_com));
    origin_acceleration =
        origin_acceleration + dw_ref.cross(to_next) + w_ref.cross(w.cross(to_next));
    const Vector3<Scalar> f = chain.links[k].mass * com_acceleration;
    const Matrix3<Scalar> inertia = WorldInertia(chain.links[k], kin.rotation[k + 1]);
    const Vector3<Scalar> n = inertia * dw_ref + w.cross(inertia * w_ref);
    for (int i = 0; i <= k; ++i) {
      y(i, k) = kin.axis(i).dot(n + (kin.com[k] - kin.origin[i]).cross(f));
    }
  }
  return y;
}

// Everything the controller needs per tick, from one kinematics pass.
template <typename Scalar, int N>
struct ModelTerms {
  Vector3<Scalar> tool;           // cuff position [m]
  Matrix3<Scalar> tool_rotation;  // orientation of the last frame (the cuff sensor's) in the base
  Jacobian<Scalar, N> jacobian;   // cuff translational Jacobian [m/rad]
  MatrixN<Scalar, N> mass;        // M(q) [kg m^2]
  VectorN<Scalar, N> coriolis;    // C(q, q') q' [N m]
  VectorN<Scalar, N> gravity;     // G(q) [N m]
};

// From kinematics already computed for this q (callers that need them too compute them once).
template <typename Scalar, int N>
ModelTerms<Scalar, N> EvaluateModel(const Chain<Scalar, N>& chain, const Kinematics<Scalar, N>& kin,
                                    const VectorN<Scalar, N>& qd) {
  const Composites<Scalar, N> composites = ComputeComposites(chain, kin);
  ModelTerms<Scalar, N> terms;
  terms.tool = kin.tool;
  terms.tool_rotation = kin.rotation[N];
  terms.jacobian = ToolJacobian(kin);
  terms.mass = MassMatrix(kin, composites);
  terms.gravity = Gravity(chain, kin, composites);
  terms.coriolis = CoriolisTimesVelocity(chain, kin, qd);
  return terms;
}

template <typename Scalar, int N>
ModelTerms<Scalar, N> EvaluateModel(const Chain<Scalar, N>& chain, const VectorN<Scalar, N>& q,
                                    const VectorN<Scalar, N>& qd) {
  return EvaluateModel(chain, ComputeKinematics(chain, q), qd);
}

}  // namespace exo::model
