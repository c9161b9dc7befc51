// SPDX-License-Identifier: MIT
// Our fixed-size model against KDL's solvers for the same quantities on the same states, side by
// side in one run (absolute times on a shared machine are noisy; the ratio is the figure).
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <random>
#include <vector>

#include "bench_util.hpp"
#include "exo/model/dynamics.hpp"
#include "exo/model/exo_model.hpp"
#include "kdl_chain.hpp"

namespace em = exo::model;

int main() {
  const auto chain = em::MakeExoChain<double>();
  const KDL::Chain kdl_chain = exo::test::ToKdlChain(chain);
  const KDL::Vector g(chain.gravity[0], chain.gravity[1], chain.gravity[2]);
  KDL::ChainFkSolverPos_recursive fk(kdl_chain);
  KDL::ChainJntToJacSolver jac(kdl_chain);
  KDL::ChainDynParam dyn(kdl_chain, g);
  KDL::ChainIdSolver_RNE id(kdl_chain, g);

  constexpr int kStates = 1000;
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> angle(-3.0, 3.0), rate(-3.0, 3.0);
  std::vector<em::VectorN<double, 5>> q(kStates), qd(kStates), qdd(kStates);
  std::vector<KDL::JntArray> kq(kStates, KDL::JntArray(5)), kqd(kStates, KDL::JntArray(5)),
      kqdd(kStates, KDL::JntArray(5));
  for (int s = 0; s < kStates; ++s) {
    for (int i = 0; i < 5; ++i) {
      kq[s](i) = q[s][i] = angle(random);
      kqd[s](i) = qd[s][i] = rate(random);
      kqdd[s](i) = qdd[s][i] = rate(random);
    }
  }

  volatile double sink = 0;
  int s = 0;
  const double ours = exo::bench::BestNanosecondsPerCall(
      [&] {
        const auto terms = em::EvaluateModel(chain, q[s], qd[s]);
        sink = terms.mass(1, 1) + terms.coriolis[2] + terms.gravity[3] + terms.jacobian(0, 0) +
               terms.tool[2];
        s = (s + 1) % kStates;
      },
      50000);
  KDL::Frame frame;
  KDL::Jacobian jacobian(5);
  KDL::JntSpaceInertiaMatrix mass(5);
  KDL::JntArray coriolis(5), gravity(5), torque(5);
  KDL::Wrenches wrenches(kdl_chain.getNrOfSegments(), KDL::Wrench::Zero());
  const double kdl = exo::bench::BestNanosecondsPerCall(
      [&] {
        fk.JntToCart(kq[s], frame);
        jac.JntToJac(kq[s], jacobian);
        dyn.JntToMass(kq[s], mass);
        dyn.JntToCoriolis(kq[s], kqd[s], coriolis);
        dyn.JntToGravity(kq[s], gravity);
        sink = mass(1, 1) + coriolis(2) + gravity(3) + jacobian(0, 0) + frame.p.z();
        s = (s + 1) % kStates;
      },
      50000);
  exo::bench::Report("model FK+J+M+Cqd+G ours host", ours, "ns");
  exo::bench::Report("model FK+J+M+Cqd+G kdl host", kdl, "ns");
  exo::bench::Report("model FK+J+M+Cqd+G kdl/ours", kdl / ours, "x");

  const double ours_id = exo::bench::BestNanosecondsPerCall(
      [&] {
        const auto kin = em::ComputeKinematics(chain, q[s]);
        sink = em::InverseDynamics(chain, kin, qd[s], qdd[s])[1];
        s = (s + 1) % kStates;
      },
      50000);
  const double kdl_id = exo::bench::BestNanosecondsPerCall(
      [&] {
        id.CartToJnt(kq[s], kqd[s], kqdd[s], wrenches, torque);
        sink = torque(1);
        s = (s + 1) % kStates;
      },
      50000);
  exo::bench::Report("model inverse dynamics ours host", ours_id, "ns");
  exo::bench::Report("model inverse dynamics kdl host", kdl_id, "ns");
  exo::bench::Report("model inverse dynamics kdl/ours", kdl_id / ours_id, "x");
  return 0;
}
