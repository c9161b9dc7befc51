// SPDX-License-Identifier: MIT
// Emulated instruction cost of the control kernels on this core, in the board's scalar (float on
// Cortex-M4F, double on M7, Q11.20 on M3): one line per kernel, so that every change to a kernel
// shows in numbers beside the others (docs/performance.md has the table).
#include <cstdint>

#include "exo/boards/board_scalar.hpp"
#include "exo/control/adaptive_gain.hpp"
#include "exo/control/gain_fis.hpp"
#include "exo/control/oustaloup.hpp"
#include "exo/control/oustaloup_parallel.hpp"
#include "exo/model/dynamics.hpp"
#include "exo/model/exo_model.hpp"
#include "exo/model/force_weighting.hpp"
#include "exo/target/bench.hpp"

namespace {

using Scalar = exo::boards::BoardScalar;

// Keeps a result from being optimised away without converting it: a fixed-point value to float
// would be a software conversion on the Cortex-M3, as costly as the kernels it follows.
struct Sink {
  volatile float value = 0;
  volatile std::int32_t raw = 0;
  template <typename T>
  void operator=(T x) {
    if constexpr (exo::kIsFixedPoint<T>) {
      raw = x.raw();
    } else {
      value = static_cast<float>(x);
    }
  }
};

// D^-0.5 with M sections on [band_low, 1000] rad/s: the paper's band (1e-3) or the wearable
// law's (1).
template <int kSections, template <typename, int, bool> class Operator>
void BenchOustaloup(const char* what, double per_tick, double band_low_rad_s = 1e-3) {
  Operator<Scalar, kSections, std::is_same_v<Scalar, float>> op;
  if (op.Configure(exo::control::OustaloupSpec{-0.5, kSections, band_low_rad_s, 1e3, 1e-3}) !=
      exo::control::OustaloupCheck::kOk) {
    exo::target::Print("bench: configuration refused\n");
    exo::target::Exit(1);
  }
  Sink sink;
  Scalar input = Scalar(1);
  const double cost = exo::target::InstructionsPer(
      [&] {
        sink = op.Step(input);
        input = -input;
      },
      2000, per_tick);
  exo::target::PrintBench(what, cost, "instructions/sample");
}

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
  Sink sink;
  Scalar e = Scalar(-2.5);
  const double cost = exo::target::InstructionsPer(
      [&] {
        sink = fis.Evaluate({e}).y;
        e = e > Scalar(2.5) ? Scalar(-2.5) : e + Scalar(0.01);
      },
      1000, per_tick);
  exo::target::PrintBench(what, cost, "instructions/evaluation");
}

// The gain FIS of one joint: the firing alone, then firing, both reductions and both updates.
void BenchGainAdaptation(double per_tick) {
  exo::control::GainFis<Scalar> fis;
  std::array<Scalar, 5> c{};
  if (fis.Configure(exo::control::MakeGainFisSets<Scalar>(Scalar(1)),
                    exo::control::MakeGainFisRules(), c, c,
                    exo::control::TypeReducer::kPaper) != exo::Status::kOk) {
    exo::target::Exit(1);
  }
  Sink sink;
  Scalar e = Scalar(-2.5);
  const double firing = exo::target::InstructionsPer(
      [&] {
        std::array<Scalar, 5> lo, hi;
        fis.Fire({e}, &lo, &hi);
        sink = lo[2] + hi[3];
        e = e > Scalar(2.5) ? Scalar(-2.5) : e + Scalar(0.01);
      },
      1000, per_tick);
  exo::target::PrintBench("gain fis firing", firing, "instructions/joint");
  exo::control::GainFisFiring<Scalar> grid;
  if (grid.Configure(Scalar(1)) != exo::Status::kOk) {
    exo::target::Exit(1);
  }
  const double grid_firing = exo::target::InstructionsPer(
      [&] {
        std::array<Scalar, 5> lo, hi;
        grid.Fire(e, &lo, &hi);
        sink = lo[2] + hi[3];
        e = e > Scalar(2.5) ? Scalar(-2.5) : e + Scalar(0.01);
      },
      1000, per_tick);
  exo::target::PrintBench("gain fis grid firing", grid_firing, "instructions/joint");
  exo::control::AdaptiveGain<Scalar, 5> k1, k2;
  exo::control::AdaptiveGainParams<Scalar> p;
  (void)k1.Configure(p, exo::control::TypeReducer::kPaper);
  p.surface_power = Scalar(1.5);
  (void)k2.Configure(p, exo::control::TypeReducer::kPaper);
  const double adaptation = exo::target::InstructionsPer(
      [&] {
        std::array<Scalar, 5> lo, hi;
        grid.Fire(e, &lo, &hi);                               // as the controller fires
        const auto prepared = decltype(k1)::Prepare(lo, hi);  // once per joint, as the controller
        sink = k1.Evaluate(prepared) + k2.Evaluate(prepared);
        k1.Adapt(e, Scalar(1e-3));
        k2.Adapt(e, Scalar(1e-3));
        e = e > Scalar(2.5) ? Scalar(-2.5) : e + Scalar(0.01);
      },
      1000, per_tick);
  exo::target::PrintBench("afitsmc gain adaptation (fire + K1 + K2)", adaptation,
                          "instructions/joint");
}

