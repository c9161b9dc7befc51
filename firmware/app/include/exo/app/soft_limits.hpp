// SPDX-License-Identifier: MIT
// Virtual walls at the edges of the soft range (docs/safety.md). Inside the range the desired
// interaction torque is zero (transparency); past an edge by a depth d > 0 [rad] the human is
// asked to push with
//   tau_d = k d + b q' min(1, d / w)     (b only while q' moves deeper into the wall)
// so that zero-force use is pushed back before it reaches the hard range. The controllers track
// e = J^T f_c - tau_d (their force feedback renders the wall); gravity compensation, which has no
// force feedback, commands -tau_d. tau_d is continuous in q and q' (the damping fades in over w),
// and one-sided damping does not hold the arm in the wall on its way out.
#pragma once

#include <Eigen/Core>
#include <array>

#include "exo/app/supervisor.hpp"

namespace exo::app {

struct SoftLimits {
  std::array<float, kSupervisedJoints> low_rad{};   // walls begin below this [rad]
  std::array<float, kSupervisedJoints> high_rad{};  // and above this [rad]
  float stiffness_nm_rad = 20.0F;                   // k [N m/rad]
  float damping_nms_rad = 2.0F;                     // b [N m s/rad]
  float damping_ramp_rad = 0.05F;                   // w [rad]
};

// tau_d for every joint [N m] at positions q [rad] and velocities qd [rad/s].
template <typename Scalar, int N>
Eigen::Matrix<Scalar, N, 1> WallTorque(const SoftLimits& walls,
                                       const Eigen::Matrix<Scalar, N, 1>& q,
                                       const Eigen::Matrix<Scalar, N, 1>& qd) {
  static_assert(N <= kSupervisedJoints, "one wall pair per supervised joint");
  const Scalar k = static_cast<Scalar>(walls.stiffness_nm_rad);
  const Scalar b = static_cast<Scalar>(walls.damping_nms_rad);
  const Scalar inverse_ramp = Scalar(1) / static_cast<Scalar>(walls.damping_ramp_rad);
  Eigen::Matrix<Scalar, N, 1> tau = Eigen::Matrix<Scalar, N, 1>::Zero();
  for (int j = 0; j < N; ++j) {
    const Scalar high = static_cast<Scalar>(walls.high_rad[j]);
    const Scalar low = static_cast<Scalar>(walls.low_rad[j]);
    Scalar depth = Scalar(0);  // signed: positive past the high edge
    if (q[j] > high) {
      depth = q[j] - high;
    } else if (q[j] < low) {
      depth = q[j] - low;
    } else {
      continue;
    }
    const Scalar magnitude = depth > Scalar(0) ? depth : -depth;
    const Scalar fade = magnitude * inverse_ramp < Scalar(1) ? magnitude * inverse_ramp : Scalar(1);
    const bool deeper = (depth > Scalar(0)) == (qd[j] > Scalar(0));
    tau[j] = k * depth + (deeper ? b * fade * qd[j] : Scalar(0));
  }
  return tau;
}

}  // namespace exo::app
