// SPDX-License-Identifier: MIT
// Builds the KDL twin of an exo-zf Chain from the same parameters: one Segment per link with a
// RotZ joint, the link's constant frame as the segment tip, and the link inertia in the tip frame
// (KDL's RigidBodyInertia takes the rotational inertia about the centre of mass).
#pragma once

#include <kdl/chain.hpp>
#include <kdl/frames.hpp>
#include <kdl/rigidbodyinertia.hpp>
#include <kdl/rotationalinertia.hpp>

#include "exo/model/chain.hpp"

namespace exo::test {

inline KDL::RotationalInertia ToKdlRotationalInertia(const Eigen::Matrix3d& i) {
  return KDL::RotationalInertia(i(0, 0), i(1, 1), i(2, 2), i(0, 1), i(0, 2), i(1, 2));
}

inline KDL::RigidBodyInertia ToKdlInertia(const exo::model::Link<double>& link) {
  return KDL::RigidBodyInertia(link.mass, KDL::Vector(link.com[0], link.com[1], link.com[2]),
                               ToKdlRotationalInertia(link.inertia));
}

template <int N>
KDL::Chain ToKdlChain(const exo::model::Chain<double, N>& chain) {
  KDL::Chain kdl;
  for (int i = 0; i < N; ++i) {
    const auto& link = chain.links[i];
    const auto& r = link.rotation;
    const KDL::Rotation rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0),
                                 r(2, 1), r(2, 2));
    const KDL::Vector translation(link.translation[0], link.translation[1], link.translation[2]);
    kdl.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame(rotation, translation),
                                ToKdlInertia(link)));
  }
  return kdl;
}

}  // namespace exo::test