void BenchModel(double per_tick) {
  const auto chain = exo::model::MakeExoChain<double>().Cast<Scalar>();
  exo::model::VectorN<Scalar, 5> q, qd;
  q << Scalar(0.4), Scalar(0.4), Scalar(-0.1), Scalar(-0.1), Scalar(0.1);
  qd << Scalar(-0.4), Scalar(0.6), Scalar(-1.5), Scalar(-1.5), Scalar(1);
  Sink sink;
  const auto structure = exo::model::FindChainStructure(chain);
  static exo::model::Kinematics<Scalar, 5> kin;
  const double general_kinematics = exo::target::InstructionsPer(
      [&] {
        exo::model::ComputeKinematics(chain, q, &kin);
        sink = kin.tool[0];
        q[0] += Scalar(1e-3);
      },
      200, per_tick);
  exo::target::PrintBench("model kinematics (general frames)", general_kinematics,
                          "instructions/evaluation");
  // The controller's: with the chain's quarter turns and axis-aligned offsets.
  const double kinematics = exo::target::InstructionsPer(
      [&] {
        exo::model::ComputeKinematics(chain, structure, q, &kin);
        sink = kin.tool[0];
        q[0] += Scalar(1e-3);
      },
      200, per_tick);
  exo::target::PrintBench("model kinematics", kinematics, "instructions/evaluation");
  const double jacobian = exo::target::InstructionsPer(
      [&] { sink = exo::model::ToolJacobian(kin)(0, 1); }, 200, per_tick);
  exo::target::PrintBench("model jacobian", jacobian, "instructions/evaluation");
  const double inertial = exo::target::InstructionsPer(
      [&] {
        const auto composites = exo::model::ComputeComposites(chain, kin);
        sink = exo::model::MassMatrix(kin, composites)(1, 2) +
               exo::model::Gravity(chain, kin, composites)[1];
      },
      200, per_tick);
  exo::target::PrintBench("model composites+M+G", inertial, "instructions/evaluation");
  const double coriolis = exo::target::InstructionsPer(
      [&] {
        sink = exo::model::CoriolisTimesVelocity(chain, kin, qd)[2];
        qd[1] += Scalar(1e-3);
      },
      200, per_tick);
  exo::target::PrintBench("model coriolis", coriolis, "instructions/evaluation");
  const double whole = exo::target::InstructionsPer(
      [&] {
        const auto terms = exo::model::EvaluateModel(chain, q, qd);
        sink = terms.mass(1, 1) + terms.coriolis[2] + terms.gravity[3] + terms.jacobian(0, 0);
        q[0] += Scalar(1e-3);
      },
      200, per_tick);
  exo::target::PrintBench("model FK+J+M+Cqd+G", whole, "instructions/evaluation");
  exo::model::VectorN<Scalar, 5> qdd;
  qdd << Scalar(0.5), Scalar(-1), Scalar(2), Scalar(-0.5), Scalar(3);
  const double newton_euler = exo::target::InstructionsPer(
      [&] {
        sink = exo::model::InverseDynamics(chain, kin, qd, qdd)[2];
        qd[1] += Scalar(1e-3);
      },
      200, per_tick);
  exo::target::PrintBench("model newton-euler M qdd+Cqd+G", newton_euler,
                          "instructions/evaluation");
  // What the controllers' feed-forward evaluates per tick (ModelFeedforward::Evaluate).
  const double controller_model = exo::target::InstructionsPer(
      [&] {
        exo::model::ComputeKinematics(chain, structure, q, &kin);
        sink = exo::model::ToolJacobian(kin)(0, 2) +
               exo::model::InverseDynamics(chain, kin, qd, qdd)[3];
        q[0] += Scalar(1e-3);
      },
      200, per_tick);
  exo::target::PrintBench("model FK+J+newton-euler", controller_model, "instructions/evaluation");
  // The wearable AFITSMC's weak-direction boost of the cuff force (mu = 0.2 m, lambda = 0.02 m).
  const auto weighting = exo::model::ForceWeighting<Scalar>::Make(0.2, 0.02);
  const exo::model::Jacobian<Scalar, 5> jacobian_at_s1 = exo::model::ToolJacobian(kin);
  exo::model::Vector3<Scalar> force(Scalar(0.1), Scalar(-0.2), Scalar(0.2));
  const double boost = exo::target::InstructionsPer(
      [&] {
        sink = exo::model::WeakDirectionBoost(jacobian_at_s1, force, weighting)[3];
        force[2] += Scalar(1e-3);
      },
      200, per_tick);
  exo::target::PrintBench("model force weighting boost", boost, "instructions/evaluation");
}

