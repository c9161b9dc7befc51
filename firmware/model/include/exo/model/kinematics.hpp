// SPDX-License-Identifier: MIT
// Kinematics of a Chain, fixed-size and allocation-free, in base-frame coordinates: every frame's
// orientation and origin, the links' centres of mass, the tool (cuff) point, the 3 x N
// translational Jacobian of the tool point and J^T f. The chain's constant quarter turns and
// axis-aligned offsets are found once (FindChainStructure) and skipped in fixed point.
// Joint i (0-based) turns about the z axis of frame i through its origin o_i; link i is the body
// of frame i + 1. Units: rad, m.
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
    kin.origin[i + 1] = ProductAdd(kin.origin[i], joint, link.translation);
    kin.com[i] = ProductAdd(kin.origin[i + 1], kin.rotation[i + 1], link.com);
  }
  kin.tool = ProductAdd(kin.origin[N], kin.rotation[N], chain.tool_point);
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

}  // namespace exo::model
