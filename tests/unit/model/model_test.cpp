// SPDX-License-Identifier: MIT
// The exoskeleton model against Orocos KDL, an independent implementation: the KDL chain is built
// inside the test from the same parameters, and FK, Jacobian, inverse dynamics, M, C q' and G are
// compared at 1000 random states. Plus the structural properties (M symmetric positive definite,
// q'^T (M' - 2C) q' = 0) and the paper's printed transforms.
#include <Eigen/Eigenvalues>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <random>

#include "alloc_counter.hpp"
#include "exo/model/dynamics.hpp"
#include "exo/model/exo_model.hpp"
#include "kdl_chain.hpp"

namespace em = exo::model;
using Vec5 = em::VectorN<double, 5>;
using Mat5 = em::MatrixN<double, 5>;

namespace {

// max |a - b| / max(max |b|, 1e-9): relative to the size of the whole quantity.
template <typename A, typename B>
double RelativeError(const A& a, const B& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(b.cwiseAbs().maxCoeff(), 1e-9);
}

void CompareWithKdl(const em::ExoChain<double>& chain, int states, std::uint64_t seed) {
  const KDL::Chain kdl_chain = exo::test::ToKdlChain(chain);
  const KDL::Vector g(chain.gravity[0], chain.gravity[1], chain.gravity[2]);
  KDL::ChainFkSolverPos_recursive fk(kdl_chain);
  KDL::ChainJntToJacSolver jac_solver(kdl_chain);
  KDL::ChainIdSolver_RNE id_solver(kdl_chain, g);
  KDL::ChainDynParam dyn(kdl_chain, g);

  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), rate(-3.0, 3.0), accel(-10.0, 10.0);
  double worst[6] = {};
  for (int s = 0; s < states; ++s) {
    Vec5 q, qd, qdd;
    KDL::JntArray kq(5), kqd(5), kqdd(5), torque(5), coriolis(5), gravity(5);
    for (int i = 0; i < 5; ++i) {
      kq(i) = q[i] = angle(random);
      kqd(i) = qd[i] = rate(random);
      kqdd(i) = qdd[i] = accel(random);
    }
    const auto terms = em::EvaluateModel(chain, q, qd);
    const auto kin = em::ComputeKinematics(chain, q);
    const Vec5 tau = em::InverseDynamics(chain, kin, qd, qdd);

    KDL::Frame frame;
    REQUIRE(fk.JntToCart(kq, frame) >= 0);
    KDL::Jacobian jacobian(5);
    REQUIRE(jac_solver.JntToJac(kq, jacobian) >= 0);
    KDL::Wrenches no_wrench(kdl_chain.getNrOfSegments(), KDL::Wrench::Zero());
    REQUIRE(id_solver.CartToJnt(kq, kqd, kqdd, no_wrench, torque) >= 0);
    KDL::JntSpaceInertiaMatrix mass(5);
    REQUIRE(dyn.JntToMass(kq, mass) >= 0);
    REQUIRE(dyn.JntToCoriolis(kq, kqd, coriolis) >= 0);
    REQUIRE(dyn.JntToGravity(kq, gravity) >= 0);

    const Eigen::Vector3d kdl_position(frame.p.x(), frame.p.y(), frame.p.z());
    const Eigen::Matrix<double, 3, 5> kdl_jacobian = jacobian.data.topRows<3>();
    const double errors[6] = {RelativeError(terms.tool, kdl_position),
                              RelativeError(terms.jacobian, kdl_jacobian),
                              RelativeError(tau, torque.data),
                              RelativeError(terms.mass, mass.data),
                              RelativeError(terms.coriolis, coriolis.data),
                              RelativeError(terms.gravity, gravity.data)};
    for (int k = 0; k < 6; ++k) {
      worst[k] = std::max(worst[k], errors[k]);
    }
    // Inverse dynamics is M q'' + C q' + G.
    REQUIRE(RelativeError(tau, Vec5(terms.mass * qdd + terms.coriolis + terms.gravity)) < 1e-12);
  }
  std::printf(
      "KDL agreement over %d states (max relative error): FK %.1e  J %.1e  ID %.1e  "
      "M %.1e  Cq' %.1e  G %.1e\n",
      states, worst[0], worst[1], worst[2], worst[3], worst[4], worst[5]);
  for (const double w : worst) {
    CHECK(w < 1e-10);
  }
}

}  // namespace