// The scalar functions the kernels lean on.
void BenchMath(double per_tick) {
  Sink sink;
  Scalar x = Scalar(0.3);
  const double sin_cos = exo::target::InstructionsPer(
      [&] {
        sink = exo::Sin(x) + exo::Cos(x);
        x = x + Scalar(0.001);
      },
      1000, per_tick);
  exo::target::PrintBench("math sin+cos", sin_cos, "instructions/call");
  const double sincos = exo::target::InstructionsPer(
      [&] {
        Scalar s, c;
        exo::SinCos(x, &s, &c);
        sink = s + c;
        x = x + Scalar(0.001);
      },
      1000, per_tick);
  exo::target::PrintBench("math sincos", sincos, "instructions/call");
  const double exp = exo::target::InstructionsPer(
      [&] {
        sink = exo::Exp(-x);
        x = x + Scalar(0.001);
      },
      1000, per_tick);
  exo::target::PrintBench("math exp", exp, "instructions/call");
  const double sqrt = exo::target::InstructionsPer(
      [&] {
        sink = exo::Sqrt(x);
        x = x + Scalar(0.001);
      },
      1000, per_tick);
  exo::target::PrintBench("math sqrt", sqrt, "instructions/call");
  Scalar y = Scalar(1.7);
  const double quotient = exo::target::InstructionsPer(
      [&] {
        sink = y / x;
        x = x + Scalar(0.001);
      },
      1000, per_tick);
  exo::target::PrintBench("math division", quotient, "instructions/call");
}

}  // namespace

int main() {
  const double per_tick = exo::target::StartInstructionCounting();
  BenchMath(per_tick);
  BenchOustaloup<21, exo::control::FractionalOperator>("oustaloup cascade M=21", per_tick);
  BenchOustaloup<10, exo::control::FractionalOperator>("oustaloup cascade M=10", per_tick);
  BenchOustaloup<21, exo::control::ParallelFractionalOperator>("oustaloup M=21", per_tick);
  BenchOustaloup<10, exo::control::ParallelFractionalOperator>("oustaloup M=10", per_tick);
  BenchOustaloup<21, exo::control::ParallelFractionalOperator>("oustaloup M=21 wearable band",
                                                               per_tick, 1.0);
  BenchFis(exo::control::TypeReducer::kPaper, "it2 fis 5 rules paper", per_tick);
  BenchFis(exo::control::TypeReducer::kEiasc, "it2 fis 5 rules eiasc", per_tick);
  BenchFis(exo::control::TypeReducer::kEnhancedKarnikMendel, "it2 fis 5 rules ekm", per_tick);
  BenchGainAdaptation(per_tick);
  BenchModel(per_tick);
  return 0;
}
