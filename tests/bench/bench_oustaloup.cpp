// SPDX-License-Identifier: MIT
// Cost per fractional operator per sample on the host, float and double, M = 10 and 21.
#include "bench_util.hpp"
#include "exo/control/oustaloup.hpp"

namespace {

template <typename Scalar, int kSections>
void Bench(const char* what) {
  exo::control::FractionalOperator<Scalar, kSections> op;
  if (op.Configure(exo::control::OustaloupSpec{-0.5, kSections, 1e-3, 1e3, 1e-3}) !=
      exo::control::OustaloupCheck::kOk) {
    std::fprintf(stderr, "configuration refused\n");
    std::exit(1);
  }
  volatile Scalar sink = 0;
  Scalar input = Scalar(1);
  const double ns = exo::bench::BestNanosecondsPerCall(
      [&] {
        sink = op.Step(input);
        input = -input;
      },
      200000);
  exo::bench::Report(what, ns, "ns/sample");
}

}  // namespace

int main() {
  Bench<float, 21>("oustaloup M=21 float host");
  Bench<float, 10>("oustaloup M=10 float host");
  Bench<double, 21>("oustaloup M=21 double host");
  Bench<double, 10>("oustaloup M=10 double host");
  return 0;
}
