// SPDX-License-Identifier: MIT
// The paper's 5-DOF upper-limb exoskeleton (eqs. 2-7) as a Chain, with named lengths and the
// documented inertial parameters; plus the functions that build perturbed plants from it.
// docs/model.md sets each printed transform beside the one built here and gives the sources.
//
// Joints: q0, q1, q2 shoulder, q3 elbow, q4 forearm pronation. Base frame: z0 is the q0 axis,
// vertical, gravity along -z0; at q = 0 the arm hangs straight down (upper arm and forearm along
// -z0), the posture of scenario 3.
#pragma once

#include <array>

#include "exo/model/chain.hpp"

namespace exo::model {

constexpr int kExoJoints = 5;

template <typename Scalar>
using ExoChain = Chain<Scalar, kExoJoints>;

// Lengths of eqs. (3)-(7) [m].
struct ExoGeometry {
  double base_offset_m = 0.06035;  // "60.35" in eq. (3), read in mm
  double scap_m = 0.08;            // "scap", eq. (4): shoulder joint spacing (chosen)
  double link_m = 0.28;            // "link", eq. (5): upper arm, Zatsiorsky 2002 male 0.2817 m
  double elbow_offset_m = 0.001;   // the unnamed unit length of eq. (6), read in mm like 60.35
  double fullarm_m = 0.25;         // "fullarm", eq. (7): elbow to cuff, forearm 0.2689 m
};

// How each link's inertia is made up (docs/model.md): a thin-walled tube of `structure_kg` from
// the link's proximal joint to its distal frame, plus a point mass `distal_kg` at the distal frame
// (the next joint's actuator, or the cuff and force sensor on the last link).
struct ExoMassBudget {
  std::array<double, kExoJoints> structure_kg = {0.15, 0.25, 0.60, 0.10, 0.40};
  // AK80-9 (0.49 kg) on joints 2-4, AK60-6 (0.38 kg) on joint 5, cuff + F/T sensor (0.30 kg).
  std::array<double, kExoJoints> distal_kg = {0.49, 0.49, 0.49, 0.38, 0.30};
  double tube_radius_m = 0.03;
};

inline constexpr double kStandardGravity = 9.80665;  // [m/s^2]

// Inertia of a thin-walled tube from point a to point b (link frame) plus a point mass at b.
template <typename Scalar>
void SetTubeWithDistalMass(const Vector3<Scalar>& a, const Vector3<Scalar>& b, Scalar tube_kg,
                           Scalar distal_kg, Scalar radius_m, Link<Scalar>* link) {
  const Vector3<Scalar> mid = (a + b) / Scalar(2);
  const Scalar total = tube_kg + distal_kg;
  const Vector3<Scalar> com =
      total > Scalar(0) ? Vector3<Scalar>((tube_kg * mid + distal_kg * b) / total) : mid;
  const Vector3<Scalar> axis = b - a;
  const Scalar length = axis.norm();
  Matrix3<Scalar> tube = Matrix3<Scalar>::Identity() * (tube_kg * radius_m * radius_m);  // axial
  if (length > Scalar(0)) {
    const Vector3<Scalar> u = axis / length;
    // I = m r^2 u u^T + m (r^2/2 + L^2/12) (I - u u^T)
    const Matrix3<Scalar> along = u * u.transpose();
    tube = tube_kg * radius_m * radius_m * along +
           tube_kg * (radius_m * radius_m / Scalar(2) + length * length / Scalar(12)) *
               (Matrix3<Scalar>::Identity() - along);
  }
  link->mass = total;
  link->com = com;
  link->inertia =
      tube + tube_kg * ParallelAxis<Scalar>(mid - com) + distal_kg * ParallelAxis<Scalar>(b - com);
}

// The chain of eqs. (3)-(7). Each printed rotation block is reproduced exactly; the translations
// are the DH-consistent ones (T0^1 has sin and cos swapped in print, T2^3's translation ignores the
// -90 deg offset its rotation has).
template <typename Scalar>
ExoChain<Scalar> MakeExoChain(const ExoGeometry& g = {}, const ExoMassBudget& budget = {}) {
  ExoChain<Scalar> chain;
  const auto s = [](double v) { return static_cast<Scalar>(v); };
  const Scalar quarter = s(1.5707963267948966);
  // T0^1 = Rz(q0) Rx(+90deg), translation Rz(q0) (a, 0, 0).
  chain.links[0].rotation = RotationX(quarter);
  chain.links[0].translation = Vector3<Scalar>(s(g.base_offset_m), 0, 0);
  // T1^2 = Rz(q1), translation Rz(q1) (scap, 0, 0): as printed.
  chain.links[1].rotation = Matrix3<Scalar>::Identity();
  chain.links[1].translation = Vector3<Scalar>(s(g.scap_m), 0, 0);
  // T2^3 = Rz(q2) Rz(-90deg) Rx(-90deg), translation Rz(q2) Rz(-90deg) (link, 0, 0).
  chain.links[2].rotation = RotationZ(-quarter) * RotationX(-quarter);
  chain.links[2].translation = Vector3<Scalar>(0, -s(g.link_m), 0);
  // T3^4 = Rz(q3) Ry(-90deg), translation Rz(q3) (-l, 0, 0) = l along z4: as printed, l named.
  chain.links[3].rotation = RotationY(-quarter);
  chain.links[3].translation = Vector3<Scalar>(-s(g.elbow_offset_m), 0, 0);
  // T4^5 = Rz(q4), translation (0, 0, -fullarm): as printed.
  chain.links[4].rotation = Matrix3<Scalar>::Identity();
  chain.links[4].translation = Vector3<Scalar>(0, 0, -s(g.fullarm_m));

  for (int i = 0; i < kExoJoints; ++i) {
    Link<Scalar>& link = chain.links[i];
    // In link i's own frame the proximal joint sits at -R^T p, the distal frame at the origin.
    const Vector3<Scalar> proximal = -(link.rotation.transpose() * link.translation);
    SetTubeWithDistalMass<Scalar>(proximal, Vector3<Scalar>::Zero(), s(budget.structure_kg[i]),
                                  s(budget.distal_kg[i]), s(budget.tube_radius_m), &link);
  }
  chain.gravity = Vector3<Scalar>(0, 0, -s(kStandardGravity));
  chain.tool_point = Vector3<Scalar>::Zero();  // the cuff is at the origin of frame 5
  return chain;
}

// Uniform perturbations of a nominal chain, the way the plant differs from the controller's model:
// - lengths scale every translation, centre of mass and the tool point by `length`, and the
//   rotational inertias by length^2 (a body stretched at constant mass);
// - `mass` scales masses and rotational inertias.
// Scenario 3 of the paper is {length = 1.1, mass = 1}.
struct ChainScaling {
  double length = 1.0;
  double mass = 1.0;
};

template <typename Scalar, int N>
Chain<Scalar, N> ScaleChain(const Chain<Scalar, N>& nominal, const ChainScaling& scaling) {
  Chain<Scalar, N> out = nominal;
  const Scalar length = static_cast<Scalar>(scaling.length);
  const Scalar mass = static_cast<Scalar>(scaling.mass);
  for (auto& link : out.links) {
    link.translation *= length;
    link.com *= length;
    link.mass *= mass;
    link.inertia *= mass * length * length;
  }
  out.tool_point *= length;
  return out;
}

// Rigidly attaches a body (mass [kg], CoM and inertia about its CoM in the link's frame) to link i,
// e.g. a strapped human segment (docs/model.md, human data).
template <typename Scalar, int N>
void AttachBody(Chain<Scalar, N>* chain, int link_index, Scalar mass_kg, const Vector3<Scalar>& com,
                const Matrix3<Scalar>& inertia) {
  Link<Scalar>& link = chain->links[link_index];
  const Scalar total = link.mass + mass_kg;
  if (!(total > Scalar(0))) {
    return;
  }
  const Vector3<Scalar> joined = (link.mass * link.com + mass_kg * com) / total;
  link.inertia = link.inertia + link.mass * ParallelAxis<Scalar>(link.com - joined) + inertia +
                 mass_kg * ParallelAxis<Scalar>(com - joined);
  link.mass = total;
  link.com = joined;
}

}  // namespace exo::model
