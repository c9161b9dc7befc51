// SPDX-License-Identifier: MIT
// What every controller takes and returns (docs/control.md).
//   Measurements: joint angles q [rad], rates q' [rad/s], and the cuff force f_c [N] as the sensor
//   reports it, in the sensor frame (frame N of the chain; f_c is the force the human applies to
//   the exoskeleton).
//   Output: joint torque commands [N m] and diagnostics. The error of paper eq. (19) is
//   e = J(q)^T f_c - tau_d [N m]: the joint torque the human exerts through the cuff, less the
//   torque the device asks of them. tau_d = 0 (f_d = 0, the paper's case) inside the soft range,
//   where e -> 0 is transparency; at a virtual wall tau_d is the wall's (app/soft_limits.hpp).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "exo/status.hpp"

namespace exo::control {

enum class ControllerKind : std::uint8_t {
  kSmc,      // integral sliding surface (eq. 22), sign reaching law
  kFitsmc,   // fractional integral terminal surface (eq. 24), exponential reaching law (31)
  kAfitsmc,  // the wearable AFITSM: the paper's surface, reaching law and IT2 FIS with gains that
             // decrease as well as grow, anti-windup and continuous switching (docs/control.md)
  kAfitsmcPaper,  // the paper's AFITSM exactly: FITSMC with K1, K2 adapted by eqs. (60)-(72)
  kPassivity,  // adaptive passivity-based, Slotine-Li with an admittance reference (reconstruction)
  kAfsmc,      // adaptive fuzzy sliding mode (reconstruction)
  kGravity,    // gravity and friction compensation alone: the transparency floor
  kAdmittance,  // admittance: virtual mass-damper to a reference velocity, PD + model feedforward
};

inline constexpr ControllerKind kAllControllers[] = {
    ControllerKind::kSmc,          ControllerKind::kFitsmc,    ControllerKind::kAfitsmc,
    ControllerKind::kAfitsmcPaper, ControllerKind::kPassivity, ControllerKind::kAfsmc,
    ControllerKind::kGravity,      ControllerKind::kAdmittance};

// The controllers an object can run, as a bit set: a firmware image compiles only the ones in its
// set (the others' code and state are left out; configuring one is refused).
using ControllerSet = std::uint16_t;
constexpr ControllerSet ControllerBit(ControllerKind kind) {
  return static_cast<ControllerSet>(1U << static_cast<unsigned>(kind));
}
inline constexpr ControllerSet kEveryController = 0xFF;
constexpr bool Contains(ControllerSet set, ControllerKind kind) {
  return (set & ControllerBit(kind)) != 0;
}

// The names used everywhere: command lines, files, tables.
constexpr const char* ControllerName(ControllerKind kind) {
  switch (kind) {
    case ControllerKind::kSmc:
      return "smc";
    case ControllerKind::kFitsmc:
      return "fitsmc";
    case ControllerKind::kAfitsmc:
      return "afitsmc";
    case ControllerKind::kAfitsmcPaper:
      return "afitsmc-paper";
    case ControllerKind::kPassivity:
      return "passivity";
    case ControllerKind::kAfsmc:
      return "afsmc";
    case ControllerKind::kGravity:
      return "gravity";
    case ControllerKind::kAdmittance:
      return "admittance";
  }
  return "unknown";
}

// Parses a controller name; false if unknown.
inline bool ParseControllerName(const char* name, ControllerKind* kind) {
  for (const ControllerKind k : kAllControllers) {
    const char* a = ControllerName(k);
    const char* b = name;
    while (*a != '\0' && *a == *b) {
      ++a;
      ++b;
    }
    if (*a == '\0' && *b == '\0') {
      *kind = k;
      return true;
    }
  }
  return false;
}

template <typename Scalar, int N>
using JointVector = Eigen::Matrix<Scalar, N, 1>;

template <typename Scalar, int N>
struct Measurements {
  Eigen::Matrix<Scalar, N, 1> q = Eigen::Matrix<Scalar, N, 1>::Zero();   // [rad]
  Eigen::Matrix<Scalar, N, 1> qd = Eigen::Matrix<Scalar, N, 1>::Zero();  // [rad/s]
  Eigen::Matrix<Scalar, 3, 1> cuff_force =
      Eigen::Matrix<Scalar, 3, 1>::Zero();  // [N], sensor frame
  // tau_d: the joint torque the human should exert, zero but at a virtual wall [N m]
  Eigen::Matrix<Scalar, N, 1> desired_interaction_nm = Eigen::Matrix<Scalar, N, 1>::Zero();
};

template <typename Scalar, int N>
struct ControlOutput {
  Eigen::Matrix<Scalar, N, 1> torque = Eigen::Matrix<Scalar, N, 1>::Zero();  // command [N m]
  Eigen::Matrix<Scalar, N, 1> error = Eigen::Matrix<Scalar, N, 1>::Zero();  // J^T f_c - tau_d [N m]
  Eigen::Matrix<Scalar, N, 1> surface =
      Eigen::Matrix<Scalar, N, 1>::Zero();                                  // s (controller's own)
  Eigen::Matrix<Scalar, N, 1> gain1 = Eigen::Matrix<Scalar, N, 1>::Zero();  // K1 (adapted or fixed)
  Eigen::Matrix<Scalar, N, 1> gain2 =
      Eigen::Matrix<Scalar, N, 1>::Zero();  // K2, or the second adapted gain
  // kOk; kNotFinite when a measurement (or a computed value) was NaN or infinite: the torque is
  // then zero and no internal state moved.
  Status status = Status::kOk;
  bool saturated = false;  // some joint's command hit its torque limit
  // The passivity layer (port_tank.hpp), when on: the port tank's level [J] and the scale of the
  // active terms (1 without the layer).
  Scalar port_energy_j{0};
  Scalar active_scale{1};
};

}  // namespace exo::control
