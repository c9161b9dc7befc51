// SPDX-License-Identifier: MIT
// Control kernels on the target, against the same reference values as the host tests.
#include "exo/control/oustaloup.hpp"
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

}  // namespace

int main() {
  const auto* samples = exo::test::kOustaloupStepSamples;
  CheckStepSamples<double>(-0.5, samples, 1e-9);
  CheckStepSamples<double>(-0.8, samples + 7, 1e-9);
  // float: 24-bit mantissa on outputs of order 1 after 1000 compensated steps.
  CheckStepSamples<float>(-0.5, samples, 2e-6);
  CheckStepSamples<float>(-0.8, samples + 7, 2e-6);
  CheckRefusals();
  return exo::test::Finish("kernels");
}
