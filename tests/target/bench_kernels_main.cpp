// SPDX-License-Identifier: MIT
// Emulated instruction cost of the control kernels on this core.
#include "exo/control/adaptive_gain.hpp"
#include "exo/control/gain_fis.hpp"
#include "exo/control/oustaloup.hpp"
#include "exo/model/dynamics.hpp"
#include "exo/model/exo_model.hpp"
#include "exo/target/bench.hpp"

namespace {

template <typename Scalar, int kSections>
void BenchOustaloup(const char* what, double per_tick) {
  exo::control::FractionalOperator<Scalar, kSections> op;
  if (op.Configure(exo::control::OustaloupSpec{-0.5, kSections, 1e-3, 1e3, 1e-3}) !=
      exo::control::OustaloupCheck::kOk) {
    exo::target::Print("bench: configuration refused\n");
    exo::target::Exit(1);
  }
  volatile Scalar sink = 0;
  Scalar input = Scalar(1);
  const double cost = exo::target::InstructionsPer(
      [&] {
        sink = op.Step(input);
        input = -input;
      },
      2000, per_tick);
  exo::target::PrintBench(what, cost, "instructions/sample");
}

template <typename Scalar>
void BenchFis(exo::control::TypeReducer reducer, const char* what, double per_tick) {
  exo::control::GainFis<Scalar> fis;
  std::array<Scalar, 5> lower{}, upper{};
  for (int i = 0; i < 5; ++i) {
    lower[i] = Scalar(1) + Scalar(i);
    upper[i] = lower[i] + Scalar(0.5);
  }
  if (fis.Configure(exo::control::MakeGainFisSets<Scalar>(Scalar(1)),
                    exo::control::MakeGainFisRules(), lower, upper, reducer) != exo::Status::kOk) {
    exo::target::Exit(1);
  }
  volatile Scalar sink = 0;
  Scalar e = Scalar(-2.5);
  const double cost = exo::target::InstructionsPer(
      [&] {
        sink = fis.Evaluate({e}).y;
        e = e > Scalar(2.5) ? Scalar(-2.5) : e + Scalar(0.01);
      },
      1000, per_tick);
  exo::target::PrintBench(what, cost, "instructions/evaluation");
}

template <typename Scalar>
void BenchGainAdaptation(const char* what, double per_tick) {
  exo::control::GainFis<Scalar> fis;
  std::array<Scalar, 5> c{};
  if (fis.Configure(exo::control::MakeGainFisSets<Scalar>(Scalar(1)),
                    exo::control::MakeGainFisRules(), c, c,
                    exo::control::TypeReducer::kPaper) != exo::Status::kOk) {
    exo::target::Exit(1);
  }
  exo::control::AdaptiveGain<Scalar, 5> k1, k2;
  exo::control::AdaptiveGainParams<Scalar> p;
  (void)k1.Configure(p, exo::control::TypeReducer::kPaper);
  p.surface_power = Scalar(1.5);
  (void)k2.Configure(p, exo::control::TypeReducer::kPaper);
  volatile Scalar sink = 0;
  Scalar e = Scalar(-2.5);
  const double cost = exo::target::InstructionsPer(
      [&] {
        std::array<Scalar, 5> lo, hi;
        fis.Fire({e}, &lo, &hi);
        sink = k1.Evaluate(lo, hi) + k2.Evaluate(lo, hi);
        k1.Adapt(e, Scalar(1e-3));
        k2.Adapt(e, Scalar(1e-3));
        e = e > Scalar(2.5) ? Scalar(-2.5) : e + Scalar(0.01);
      },
      1000, per_tick);
  exo::target::PrintBench(what, cost, "instructions/joint");
}

template <typename Scalar>
void BenchModel(const char* what, double per_tick) {
  const auto chain = exo::model::MakeExoChain<double>().Cast<Scalar>();
  exo::model::VectorN<Scalar, 5> q, qd;
  q << Scalar(0.4), Scalar(0.4), Scalar(-0.1), Scalar(-0.1), Scalar(0.1);
  qd << Scalar(-0.4), Scalar(0.6), Scalar(-1.5), Scalar(-1.5), Scalar(1);
  volatile Scalar sink = 0;
  const double cost = exo::target::InstructionsPer(
      [&] {
        const auto terms = exo::model::EvaluateModel(chain, q, qd);
        sink = terms.mass(1, 1) + terms.coriolis[2] + terms.gravity[3] + terms.jacobian(0, 0);
        q[0] += Scalar(1e-3);
      },
      200, per_tick);
  exo::target::PrintBench(what, cost, "instructions/evaluation");
}

}  // namespace

int main() {
  const double per_tick = exo::target::StartInstructionCounting();
  BenchOustaloup<float, 21>("oustaloup M=21 float", per_tick);
  BenchOustaloup<float, 10>("oustaloup M=10 float", per_tick);
  BenchOustaloup<double, 21>("oustaloup M=21 double", per_tick);
  BenchOustaloup<double, 10>("oustaloup M=10 double", per_tick);
  BenchFis<float>(exo::control::TypeReducer::kPaper, "it2 fis 5 rules paper float", per_tick);
  BenchFis<float>(exo::control::TypeReducer::kEiasc, "it2 fis 5 rules eiasc float", per_tick);
  BenchFis<float>(exo::control::TypeReducer::kEnhancedKarnikMendel, "it2 fis 5 rules ekm float",
                  per_tick);
  BenchFis<double>(exo::control::TypeReducer::kPaper, "it2 fis 5 rules paper double", per_tick);
  BenchGainAdaptation<float>("afitsmc gain adaptation (fire + K1 + K2) float", per_tick);
  BenchGainAdaptation<double>("afitsmc gain adaptation (fire + K1 + K2) double", per_tick);
  BenchModel<float>("model FK+J+M+Cqd+G float", per_tick);
  BenchModel<double>("model FK+J+M+Cqd+G double", per_tick);
  return 0;
}
