// SPDX-License-Identifier: MIT
// A serial chain of revolute joints, KDL-style: link i's frame is reached from link i-1's by a
// rotation q_i about the local z axis followed by a constant link frame (rotation, translation):
//   T_{i-1}^i(q_i) = Rz(q_i) * [R_i | p_i]
// Frame 0 is the base; the joint axis of joint i is the z axis of frame i-1 through its origin.
// Each link carries its rigid-body inertia expressed in its own frame (mass, centre of mass,
// rotational inertia about the centre of mass). The capacity is a template parameter; a chain
// always uses all its joints. Units: m, kg, kg m^2, m/s^2.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products
#include <array>
#include <cmath>

#include "exo/core/scalar.hpp"

namespace exo::model {

template <typename Scalar>
using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
template <typename Scalar>
using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;

template <typename Scalar>
struct Link {
  Matrix3<Scalar> rotation = Matrix3<Scalar>::Identity();  // R_i, constant part of T_{i-1}^i
  Vector3<Scalar> translation = Vector3<Scalar>::Zero();   // p_i [m], in the frame after Rz(q_i)
  Scalar mass{0};                                          // [kg]
  Vector3<Scalar> com = Vector3<Scalar>::Zero();           // centre of mass in frame i [m]
  Matrix3<Scalar> inertia = Matrix3<Scalar>::Zero();  // about the centre of mass, frame i [kg m^2]
};

template <typename Scalar, int kJoints>
struct Chain {
  static constexpr int kDof = kJoints;
  std::array<Link<Scalar>, kJoints> links{};
  Vector3<Scalar> gravity =
      Vector3<Scalar>::Zero();  // gravitational acceleration, base frame [m/s^2]
  Vector3<Scalar> tool_point = Vector3<Scalar>::Zero();  // cuff point in the last frame [m]

  // Converts every parameter to another scalar type (the firmware's nominal model is designed in
  // double and run in float on a Cortex-M4F).
  template <typename Other>
  Chain<Other, kJoints> Cast() const {
    Chain<Other, kJoints> out;
    for (int i = 0; i < kJoints; ++i) {
      out.links[i].rotation = links[i].rotation.template cast<Other>();
      out.links[i].translation = links[i].translation.template cast<Other>();
      out.links[i].mass = static_cast<Other>(links[i].mass);
      out.links[i].com = links[i].com.template cast<Other>();
      out.links[i].inertia = links[i].inertia.template cast<Other>();
    }
    out.gravity = gravity.template cast<Other>();
    out.tool_point = tool_point.template cast<Other>();
    return out;
  }
};

// (r.r) I - r r^T: the parallel-axis term of a unit mass at offset r [m^2].
template <typename Scalar>
Matrix3<Scalar> ParallelAxis(const Vector3<Scalar>& r) {
  return r.squaredNorm() * Matrix3<Scalar>::Identity() - r * r.transpose();
}

// Rz(angle) [rad].
template <typename Scalar>
Matrix3<Scalar> RotationZ(Scalar angle_rad) {
  const Scalar c = Cos(angle_rad);
  const Scalar s = Sin(angle_rad);
  Matrix3<Scalar> r;
  r << c, -s, Scalar(0), s, c, Scalar(0), Scalar(0), Scalar(0), Scalar(1);
  return r;
}

template <typename Scalar>
Matrix3<Scalar> RotationX(Scalar angle_rad) {
  const Scalar c = Cos(angle_rad);
  const Scalar s = Sin(angle_rad);
  Matrix3<Scalar> r;
  r << Scalar(1), Scalar(0), Scalar(0), Scalar(0), c, -s, Scalar(0), s, c;
  return r;
}

template <typename Scalar>
Matrix3<Scalar> RotationY(Scalar angle_rad) {
  const Scalar c = Cos(angle_rad);
  const Scalar s = Sin(angle_rad);
  Matrix3<Scalar> r;
  r << c, Scalar(0), s, Scalar(0), Scalar(1), Scalar(0), -s, Scalar(0), c;
  return r;
}

}  // namespace exo::model
