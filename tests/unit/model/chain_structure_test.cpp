// SPDX-License-Identifier: MIT
// The kinematics' shortcuts for the chain's structure (FindChainStructure): which frames they
// find in the paper's chain and in others, and the kinematics they give in Q11.20 (where they are
// taken) against KDL's forward kinematics and against the general products.
#include <catch2/catch.hpp>
#include <cmath>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <random>

#include "exo/core/fixed.hpp"
#include "exo/model/dynamics.hpp"
#include "exo/model/exo_model.hpp"
#include "kdl_chain.hpp"

namespace em = exo::model;

namespace {

template <typename Scalar>
em::VectorN<Scalar, 5> RandomAngles(std::mt19937_64& random) {
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  em::VectorN<Scalar, 5> q;
  for (int i = 0; i < 5; ++i) {
    q[i] = static_cast<Scalar>(angle(random));
  }
  return q;
}

// The largest difference between two kinematics, over every frame, centre of mass and the tool.
template <typename Scalar>
double Difference(const em::Kinematics<Scalar, 5>& a, const em::Kinematics<Scalar, 5>& b) {
  double worst = 0;
  const auto track = [&worst](const auto& x, const auto& y) {
    for (int k = 0; k < x.size(); ++k) {
      worst = std::max(worst, std::abs(static_cast<double>(x(k)) - static_cast<double>(y(k))));
    }
  };
  for (int i = 0; i <= 5; ++i) {
    track(a.rotation[i], b.rotation[i]);
    track(a.origin[i], b.origin[i]);
  }
  for (int i = 0; i < 5; ++i) {
    track(a.com[i], b.com[i]);
  }
  track(a.tool, b.tool);
  return worst;
}

// The structured and the general kinematics of one chain at 1000 random poses.
template <typename Scalar>
double WorstDifference(const em::Chain<Scalar, 5>& chain, const em::ChainStructure<5>& structure) {
  std::mt19937_64 random(11);
  double worst = 0;
  for (int n = 0; n < 1000; ++n) {
    const auto q = RandomAngles<Scalar>(random);
    em::Kinematics<Scalar, 5> general, structured;
    em::ComputeKinematics(chain, q, &general);
    em::ComputeKinematics(chain, structure, q, &structured);
    worst = std::max(worst, Difference(general, structured));
  }
  return worst;
}

}  // namespace

TEST_CASE("the paper's chain has quarter-turn rotations and axis-aligned offsets",
          "[unit][model]") {
  const auto check = [](const auto& chain) {
    const auto structure = em::FindChainStructure(chain);
    for (int i = 0; i < 5; ++i) {
      CHECK(structure.links[i].permuted);
      const unsigned terms = structure.links[i].translation_terms;
      CHECK((terms != 0 && (terms & (terms - 1)) == 0));  // one coordinate
    }
    CHECK(structure.tool_terms == 0);  // the cuff at the last frame's origin
  };
  check(em::MakeExoChain<double>());
  check(em::MakeExoChain<double>().Cast<float>());
  check(em::MakeExoChain<float>());  // cos(pi/2) evaluated in float: -4.4e-8
  check(em::MakeExoChain<double>().Cast<exo::Q20>());
}

TEST_CASE("frames that are not signed permutations keep the general product", "[unit][model]") {
  auto chain = em::MakeExoChain<double>();
  chain.links[0].rotation = em::RotationX(0.3);
  chain.links[1].rotation = em::RotationZ(1e-6) * em::RotationX(M_PI / 2);  // a quarter turn, off
  chain.links[2].rotation << 1, 0, 0, 1, 0, 0, 0, 0, 1;  // one row twice: not a rotation
  chain.links[3].rotation = em::Matrix3<double>::Zero();
  chain.links[4].translation << 0.1, 0, 0.2;
  chain.tool_point << 0, 0.05, 0;
  const auto structure = em::FindChainStructure(chain);
  for (int i = 0; i < 4; ++i) {
    CHECK_FALSE(structure.links[i].permuted);
  }
  CHECK(structure.links[4].permuted);
  CHECK(structure.links[4].translation_terms == 0x5);
  CHECK(structure.tool_terms == 0x2);
  // Another chain's frames with every shortcut: the kinematics as with the general products.
  chain.links[0].rotation = em::RotationY(-M_PI / 2) * em::RotationZ(M_PI);
  chain.links[1].rotation = em::RotationX(M_PI / 2) * em::RotationY(M_PI / 2);
  const auto shortcuts = em::FindChainStructure(chain);
  CHECK(shortcuts.links[0].permuted);
  CHECK(shortcuts.links[1].permuted);
  const auto in_fixed = chain.Cast<exo::Q20>();
  CHECK(WorstDifference(in_fixed, em::FindChainStructure(in_fixed)) == 0.0);
}

TEST_CASE("the structured kinematics agree with KDL at 1000 poses", "[unit][model][kdl]") {
  const auto chain = em::MakeExoChain<double>();
  const auto in_fixed = chain.Cast<exo::Q20>();
  const auto structure = em::FindChainStructure(in_fixed);
  const KDL::Chain kdl_chain = exo::test::ToKdlChain(chain);
  KDL::ChainFkSolverPos_recursive fk(kdl_chain);
  std::mt19937_64 random(3);
  double worst = 0;
  for (int n = 0; n < 1000; ++n) {
    const auto q = RandomAngles<double>(random);
    KDL::JntArray kq(5);
    for (int i = 0; i < 5; ++i) {
      kq(i) = q[i];
    }
    KDL::Frame frame;
    REQUIRE(fk.JntToCart(kq, frame) >= 0);
    em::Kinematics<exo::Q20, 5> kin;
    em::ComputeKinematics(in_fixed, structure, em::VectorN<exo::Q20, 5>(q.cast<exo::Q20>()), &kin);
    for (int r = 0; r < 3; ++r) {
      worst = std::max(worst, std::abs(static_cast<double>(kin.tool[r]) - frame.p[r]));
      for (int c = 0; c < 3; ++c) {
        worst =
            std::max(worst, std::abs(static_cast<double>(kin.rotation[5](r, c)) - frame.M(r, c)));
      }
    }
  }
  CHECK(worst < 2e-5);  // 20 LSB: the angles' and the sines' rounding through five frames
}

TEST_CASE("the shortcuts give the general products' kinematics, bit for bit", "[unit][model]") {
  // In Q11.20 the quarter turns' entries are exactly 0 and +-1, and a single rounded product is
  // what the general sum of it and exact zeros rounds to.
  const auto in_fixed = em::MakeExoChain<double>().Cast<exo::Q20>();
  CHECK(WorstDifference(in_fixed, em::FindChainStructure(in_fixed)) == 0.0);
  // Floating point takes the general products whatever the structure says.
  const auto in_float = em::MakeExoChain<double>().Cast<float>();
  CHECK(WorstDifference(in_float, em::FindChainStructure(in_float)) == 0.0);
}

TEST_CASE("a wrong shortcut is seen: one negated column moves the kinematics", "[unit][model]") {
  const auto chain = em::MakeExoChain<double>().Cast<exo::Q20>();
  auto structure = em::FindChainStructure(chain);
  structure.links[2].negated[1] = !structure.links[2].negated[1];
  CHECK(WorstDifference(chain, structure) > 0.01);
  structure = em::FindChainStructure(chain);
  structure.links[3].source[0] = static_cast<std::uint8_t>((structure.links[3].source[0] + 1) % 3);
  CHECK(WorstDifference(chain, structure) > 0.01);
}
