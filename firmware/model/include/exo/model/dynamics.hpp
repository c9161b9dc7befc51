// SPDX-License-Identifier: MIT
// Kinematics and rigid-body dynamics of a Chain, fixed-size and allocation-free, in base-frame
// coordinates (Newton-Euler applies each link's inertia in the link's own frame):
//   M(q) q'' + C(q, q') q' + G(q) = tau
// - forward kinematics of every frame and of the tool (cuff) point,
// - the 3 x N translational Jacobian of the tool point and J^T f,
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

namespace exo::model {

template <typename Scalar, int N>
using VectorN = Eigen::Matrix<Scalar, N, 1>;
template <typename Scalar, int N>
using MatrixN = Eigen::Matrix<Scalar, N, N>;
template <typename Scalar, int N>
using Jacobian = Eigen::Matrix<Scalar, 3, N>;

// Everything that depends on q only, computed once per configuration and shared by the rest.
template <typename Scalar, int N>
struct Kinematics {
  std::array<Matrix3<Scalar>, N + 1> rotation;  // orientation of frame k in the base
  std::array<Vector3<Scalar>, N + 1> origin;    // origin o_k of frame k in the base [m]
  std::array<Vector3<Scalar>, N> com;           // centre of mass of link i in the base [m]
  Vector3<Scalar> tool;                         // tool (cuff) point in the base [m]

