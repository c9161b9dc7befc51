// SPDX-License-Identifier: MIT
// Cost per fractional operator per sample on the host, float and double, M = 10 and 21.
#include <algorithm>
#include <cmath>

#include "bench_util.hpp"
#include "exo/control/oustaloup.hpp"
#include "oustaloup_alternatives.hpp"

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

// The word-length study of docs/fractional.md: max |y - y_double| over a 1000 s unit step at
// 1 kHz into D^-0.5 (M = 21), for each realisation.
void PrecisionStudy() {
  const exo::control::OustaloupSpec spec{-0.5, 21, 1e-3, 1e3, 1e-3};
  exo::control::FractionalOperator<double, 21> reference;
  exo::control::FractionalOperator<float, 21, true> compensated;
  exo::control::FractionalOperator<float, 21, false> residual;
  exo::control::FractionalOperator<double, 21, true> double_compensated;
  exo::test::DirectFormCascade<float> float_df1;
  exo::test::DirectFormCascade<double> double_df1;
  (void)reference.Configure(spec);
  (void)compensated.Configure(spec);
  (void)residual.Configure(spec);
  (void)double_compensated.Configure(spec);
  (void)float_df1.Configure(spec);
  (void)double_df1.Configure(spec);
  double e_comp = 0, e_res = 0, e_df1 = 0, e_ddf1 = 0, e_dcomp = 0, y = 0;
  for (int n = 1; n <= 1000000; ++n) {
    y = reference.Step(1.0);
    e_comp = std::max(e_comp, std::fabs(static_cast<double>(compensated.Step(1.0F)) - y));
    e_res = std::max(e_res, std::fabs(static_cast<double>(residual.Step(1.0F)) - y));
    e_df1 = std::max(e_df1, std::fabs(static_cast<double>(float_df1.Step(1.0F)) - y));
    e_ddf1 = std::max(e_ddf1, std::fabs(double_df1.Step(1.0) - y));
    e_dcomp = std::max(e_dcomp, std::fabs(double_compensated.Step(1.0) - y));
  }
  exo::bench::Report("oustaloup 1000 s step y(1000 s) double residual", y, "(output)");
  exo::bench::Report("oustaloup 1000 s step max error float residual + kahan", e_comp, "(output)");
  exo::bench::Report("oustaloup 1000 s step max error float residual", e_res, "(output)");
  exo::bench::Report("oustaloup 1000 s step max error float direct form", e_df1, "(output)");
  exo::bench::Report("oustaloup 1000 s step max error double direct form", e_ddf1, "(output)");
  exo::bench::Report("oustaloup 1000 s step max error double residual + kahan", e_dcomp,
                     "(output)");

  // M = 10 vs M = 21 against the exact t^0.5 / Gamma(1.5) at 1, 10, 100 s (discrete, 1 kHz).
  for (const int sections : {10, 21}) {
    exo::control::FractionalOperator<double, 21> op;
    (void)op.Configure(exo::control::OustaloupSpec{-0.5, sections, 1e-3, 1e3, 1e-3});
    for (int n = 1; n <= 100000; ++n) {
      const double out = op.Step(1.0);
      if (n == 1000 || n == 10000 || n == 100000) {
        const double t = n * 1e-3;
        const double exact = std::sqrt(t) / std::tgamma(1.5);
        char what[96];
        std::snprintf(what, sizeof what, "oustaloup M=%d step error vs t^0.5/Gamma(1.5) at %g s",
                      sections, t);
        exo::bench::Report(what, 100.0 * (out - exact) / exact, "%");
      }
    }
  }
}

}  // namespace

int main() {
  Bench<float, 21>("oustaloup M=21 float host");
  Bench<float, 10>("oustaloup M=10 float host");
  Bench<double, 21>("oustaloup M=21 double host");
  Bench<double, 10>("oustaloup M=10 double host");
  PrecisionStudy();
  return 0;
}