TEST_CASE("FK, Jacobian, inverse dynamics, M, C q', G agree with KDL at 1000 states",
          "[unit][model][kdl]") {
  CompareWithKdl(em::MakeExoChain<double>(), 1000, 1);
}

TEST_CASE("perturbed and augmented chains agree with KDL too", "[unit][model][kdl]") {
  // Scenario 3's plant (lengths +10 %), a heavier plant, and a strapped human forearm.
  CompareWithKdl(em::ScaleChain(em::MakeExoChain<double>(), {1.1, 1.0}), 200, 2);
  CompareWithKdl(em::ScaleChain(em::MakeExoChain<double>(), {0.9, 1.3}), 200, 3);
  auto with_arm = em::MakeExoChain<double>();
  // Zatsiorsky forearm (tests/data/reference/arm_params.out): 1.222 kg, CoM 0.123 m from the
  // elbow along the forearm (+z5 towards the elbow here), I = diag(0.00673, 0.00621, 0.00129).
  em::AttachBody<double, 5>(&with_arm, 4, 1.222, Eigen::Vector3d(0, 0, 0.25 - 0.123),
                            Eigen::Vector3d(0.00673, 0.00621, 0.00129).asDiagonal());
  CompareWithKdl(with_arm, 200, 4);
}

TEST_CASE("attaching a body adds inertia like KDL's rigid-body sum", "[unit][model][kdl]") {
  auto chain = em::MakeExoChain<double>();
  const auto before = chain.links[2];
  const Eigen::Vector3d com(0.01, -0.14, 0.02);
  Eigen::Matrix3d inertia;
  inertia << 0.013, 0.001, 0.0, 0.001, 0.0116, 0.0005, 0.0, 0.0005, 0.004;
  em::AttachBody<double, 5>(&chain, 2, 2.025, com, inertia);
  const KDL::RigidBodyInertia sum =
      exo::test::ToKdlInertia(before) +
      KDL::RigidBodyInertia(2.025, KDL::Vector(com[0], com[1], com[2]),
                            exo::test::ToKdlRotationalInertia(inertia));
  const KDL::RigidBodyInertia ours = exo::test::ToKdlInertia(chain.links[2]);
  CHECK(std::fabs(sum.getMass() - ours.getMass()) < 1e-14);
  for (int i = 0; i < 3; ++i) {
    CHECK(std::fabs(sum.getCOG()(i) - ours.getCOG()(i)) < 1e-14);
  }
  // KDL stores the rotational inertia about the reference point; compare that.
  const KDL::RotationalInertia kdl_sum = sum.getRotationalInertia();  // returned by value
  const KDL::RotationalInertia kdl_ours = ours.getRotationalInertia();
  const Eigen::Map<const Eigen::Matrix3d> a(kdl_sum.data);
  const Eigen::Map<const Eigen::Matrix3d> b(kdl_ours.data);
  CHECK((a - b).cwiseAbs().maxCoeff() < 1e-14);
}

TEST_CASE("M is symmetric positive definite and M' - 2C is skew", "[unit][model]") {
  const auto chain = em::MakeExoChain<double>();
  std::mt19937_64 random(5);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), rate(-3.0, 3.0);
  for (int s = 0; s < 1000; ++s) {
    Vec5 q, qd;
    for (int i = 0; i < 5; ++i) {
      q[i] = angle(random);
      qd[i] = rate(random);
    }
    const auto terms = em::EvaluateModel(chain, q, qd);
    REQUIRE((terms.mass - terms.mass.transpose()).cwiseAbs().maxCoeff() < 1e-15);
    const Eigen::SelfAdjointEigenSolver<Mat5> eigen(terms.mass);
    REQUIRE(eigen.eigenvalues().minCoeff() > 0.0);
    // dM/dt along q' by central differences; q'^T M' q' = 2 q'^T C q'.
    const double h = 1e-6;
    const Mat5 mass_plus = em::EvaluateModel(chain, Vec5(q + h * qd), qd).mass;
    const Mat5 mass_minus = em::EvaluateModel(chain, Vec5(q - h * qd), qd).mass;
    const Mat5 mass_rate = (mass_plus - mass_minus) / (2 * h);
    const double lhs = qd.dot(mass_rate * qd);
    const double rhs = 2.0 * qd.dot(terms.coriolis);
    REQUIRE(std::fabs(lhs - rhs) < 1e-6 * std::max(1.0, std::fabs(rhs)));
  }
}