  // Axis of joint i: the z axis of frame i.
  Vector3<Scalar> axis(int i) const { return rotation[i].col(2); }
};

// r Rz(angle) [rad]: Rz mixes the first two columns and keeps the third, so the product is 12
// multiplies where a general 3x3 product takes 27 (the dropped terms are exact zeros).
template <typename Scalar>
Matrix3<Scalar> TimesRotationZ(const Matrix3<Scalar>& r, Scalar angle_rad) {
  Scalar s, c;
  SinCos(angle_rad, &s, &c);
  Matrix3<Scalar> out;
  for (int row = 0; row < 3; ++row) {
    const Scalar x = r(row, 0);
    const Scalar y = r(row, 1);
    out(row, 0) = SumOfProducts(x, c, y, s);
    out(row, 1) = DifferenceOfProducts(y, c, x, s);
    out(row, 2) = r(row, 2);
  }
  return out;
}

// Inertia of a link about its centre of mass in base axes, R I R^T for the link frame's
// orientation R. For the composite bodies (M, G) and the Slotine-Li terms; Newton-Euler uses the
// link-frame inertia as it is.
template <typename Scalar>
Matrix3<Scalar> WorldInertia(const Link<Scalar>& link, const Matrix3<Scalar>& rotation) {
  return rotation * link.inertia * rotation.transpose();
}

// What the kinematics can skip in a chain's constant frames, found once per configuration
// (FindChainStructure). The paper's chain (eqs. 3-7) has quarter-turn link rotations and axis-
// aligned link offsets: each R_i is a signed permutation, so A R_i moves and negates A's columns
// (no multiply, where the general product takes 27), and each p_i has one non-zero coordinate, so
// A p_i is one column times a scalar (3 multiplies instead of 9). The default structure skips
// nothing.
template <int N>
struct ChainStructure {
  struct Frame {
    bool permuted = false;                 // R_i.col(j) = (negated[j] ? -1 : 1) e_{source[j]}
    std::array<std::uint8_t, 3> source{};  // row of column j's one entry
    std::array<bool, 3> negated{};
    std::uint8_t translation_terms = 0x7;  // bit k set: p_i[k] may be non-zero
  };
  std::array<Frame, N> links{};
  std::uint8_t tool_terms = 0x7;  // the same for the tool point
};

namespace structure_detail {

// Bit k set where v[k] is not exactly zero.
template <typename Scalar>
std::uint8_t NonZeroTerms(const Vector3<Scalar>& v) {
  std::uint8_t terms = 0;
  for (int k = 0; k < 3; ++k) {
    terms = static_cast<std::uint8_t>(terms | (v[k] == Scalar(0) ? 0U : 1U << k));
  }
  return terms;
}

// Whether r is a signed permutation, each entry within `tolerance` of 0 or +-1: the printed
// quarter turns come out of cos(pi/2) as 6e-17 in double, -4e-8 if evaluated in float.
template <typename Scalar, typename Frame>
bool FindPermutation(const Matrix3<Scalar>& r, Scalar tolerance, Frame* frame) {
  std::array<bool, 3> row_used{};
  for (int col = 0; col < 3; ++col) {
    int found = -1;
    for (int row = 0; row < 3; ++row) {
      const Scalar magnitude = Abs(r(row, col));
      if (Abs(magnitude - Scalar(1)) <= tolerance) {
        if (found >= 0 || row_used[row]) {
          return false;
        }
        found = row;
      } else if (!(magnitude <= tolerance)) {
        return false;
      }
    }
    if (found < 0) {
      return false;
    }
    row_used[found] = true;
    frame->source[col] = static_cast<std::uint8_t>(found);
    frame->negated[col] = r(found, col) < Scalar(0);
  }
  return true;
}

// m v where only the coordinates in `terms` (bit k: v[k]) may be non-zero: one column times a
// scalar for a single term, nothing for none, else the general product. In fixed point the same
// bits as Product (a single product is rounded as the sum of it and exact zeros).
template <typename Scalar>
Vector3<Scalar> SparseProduct(const Matrix3<Scalar>& m, const Vector3<Scalar>& v,
                              std::uint8_t terms) {
  if (terms == 0) {
    return Vector3<Scalar>::Zero();
  }
  if ((terms & (terms - 1)) == 0) {
    const int k = terms == 1 ? 0 : (terms == 2 ? 1 : 2);
    return Vector3<Scalar>(m.col(k) * v[k]);
  }
  return Product(m, v);
}

}  // namespace structure_detail

template <typename Scalar, int N>
ChainStructure<N> FindChainStructure(const Chain<Scalar, N>& chain) {
  const Scalar tolerance = Scalar(4) * Eigen::NumTraits<Scalar>::epsilon();
  ChainStructure<N> structure;
  for (int i = 0; i < N; ++i) {
    auto& frame = structure.links[i];
    frame.permuted = structure_detail::FindPermutation(chain.links[i].rotation, tolerance, &frame);
    frame.translation_terms = structure_detail::NonZeroTerms(chain.links[i].translation);
  }
  structure.tool_terms = structure_detail::NonZeroTerms(chain.tool_point);
  return structure;
}

// Fills `out` in place (no copy of its 1-2 KiB: this runs every tick).
template <typename Scalar, int N>
void ComputeKinematics(const Chain<Scalar, N>& chain, const VectorN<Scalar, N>& q,
                       Kinematics<Scalar, N>* out) {
  Kinematics<Scalar, N>& kin = *out;
  kin.rotation[0].setIdentity();
  kin.origin[0].setZero();
  for (int i = 0; i < N; ++i) {
    const Link<Scalar>& link = chain.links[i];
    const Matrix3<Scalar> joint = TimesRotationZ(kin.rotation[i], q[i]);
    kin.rotation[i + 1] = Product(joint, link.rotation);
    kin.origin[i + 1] = kin.origin[i] + Product(joint, link.translation);
    kin.com[i] = kin.origin[i + 1] + Product(kin.rotation[i + 1], link.com);
  }
  kin.tool = kin.origin[N] + Product(kin.rotation[N], chain.tool_point);
}

// The same with the shortcuts of `structure` (FindChainStructure of this chain) in fixed point,
// where they replace rounded 64-bit products by moves: 2 100 of 5 900 instructions on a Cortex-M3.
// With a floating-point unit a multiply-add costs what a move costs, and the shortcuts' branches
// and indexed loads made the kinematics dearer (docs/performance.md): there the general products.
template <typename Scalar, int N>
void ComputeKinematics(const Chain<Scalar, N>& chain, const ChainStructure<N>& structure,
                       const VectorN<Scalar, N>& q, Kinematics<Scalar, N>* out) {
  if constexpr (kIsFloatingPoint<Scalar>) {
    (void)structure;
    ComputeKinematics(chain, q, out);
  } else {
    Kinematics<Scalar, N>& kin = *out;
    kin.rotation[0].setIdentity();
    kin.origin[0].setZero();
    for (int i = 0; i < N; ++i) {
      const Link<Scalar>& link = chain.links[i];
      const auto& frame = structure.links[i];
      const Matrix3<Scalar> joint = TimesRotationZ(kin.rotation[i], q[i]);
      if (frame.permuted) {
        for (int col = 0; col < 3; ++col) {
          const Vector3<Scalar> source = joint.col(frame.source[col]);
          kin.rotation[i + 1].col(col) = frame.negated[col] ? Vector3<Scalar>(-source) : source;
        }
      } else {
        kin.rotation[i + 1] = Product(joint, link.rotation);
      }
      kin.origin[i + 1] = kin.origin[i] + structure_detail::SparseProduct(joint, link.translation,
                                                                          frame.translation_terms);
      kin.com[i] = kin.origin[i + 1] + Product(kin.rotation[i + 1], link.com);
    }
    kin.tool = kin.origin[N] + structure_detail::SparseProduct(kin.rotation[N], chain.tool_point,
                                                               structure.tool_terms);
  }
}

template <typename Scalar, int N>
Kinematics<Scalar, N> ComputeKinematics(const Chain<Scalar, N>& chain,
                                        const VectorN<Scalar, N>& q) {
  Kinematics<Scalar, N> kin;
  ComputeKinematics(chain, q, &kin);
  return kin;
}

// Tool-point Jacobian: column i = z_i x (tool - o_i), so x' = J q'.
template <typename Scalar, int N>
Jacobian<Scalar, N> ToolJacobian(const Kinematics<Scalar, N>& kin) {
  Jacobian<Scalar, N> jacobian;
  for (int i = 0; i < N; ++i) {
    jacobian.col(i) = Cross(kin.axis(i), Vector3<Scalar>(kin.tool - kin.origin[i]));
  }
  return jacobian;
}

// Joint torques equivalent to a force f [N] at the tool point (paper eq. 9).
template <typename Scalar, int N>
VectorN<Scalar, N> JacobianTransposeTimes(const Jacobian<Scalar, N>& jacobian,
                                          const Vector3<Scalar>& force) {
  return jacobian.transpose() * force;
}

// Recursive Newton-Euler: tau = M q'' + C q' + G (with_gravity) or M q'' + C q' (without).
template <typename Scalar, int N>
VectorN<Scalar, N> InverseDynamics(const Chain<Scalar, N>& chain, const Kinematics<Scalar, N>& kin,
                                   const VectorN<Scalar, N>& qd, const VectorN<Scalar, N>& qdd,
                                   bool with_gravity = true) {
  std::array<Vector3<Scalar>, N> omega, domega, com_acceleration;
  Vector3<Scalar> w = Vector3<Scalar>::Zero();
  Vector3<Scalar> dw = Vector3<Scalar>::Zero();
  // Gravity as an upward acceleration of the base (the usual Newton-Euler trick).
  Vector3<Scalar> origin_acceleration =
      with_gravity ? Vector3<Scalar>(-chain.gravity) : Vector3<Scalar>::Zero();
  for (int i = 0; i < N; ++i) {
    const Vector3<Scalar> z = kin.axis(i);
    const Vector3<Scalar> joint_rate = z * qd[i];
    dw = dw + z * qdd[i];
    if (i > 0) {  // the base does not turn: w x z q' is an exact zero at the first joint
      dw = dw + Cross(w, joint_rate);
    }
    w = w + joint_rate;
    const Vector3<Scalar> to_com = kin.com[i] - kin.origin[i];
    const Vector3<Scalar> to_next = kin.origin[i + 1] - kin.origin[i];
    com_acceleration[i] = origin_acceleration + Cross(dw, to_com) + Cross(w, Cross(w, to_com));
    origin_acceleration = origin_acceleration + Cross(dw, to_next) + Cross(w, Cross(w, to_next));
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
    const Vector3<Scalar> n_link = Product(link.inertia, TransposedProduct(rotation, domega[i])) +
                                   Cross(w_link, Product(link.inertia, w_link));
    const Vector3<Scalar> n_com = Product(rotation, n_link);
    const Vector3<Scalar> force = f + child_force;
    Vector3<Scalar> moment =
        n_com + Cross(Vector3<Scalar>(kin.com[i] - kin.origin[i]), f) + child_moment;
    if (i < N - 1) {  // the last link has no child: its force's moment is an exact zero
      moment = moment + Cross(Vector3<Scalar>(kin.origin[i + 1] - kin.origin[i]), child_force);
    }
    tau[i] = Dot(kin.axis(i), moment);
    child_force = force;
    child_moment = moment;
  }
  return tau;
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
