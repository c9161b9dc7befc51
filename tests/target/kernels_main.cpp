// SPDX-License-Identifier: MIT
// Control kernels on the target, against the same reference values as the host tests.
#include "exo/control/it2_type_reduction.hpp"
#include "exo/control/oustaloup.hpp"
#include "exo/model/dynamics.hpp"
#include "exo/model/exo_model.hpp"
#include "oustaloup_reference.hpp"
#include "target_check.hpp"

namespace {

using exo::control::FractionalOperator;
using exo::control::OustaloupCheck;
using exo::control::OustaloupSpec;

template <typename Scalar>
void CheckStepSamples(double order, const exo::test::StepSample* samples, double tolerance) {
  FractionalOperator<Scalar, 21> op;
  EXO_CHECK(op.Configure(OustaloupSpec{order, 21, 1e-3, 1e3, 1e-3}) == OustaloupCheck::kOk);
  int next = 0;
  for (int n = 1; n <= 1000 && next < 7; ++n) {
    const Scalar y = op.Step(Scalar(1));
    if (n == samples[next].n) {
      EXO_CHECK_NEAR(y, samples[next].y, tolerance);
      ++next;
    }
  }
  EXO_CHECK(next == 7);
}

void CheckRefusals() {
  FractionalOperator<float, 21> op;
  EXO_CHECK(op.Configure(OustaloupSpec{-0.5, 22, 1e-3, 1e3, 1e-3}) ==
            OustaloupCheck::kTooManySections);
  EXO_CHECK(op.Configure(OustaloupSpec{-0.5, 21, 1e-3, 4e3, 1e-3}) ==
            OustaloupCheck::kBandAboveNyquist);
  EXO_CHECK(op.Configure(OustaloupSpec{-0.5, 21, 1e-3, 1e3, 1e-3}) == OustaloupCheck::kOk);
  op.Step(1.0F);
  const float held = op.output();
  EXO_CHECK(op.Step(__builtin_nanf("")) == held);
  EXO_CHECK(op.refused_inputs() == 1U);
}

// TV-2 of it2_typereduction_ref.out: exact y_l = -17/40, y_r = 5/22.
template <typename Scalar>
void CheckFiveRuleCase(double tolerance) {
  using exo::control::TypeReducer;
  const Scalar yl[] = {Scalar(-1.0), Scalar(-0.55), Scalar(-0.1), Scalar(0.4), Scalar(0.9)};
  const Scalar yr[] = {Scalar(-0.8), Scalar(-0.35), Scalar(0.1), Scalar(0.6), Scalar(1.1)};
  const std::array<Scalar, 5> lower{Scalar(0.05), Scalar(0.2), Scalar(0.4), Scalar(0.1), Scalar(0)};
  const std::array<Scalar, 5> upper{Scalar(0.25), Scalar(0.55), Scalar(0.8), Scalar(0.35),
                                    Scalar(0.1)};
  exo::control::CentreOfSets<Scalar, 5> rules;
  EXO_CHECK(rules.Configure(yl, yr, 5) == exo::Status::kOk);
  for (const TypeReducer reducer :
       {TypeReducer::kKarnikMendel, TypeReducer::kEnhancedKarnikMendel, TypeReducer::kEiasc}) {
    const auto r = rules.Reduce(reducer, lower, upper);
    EXO_CHECK_NEAR(r.y_l, -17.0 / 40.0, tolerance);
    EXO_CHECK_NEAR(r.y_r, 5.0 / 22.0, tolerance);
  }
  EXO_CHECK_NEAR(rules.Reduce(TypeReducer::kNieTan, lower, upper).y, -0.1008928571,
                 tolerance + 1e-10);
  EXO_CHECK(
      rules.Reduce(TypeReducer::kPaper, std::array<Scalar, 5>{}, std::array<Scalar, 5>{}).fallback);
}

// Model properties that hold exactly: the hanging posture's closed-form cuff position, inverse
// dynamics = M q'' + C q' + G, M symmetric positive definite, length scaling.
template <typename Scalar>
void CheckModel(double tolerance) {
  namespace em = exo::model;
  const auto chain = em::MakeExoChain<double>().Cast<Scalar>();
  const em::ExoGeometry g;
  em::VectorN<Scalar, 5> q = em::VectorN<Scalar, 5>::Zero();
  auto kin = em::ComputeKinematics(chain, q);
  EXO_CHECK_NEAR(kin.tool[0], g.base_offset_m + g.scap_m, tolerance);
  EXO_CHECK_NEAR(kin.tool[1], 0.0, tolerance);
  // Hanging straight down: upper arm and forearm along -z0; the elbow offset runs along z4,
  // which at q = 0 points along +z0.
  EXO_CHECK_NEAR(kin.tool[2], -(g.link_m - g.elbow_offset_m + g.fullarm_m), tolerance);
  em::VectorN<Scalar, 5> qd, qdd;
  q << Scalar(0.4), Scalar(0.4), Scalar(-0.1), Scalar(-0.1), Scalar(0.1);
  qd << Scalar(-0.4), Scalar(0.6), Scalar(-1.5), Scalar(-1.5), Scalar(1);
  qdd << Scalar(1), Scalar(-2), Scalar(0.5), Scalar(3), Scalar(-1);
  kin = em::ComputeKinematics(chain, q);
  const auto terms = em::EvaluateModel(chain, q, qd);
  const em::VectorN<Scalar, 5> tau = em::InverseDynamics(chain, kin, qd, qdd);
  const em::VectorN<Scalar, 5> sum = terms.mass * qdd + terms.coriolis + terms.gravity;
  for (int i = 0; i < 5; ++i) {
    EXO_CHECK_NEAR(tau[i], sum[i], tolerance * 10);
    for (int j = 0; j < 5; ++j) {
      EXO_CHECK_NEAR(terms.mass(i, j), terms.mass(j, i), tolerance);
    }
  }
  EXO_CHECK(terms.mass.llt().info() == Eigen::Success);
  const auto longer = em::ScaleChain(chain, em::ChainScaling{1.1, 1.0});
  const auto scaled = em::ComputeKinematics(longer, q);
  for (int i = 0; i < 3; ++i) {
    EXO_CHECK_NEAR(scaled.tool[i], Scalar(1.1) * kin.tool[i], tolerance);
  }
}

}  // namespace

int main() {
  const auto* samples = exo::test::kOustaloupStepSamples;
  CheckStepSamples<double>(-0.5, samples, 1e-9);
  CheckStepSamples<double>(-0.8, samples + 7, 1e-9);
  // float: 24-bit mantissa on outputs of order 1 after 1000 compensated steps.
  CheckStepSamples<float>(-0.5, samples, 2e-6);
  CheckStepSamples<float>(-0.8, samples + 7, 2e-6);
  CheckRefusals();
  CheckFiveRuleCase<double>(1e-14);
  CheckFiveRuleCase<float>(1e-6);
  CheckModel<double>(1e-12);
  CheckModel<float>(2e-6);
  return exo::test::Finish("kernels");
}
