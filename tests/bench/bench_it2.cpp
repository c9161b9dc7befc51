// SPDX-License-Identifier: MIT
// IT2 FIS cost on the host, and how far the closed-form reducers land from the exact
// centre-of-sets interval on random rule bases (the figures of docs/fuzzy.md).
#include <algorithm>
#include <cmath>
#include <random>

#include "bench_util.hpp"
#include "exo/control/adaptive_gain.hpp"
#include "exo/control/gain_fis.hpp"

namespace {

using exo::control::TypeReducer;

template <typename Scalar>
void BenchFis(TypeReducer reducer, const char* what) {
  exo::control::GainFis<Scalar> fis;
  std::array<Scalar, 5> lower{}, upper{};
  for (int i = 0; i < 5; ++i) {
    lower[i] = Scalar(1) + Scalar(i);
    upper[i] = lower[i] + Scalar(0.5);
  }
  if (fis.Configure(exo::control::MakeGainFisSets<Scalar>(Scalar(1)),
                    exo::control::MakeGainFisRules(), lower, upper, reducer) != exo::Status::kOk) {
    std::exit(1);
  }
  volatile Scalar sink = 0;
  Scalar e = Scalar(-2.5);
  const double ns = exo::bench::BestNanosecondsPerCall(
      [&] {
        sink = fis.Evaluate({e}).y;
        e = e > Scalar(2.5) ? Scalar(-2.5) : e + Scalar(0.01);
      },
      200000);
  exo::bench::Report(what, ns, "ns/evaluation");
}

// As the controller runs it: the grid firing, prepared once for both gains.
void BenchGainAdaptation() {
  exo::control::GainFisFiring<double> firing;
  if (firing.Configure(1.0) != exo::Status::kOk) {
    std::exit(1);
  }
  exo::control::AdaptiveGain<double, 5> k1, k2;
  exo::control::AdaptiveGainParams<double> p;
  (void)k1.Configure(p, TypeReducer::kPaper);
  p.surface_power = 1.5;
  (void)k2.Configure(p, TypeReducer::kPaper);
  volatile double sink = 0;
  double e = -2.5;
  const double ns = exo::bench::BestNanosecondsPerCall(
      [&] {
        std::array<double, 5> lo, hi;
        firing.Fire(e, &lo, &hi);
        const auto prepared = decltype(k1)::Prepare(lo, hi);
        sink = k1.Evaluate(prepared) + k2.Evaluate(prepared);
        k1.Adapt(e, 1e-3);
        k2.Adapt(e, 1e-3);
        e = e > 2.5 ? -2.5 : e + 0.01;
      },
      100000);
  exo::bench::Report("afitsmc gain adaptation (fire + K1 + K2) per joint double host", ns,
                     "ns/joint");
}

// Closed forms vs the exact interval on random 5-rule bases.
void ReducerDifferences() {
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> centre(-1.0, 1.0), unit(0.0, 1.0);
  constexpr int kTrials = 20000;
  const TypeReducer closed[] = {TypeReducer::kPaper, TypeReducer::kNieTan,
                                TypeReducer::kBegianMelekMendel, TypeReducer::kWuMendel};
  double sum[4] = {}, worst[4] = {}, paper_yl = 0, paper_yr = 0, outside = 0;
  for (int t = 0; t < kTrials; ++t) {
    double yl[5], yr[5];
    exo::control::CentreOfSets<double, 5>::Firing lo{}, hi{};
    for (int i = 0; i < 5; ++i) {
      yl[i] = centre(random);
      yr[i] = yl[i] + 0.5 * unit(random);
      hi[i] = unit(random);
      lo[i] = hi[i] * unit(random);
    }
    exo::control::CentreOfSets<double, 5> cos;
    (void)cos.Configure(yl, yr, 5);
    const auto exact = cos.Reduce(TypeReducer::kEiasc, lo, hi);
    for (int m = 0; m < 4; ++m) {
      const double d = std::fabs(cos.Reduce(closed[m], lo, hi).y - exact.y);
      sum[m] += d;
      worst[m] = std::max(worst[m], d);
    }
    const auto paper = cos.Reduce(TypeReducer::kPaper, lo, hi);
    paper_yl += std::fabs(paper.y_l - exact.y_l);
    paper_yr += std::fabs(paper.y_r - exact.y_r);
    outside += (paper.y_l < exact.y_l - 1e-12 || paper.y_r > exact.y_r + 1e-12) ? 1 : 0;
  }
  const char* names[] = {"paper", "nt", "bmm", "wm"};
  for (int m = 0; m < 4; ++m) {
    char what[96];
    std::snprintf(what, sizeof what, "it2 %s vs exact y mean |dy| (20000 random 5-rule bases)",
                  names[m]);
    exo::bench::Report(what, sum[m] / kTrials, "(dimensionless)");
    std::snprintf(what, sizeof what, "it2 %s vs exact y max |dy|", names[m]);
    exo::bench::Report(what, worst[m], "(dimensionless)");
  }
  exo::bench::Report("it2 paper Y_L vs exact y_l mean |d|", paper_yl / kTrials, "(dimensionless)");
  exo::bench::Report("it2 paper Y_U vs exact y_r mean |d|", paper_yr / kTrials, "(dimensionless)");
  exo::bench::Report("it2 paper outside the exact interval", 100.0 * outside / kTrials, "%");
}

}  // namespace

int main() {
  BenchFis<double>(TypeReducer::kPaper, "it2 fis 5 rules paper double host");
  BenchFis<double>(TypeReducer::kEiasc, "it2 fis 5 rules eiasc double host");
  BenchFis<double>(TypeReducer::kEnhancedKarnikMendel, "it2 fis 5 rules ekm double host");
  BenchFis<double>(TypeReducer::kKarnikMendel, "it2 fis 5 rules km double host");
  BenchFis<float>(TypeReducer::kPaper, "it2 fis 5 rules paper float host");
  BenchGainAdaptation();
  ReducerDifferences();
  return 0;
}