TEST_CASE("the paper's printed transforms, beside the chain's", "[unit][model][paper]") {
  // Eqs. (3)-(7) with the geometry in the paper's own unit: 60.35 and the unnamed 1 in mm are
  // compared here with scap = 2, link = 3, fullarm = 4 (any values) and the chain built with the
  // same numbers, so each printed matrix can be checked entry by entry.
  em::ExoGeometry g;
  g.base_offset_m = 60.35;
  g.scap_m = 2.0;
  g.link_m = 3.0;
  g.elbow_offset_m = 1.0;
  g.fullarm_m = 4.0;
  const auto chain = em::MakeExoChain<double>(g);
  auto printed = [&](int joint, double q) {
    const double c = std::cos(q), s = std::sin(q);
    Eigen::Matrix4d t;
    switch (joint) {
      case 0:
        t << c, 0, s, 60.35 * s, s, 0, -c, 60.35 * c, 0, 1, 0, 0, 0, 0, 0, 1;
        break;
      case 1:
        t << c, -s, 0, 2 * c, s, c, 0, 2 * s, 0, 0, 1, 0, 0, 0, 0, 1;
        break;
      case 2:
        t << s, 0, c, 3 * c, -c, 0, s, 3 * s, 0, -1, 0, 0, 0, 0, 0, 1;
        break;
      case 3:
        t << 0, -s, -c, -c, 0, c, -s, -s, 1, 0, 0, 0, 0, 0, 0, 1;
        break;
      default:
        t << c, -s, 0, 0, s, c, 0, 0, 0, 0, 1, -4, 0, 0, 0, 1;
        break;
    }
    return t;
  };
  auto ours = [&](int joint, double q) {
    Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
    const Eigen::Matrix3d rz = em::RotationZ(q);
    t.topLeftCorner<3, 3>() = rz * chain.links[joint].rotation;
    t.topRightCorner<3, 1>() = rz * chain.links[joint].translation;
    return t;
  };
  const double q = 0.7;
  for (int joint = 0; joint < 5; ++joint) {
    const Eigen::Matrix4d p = printed(joint, q), o = ours(joint, q);
    std::printf("T%d^%d at q = %.1f\n  printed:              chain:\n", joint, joint + 1, q);
    for (int r = 0; r < 3; ++r) {
      std::printf("  [%6.3f %6.3f %6.3f %8.3f]  [%6.3f %6.3f %6.3f %8.3f]\n", p(r, 0), p(r, 1),
                  p(r, 2), p(r, 3), o(r, 0), o(r, 1), o(r, 2), o(r, 3));
    }
    INFO("joint " << joint);
    // Every rotation block is reproduced exactly.
    CHECK((p.topLeftCorner<3, 3>() - o.topLeftCorner<3, 3>()).cwiseAbs().maxCoeff() < 1e-15);
    const Eigen::Vector3d printed_p = p.topRightCorner<3, 1>(), our_p = o.topRightCorner<3, 1>();
    if (joint == 0) {
      // Printed (a sin q, a cos q, 0); DH with this rotation gives (a cos q, a sin q, 0).
      CHECK((our_p - Eigen::Vector3d(printed_p[1], printed_p[0], 0)).norm() < 1e-12);
    } else if (joint == 2) {
      // Printed link (cos q, sin q, 0): DH without the -90 deg offset of the printed rotation.
      // With it the link lies along x3 = (sin q, -cos q, 0).
      CHECK((our_p - 3.0 * Eigen::Vector3d(std::sin(q), -std::cos(q), 0)).norm() < 1e-12);
      CHECK((our_p - o.block<3, 1>(0, 0) * 3.0).norm() < 1e-12);
    } else {
      CHECK((our_p - printed_p).norm() < 1e-12);  // T1^2, T3^4, T4^5 as printed
    }
  }
}

TEST_CASE("scaling lengths scales the kinematics and the inertia", "[unit][model]") {
  const auto nominal = em::MakeExoChain<double>();
  const auto longer = em::ScaleChain(nominal, {1.1, 1.0});
  Vec5 q;
  q << 0.4, 0.4, -0.1, -0.1, 0.1;
  const auto a = em::ComputeKinematics(nominal, q);
  const auto b = em::ComputeKinematics(longer, q);
  CHECK((b.tool - 1.1 * a.tool).norm() < 1e-14);
  // Gravity torque scales with length (lever) at constant mass; M with length^2.
  const auto ta = em::EvaluateModel(nominal, q, Vec5(Vec5::Zero()));
  const auto tb = em::EvaluateModel(longer, q, Vec5(Vec5::Zero()));
  CHECK(RelativeError(tb.gravity, Vec5(1.1 * ta.gravity)) < 1e-13);
  CHECK(RelativeError(tb.mass, Mat5(1.21 * ta.mass)) < 1e-13);
}

