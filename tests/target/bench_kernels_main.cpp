// SPDX-License-Identifier: MIT
// Emulated instruction cost of the control kernels on this core.
#include "exo/control/oustaloup.hpp"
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

}  // namespace

int main() {
  const double per_tick = exo::target::StartInstructionCounting();
  BenchOustaloup<float, 21>("oustaloup M=21 float", per_tick);
  BenchOustaloup<float, 10>("oustaloup M=10 float", per_tick);
  BenchOustaloup<double, 21>("oustaloup M=21 double", per_tick);
  BenchOustaloup<double, 10>("oustaloup M=10 double", per_tick);
  return 0;
}