TEST_CASE("the float model stays close to the double one", "[unit][model]") {
  const auto chain = em::MakeExoChain<double>();
  const auto chain_f = chain.Cast<float>();
  Vec5 q, qd;
  q << 0.4, 0.4, -0.1, -0.1, 0.1;
  qd << -0.4, 0.6, -1.5, -1.5, 1.0;
  const auto d = em::EvaluateModel(chain, q, qd);
  const auto f = em::EvaluateModel(chain_f, em::VectorN<float, 5>(q.cast<float>()),
                                   em::VectorN<float, 5>(qd.cast<float>()));
  CHECK(RelativeError(f.mass.cast<double>(), d.mass) < 1e-5);
  CHECK(RelativeError(f.gravity.cast<double>(), d.gravity) < 1e-5);
  CHECK(RelativeError(f.coriolis.cast<double>(), d.coriolis) < 1e-5);
  CHECK(RelativeError(f.jacobian.cast<double>(), d.jacobian) < 1e-5);
}

TEST_CASE("model evaluation allocates nothing", "[unit][model]") {
  const auto chain = em::MakeExoChain<double>();
  Vec5 q = Vec5::Constant(0.3), qd = Vec5::Constant(-0.2);
  exo::test::AllocationScope scope;
  double sum = 0;
  for (int k = 0; k < 100000; ++k) {
    q[k % 5] += 1e-4;
    const auto terms = em::EvaluateModel(chain, q, qd);
    sum += terms.mass(0, 0) + terms.gravity[1] + terms.coriolis[2] + terms.jacobian(0, 3);
  }
  CHECK(scope.Allocations() == 0);
  CHECK(std::isfinite(sum));
}

TEST_CASE("link contributions give M a + C v + G with a skew-symmetric M' - 2C", "[unit][model]") {
  const auto chain = em::MakeExoChain<double>();
  std::mt19937_64 random(9);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), rate(-3.0, 3.0);
  for (int s = 0; s < 300; ++s) {
    Vec5 q, qd, v, a, x;
    for (int i = 0; i < 5; ++i) {
      q[i] = angle(random);
      qd[i] = rate(random);
      v[i] = rate(random);
      a[i] = rate(random);
      x[i] = rate(random);
    }
    const auto kin = em::ComputeKinematics(chain, q);
    const auto terms = em::EvaluateModel(chain, q, qd);
    // Row sums: M a + C(q, q') v + G; with v = q' the Coriolis part is Newton-Euler's.
    const Vec5 full = em::LinkContributions(chain, kin, qd, v, a).rowwise().sum();
    const Vec5 same = em::LinkContributions(chain, kin, qd, qd, a).rowwise().sum();
    REQUIRE(RelativeError(same, Vec5(terms.mass * a + terms.coriolis + terms.gravity)) < 1e-12);
    // C as a matrix: columns from unit reference velocities, no gravity, no acceleration.
    Mat5 coriolis_matrix;
    for (int j = 0; j < 5; ++j) {
      coriolis_matrix.col(j) =
          em::LinkContributions(chain, kin, qd, Vec5(Vec5::Unit(j)), Vec5(Vec5::Zero()), false)
              .rowwise()
              .sum();
    }
    REQUIRE(RelativeError(Vec5(terms.mass * a + coriolis_matrix * v + terms.gravity), full) <
            1e-12);
    const double h = 1e-6;
    const Mat5 mass_rate = (em::EvaluateModel(chain, Vec5(q + h * qd), qd).mass -
                            em::EvaluateModel(chain, Vec5(q - h * qd), qd).mass) /
                           (2 * h);
    const double skew = x.dot((mass_rate - 2.0 * coriolis_matrix) * x);
    REQUIRE(std::fabs(skew) < 1e-6 * std::max(1.0, x.squaredNorm() * mass_rate.norm()));
    // Each column is one link's share: scaling a link's inertial parameters scales its column.
    auto heavier = chain;
    heavier.links[2].mass *= 2;
    heavier.links[2].inertia *= 2;
    const auto y = em::LinkContributions(chain, kin, qd, v, a);
    const auto y2 = em::LinkContributions(heavier, em::ComputeKinematics(heavier, q), qd, v, a);
    REQUIRE(RelativeError(Vec5(y2.col(2)), Vec5(2.0 * y.col(2))) < 1e-12);
  }
}
