// SPDX-License-Identifier: MIT
// IT2 fuzzy inference: membership functions, the type reducers against the published test
// vectors and an exhaustive switch-point oracle, the paper's closed form against hand-computed
// cases, edge inputs, and the adaptive gains of eqs. (60)-(72).
#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include "alloc_counter.hpp"
#include "exo/control/adaptive_gain.hpp"
#include "exo/control/gain_fis.hpp"
#include "exo/control/it2_fis.hpp"
#include "exo/control/it2_membership.hpp"
#include "exo/control/it2_type_reduction.hpp"
#include "exo/core/fixed.hpp"
#include "reference_data.hpp"

using Catch::Matchers::WithinAbs;
using exo::Status;
using exo::control::AdaptiveGain;
using exo::control::AdaptiveGainParams;
using exo::control::CentreOfSets;
using exo::control::It2Membership;
using exo::control::TypeReducer;

namespace {

constexpr int kCapacity = 128;
using Cos = CentreOfSets<double, kCapacity>;
using Firing = Cos::Firing;

constexpr TypeReducer kExact[] = {TypeReducer::kKarnikMendel, TypeReducer::kEnhancedKarnikMendel,
                                  TypeReducer::kEiasc};

Firing ToFiring(const std::vector<double>& values) {
  Firing f{};
  std::copy(values.begin(), values.end(), f.begin());
  return f;
}

// The definition of the interval weighted average: every switch point, by brute force.
struct Interval {
  double y_l, y_r;
};
Interval ExhaustiveOracle(const std::vector<double>& yl, const std::vector<double>& yr,
                          const std::vector<double>& lower, const std::vector<double>& upper) {
  const std::size_t n = yl.size();
  auto sorted = [n](const std::vector<double>& key) {
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return key[a] < key[b]; });
    return order;
  };
  const auto order_l = sorted(yl);
  const auto order_r = sorted(yr);
  Interval out{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (std::size_t k = 0; k <= n; ++k) {
    double num = 0, den = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double w = i < k ? upper[order_l[i]] : lower[order_l[i]];
      num += yl[order_l[i]] * w;
      den += w;
    }
    if (den > 0) out.y_l = std::min(out.y_l, num / den);
    num = den = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double w = i < k ? lower[order_r[i]] : upper[order_r[i]];
      num += yr[order_r[i]] * w;
      den += w;
    }
    if (den > 0) out.y_r = std::max(out.y_r, num / den);
  }
  return out;
}

}  // namespace

TEST_CASE("IT2 membership functions give ordered intervals with the right values", "[unit][it2]") {
  const auto mean = It2Membership<double>::GaussianUncertainMean(4.0, 6.0, 1.0);
  REQUIRE(mean.Valid());
  auto g = mean.Evaluate(5.0);  // inside [m1, m2]: UMF 1, LMF the farther Gaussian
  CHECK(g.upper == 1.0);
  CHECK_THAT(g.lower, WithinAbs(std::exp(-0.5), 1e-15));
  g = mean.Evaluate(2.0);
  CHECK_THAT(g.upper, WithinAbs(std::exp(-0.5 * 4.0), 1e-15));
  CHECK_THAT(g.lower, WithinAbs(std::exp(-0.5 * 16.0), 1e-15));

  const auto width = It2Membership<double>::GaussianUncertainWidth(0.0, 1.0, 2.0);
  REQUIRE(width.Valid());
  g = width.Evaluate(2.0);
  CHECK_THAT(g.upper, WithinAbs(std::exp(-0.5), 1e-15));
  CHECK_THAT(g.lower, WithinAbs(std::exp(-2.0), 1e-15));

  const auto triangle = It2Membership<double>::Triangular(0, 2, 4, 1, 2, 3, 0.5);
  REQUIRE(triangle.Valid());
  g = triangle.Evaluate(1.5);
  CHECK_THAT(g.upper, WithinAbs(0.75, 1e-15));
  CHECK_THAT(g.lower, WithinAbs(0.25, 1e-15));
  g = triangle.Evaluate(0.5);
  CHECK_THAT(g.upper, WithinAbs(0.25, 1e-15));
  CHECK(g.lower == 0.0);

  const auto trapezoid = It2Membership<double>::Trapezoidal(0, 1, 3, 4, 0.5, 1.5, 2.5, 3.5, 0.8);
  REQUIRE(trapezoid.Valid());
  g = trapezoid.Evaluate(2.0);
  CHECK(g.upper == 1.0);
  CHECK_THAT(g.lower, WithinAbs(0.8, 1e-15));
  g = trapezoid.Evaluate(3.25);
  CHECK_THAT(g.upper, WithinAbs(0.75, 1e-15));
  CHECK_THAT(g.lower, WithinAbs(0.2, 1e-15));

  // Invalid shapes are refused at configuration.
  CHECK_FALSE(It2Membership<double>::GaussianUncertainMean(6, 4, 1).Valid());
  // Built without the factory, a Gaussian lacks its derived 1/sigma and would grade 1 everywhere.
  const It2Membership<double> bare{exo::control::MembershipKind::kGaussianUncertainMean,
                                   {4.0, 6.0, 1.0}};
  CHECK_FALSE(bare.Valid());
  CHECK_FALSE(It2Membership<double>::GaussianUncertainWidth(0, 2, 1).Valid());
  CHECK_FALSE(It2Membership<double>::Triangular(0, 2, 4, -1, 2, 3, 0.5).Valid());
  CHECK_FALSE(It2Membership<double>::Triangular(0, 2, 4, 1, 2, 3, 1.5).Valid());

  // Every function, every input, including the hostile ones: 0 <= lower <= upper <= 1.
  const double inputs[] = {-1e300,
                           -5,
                           0,
                           1.5,
                           2,
                           3.999,
                           5,
                           1e300,
                           std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::infinity()};
  for (const auto& f : {mean, width, triangle, trapezoid}) {
    for (const double x : inputs) {
      const auto grade = f.Evaluate(x);
      CHECK(grade.lower >= 0.0);
      CHECK(grade.lower <= grade.upper);
      CHECK(grade.upper <= 1.0);
    }
  }
}

TEST_CASE("TV-1: Mendel Example 9-4 centroids by KM, EKM and EIASC", "[unit][it2]") {
  std::vector<double> x;
  for (int i = 0; i <= 100; ++i) {
    x.push_back(0.1 * i);
  }
  for (const auto& row : exo::test::LoadMendelCentroids()) {
    const auto set = It2Membership<double>::GaussianUncertainMean(row.m1, row.m2, 1.0);
    Firing lower{}, upper{};
    for (std::size_t i = 0; i < x.size(); ++i) {
      const auto g = set.Evaluate(x[i]);
      lower[i] = g.lower;
      upper[i] = g.upper;
    }
    Cos cos;
    REQUIRE(cos.Configure(x.data(), x.data(), static_cast<int>(x.size())) == Status::kOk);
    for (const auto reducer : kExact) {
      INFO("[" << row.m1 << ", " << row.m2 << "] " << exo::control::TypeReducerName(reducer));
      const auto r = cos.Reduce(reducer, lower, upper);
      // Published with 5 decimals.
      CHECK_THAT(r.y_l, WithinAbs(row.c_l, 6e-6));
      CHECK_THAT(r.y_r, WithinAbs(row.c_r, 6e-6));
      CHECK_FALSE(r.fallback);
    }
  }
}

TEST_CASE("TV-2: five-rule centre of sets, exact rationals and closed forms", "[unit][it2]") {
  const auto tv = exo::test::LoadFiveRuleCase();
  Cos cos;
  REQUIRE(cos.Configure(tv.yl.data(), tv.yr.data(), 5) == Status::kOk);
  const Firing lower = ToFiring(tv.lower), upper = ToFiring(tv.upper);
  for (const auto reducer : kExact) {
    INFO(exo::control::TypeReducerName(reducer));
    const auto r = cos.Reduce(reducer, lower, upper);
    CHECK_THAT(r.y_l, WithinAbs(-17.0 / 40.0, 1e-14));
    CHECK_THAT(r.y_r, WithinAbs(5.0 / 22.0, 1e-14));
    CHECK_THAT(r.y, WithinAbs(tv.exact_y, 1e-10));
    // The weights reproduce the end points.
    double yl = 0, yr = 0, sum_l = 0, sum_u = 0;
    for (int i = 0; i < 5; ++i) {
      yl += r.zeta_l[i] * tv.yl[i];
      yr += r.zeta_u[i] * tv.yr[i];
      sum_l += r.zeta_l[i];
      sum_u += r.zeta_u[i];
    }
    CHECK_THAT(yl, WithinAbs(r.y_l, 1e-14));
    CHECK_THAT(yr, WithinAbs(r.y_r, 1e-14));
    CHECK_THAT(sum_l, WithinAbs(1.0, 1e-14));
    CHECK_THAT(sum_u, WithinAbs(1.0, 1e-14));
  }
  CHECK_THAT(cos.Reduce(TypeReducer::kNieTan, lower, upper).y, WithinAbs(tv.nie_tan, 1e-10));
  CHECK_THAT(cos.Reduce(TypeReducer::kBegianMelekMendel, lower, upper).y, WithinAbs(tv.bmm, 1e-10));
  const auto wm = cos.Reduce(TypeReducer::kWuMendel, lower, upper);
  CHECK_THAT(wm.y_l_min, WithinAbs(tv.wm_yl_min, 1e-6));
  CHECK_THAT(wm.y_l_max, WithinAbs(tv.wm_yl_max, 1e-6));
  CHECK_THAT(wm.y_r_min, WithinAbs(tv.wm_yr_min, 1e-6));
  CHECK_THAT(wm.y_r_max, WithinAbs(tv.wm_yr_max, 1e-6));
  CHECK_THAT(wm.y, WithinAbs(tv.wm_y, 1e-10));
  // The bounds contain the exact end points.
  CHECK(wm.y_l_min <= -17.0 / 40.0);
  CHECK(wm.y_l_max >= -17.0 / 40.0);
  CHECK(wm.y_r_min <= 5.0 / 22.0);
  CHECK(wm.y_r_max >= 5.0 / 22.0);
}

TEST_CASE("KM, EKM and EIASC agree with the exhaustive oracle on 10000 random rule bases",
          "[unit][it2]") {
  std::mt19937_64 random(20261212);
  std::uniform_real_distribution<double> centre(-2.0, 2.0), unit(0.0, 1.0);
  std::uniform_int_distribution<int> size(1, 12), pattern(0, 9);
  int fallbacks = 0;
  for (int trial = 0; trial < 10000; ++trial) {
    const int n = size(random);
    std::vector<double> yl(n), yr(n), lower(n), upper(n);
    const int kind = pattern(random);
    for (int i = 0; i < n; ++i) {
      const double a = centre(random);
      const double b = kind == 1 ? a : a + unit(random);  // kind 1: point consequents
      yl[i] = kind == 2 ? 0.5 : a;                        // kind 2: equal left ends
      yr[i] = kind == 2 ? 0.5 + std::fabs(b - a) : b;
      double hi = unit(random);
      double lo = hi * unit(random);
      if (kind == 3 && unit(random) < 0.5) hi = lo = 0.0;  // rules that do not fire
      if (kind == 4) lo = 0.0;                             // no lower firing at all
      if (kind == 5) lo = hi;                              // type-1 firing
      upper[i] = hi;
      lower[i] = lo;
    }
    if (std::accumulate(upper.begin(), upper.end(), 0.0) == 0.0) {
      ++fallbacks;
      continue;  // nothing fires: the oracle is undefined (fallback tested below)
    }
    const Interval oracle = ExhaustiveOracle(yl, yr, lower, upper);
    Cos cos;
    REQUIRE(cos.Configure(yl.data(), yr.data(), n) == Status::kOk);
    for (const auto reducer : kExact) {
      const auto r = cos.Reduce(reducer, ToFiring(lower), ToFiring(upper));
      INFO("trial " << trial << " n " << n << " kind " << kind << " "
                    << exo::control::TypeReducerName(reducer));
      REQUIRE_THAT(r.y_l, WithinAbs(oracle.y_l, 1e-12));
      REQUIRE_THAT(r.y_r, WithinAbs(oracle.y_r, 1e-12));
    }
  }
  CHECK(fallbacks < 100);
}

TEST_CASE("the paper's closed form against a hand-computed case", "[unit][it2][paper]") {
  // yl = [-1, 1], yr = [-0.5, 2], lower = [0.2, 0.4], upper = [0.6, 0.8].
  //  Y_U: upper-weighted mean of yr = 1.3/1.4; rule 1 below it (weight 2*lower = 0.4), rule 2
  //       above (2*upper = 1.6): Y_U = (0.4*-0.5 + 1.6*2)/2 = 1.5.
  //  Y_L: lower-weighted mean of yl = 0.2/0.6; rule 1 below (0.4), rule 2 above (1.6):
  //       Y_L = (0.4*-1 + 1.6*1)/2 = 0.6.  Exact COS: [y_l, y_r] = [-0.2, 1.5].
  const double yl[] = {-1.0, 1.0}, yr[] = {-0.5, 2.0};
  const Firing lower = ToFiring({0.2, 0.4}), upper = ToFiring({0.6, 0.8});
  Cos cos;
  REQUIRE(cos.Configure(yl, yr, 2) == Status::kOk);
  const auto paper = cos.Reduce(TypeReducer::kPaper, lower, upper);
  CHECK_THAT(paper.y_r, WithinAbs(1.5, 1e-15));
  CHECK_THAT(paper.y_l, WithinAbs(0.6, 1e-15));
  CHECK_THAT(paper.y, WithinAbs(1.05, 1e-15));
  CHECK_THAT(paper.zeta_u[0], WithinAbs(0.2, 1e-15));
  CHECK_THAT(paper.zeta_l[1], WithinAbs(0.8, 1e-15));
  const auto exact = cos.Reduce(TypeReducer::kEiasc, lower, upper);
  CHECK_THAT(exact.y_l, WithinAbs(-0.2, 1e-15));
  CHECK_THAT(exact.y_r, WithinAbs(1.5, 1e-15));

  // Eqs. (58)-(59) with omega = [2, 1]: weights [2*0.8 - 0.4, 1.2 + 0.4] on both outputs.
  const double omega[] = {2.0, 1.0};
  REQUIRE(cos.Configure(yl, yr, 2, omega) == Status::kOk);
  const auto weighted = cos.Reduce(TypeReducer::kPaperWeighted, lower, upper);
  CHECK_THAT(weighted.y_r, WithinAbs(2.6 / 2.8, 1e-15));
  CHECK_THAT(weighted.y_l, WithinAbs(0.4 / 2.8, 1e-15));
  // Unweighted paper form ignores omega.
  CHECK_THAT(cos.Reduce(TypeReducer::kPaper, lower, upper).y, WithinAbs(1.05, 1e-15));

  // Nie-Tan: centres [-0.75, 1.5], weights [0.8, 1.2] -> 1.2/2.0.  BMM: 0.5*0.75 + 0.5*0.75/1.4.
  CHECK_THAT(cos.Reduce(TypeReducer::kNieTan, lower, upper).y, WithinAbs(0.6, 1e-15));
  CHECK_THAT(cos.Reduce(TypeReducer::kBegianMelekMendel, lower, upper).y,
             WithinAbs(0.5 * 0.75 + 0.5 * 0.75 / 1.4, 1e-15));
}

TEST_CASE("edge inputs never give NaN: no firing, equal centres, hostile firing", "[unit][it2]") {
  const TypeReducer all[] = {TypeReducer::kPaper,
                             TypeReducer::kPaperWeighted,
                             TypeReducer::kKarnikMendel,
                             TypeReducer::kEnhancedKarnikMendel,
                             TypeReducer::kEiasc,
                             TypeReducer::kNieTan,
                             TypeReducer::kBegianMelekMendel,
                             TypeReducer::kWuMendel};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const double yl[] = {-1.0, 0.0, 2.0}, yr[] = {-0.5, 0.5, 3.0};
  const double same[] = {3.0, 3.0, 3.0};
  Cos spread, equal;
  REQUIRE(spread.Configure(yl, yr, 3) == Status::kOk);
  REQUIRE(equal.Configure(same, same, 3) == Status::kOk);
  const Firing zero{};
  const Firing only_upper = ToFiring({0.0, 0.3, 0.0});
  const Firing hostile_lower = ToFiring({nan, -1.0, 5.0});  // 5 > upper: clipped to upper
  const Firing hostile_upper = ToFiring({inf, 0.4, 0.2});   // inf: treated as not firing
  for (const auto reducer : all) {
    INFO(exo::control::TypeReducerName(reducer));
    const auto none = spread.Reduce(reducer, zero, zero);
    CHECK(none.fallback);
    CHECK_THAT(none.y, WithinAbs((-0.75 + 0.25 + 2.5) / 3.0, 1e-15));  // mean of the midpoints
    for (const auto& r : {spread.Reduce(reducer, zero, only_upper),
                          spread.Reduce(reducer, hostile_lower, hostile_upper)}) {
      CHECK(std::isfinite(r.y));
      CHECK(std::isfinite(r.y_l));
      CHECK(std::isfinite(r.y_r));
      CHECK(r.y >= -1.0);
      CHECK(r.y <= 3.0);
    }
    // Only rule 2 fires: every reducer returns its consequent.
    const auto single = spread.Reduce(reducer, zero, only_upper);
    if (reducer != TypeReducer::kNieTan && reducer != TypeReducer::kBegianMelekMendel) {
      CHECK_THAT(single.y_l, WithinAbs(0.0, 1e-15));
      CHECK_THAT(single.y_r, WithinAbs(0.5, 1e-15));
    }
    CHECK_THAT(equal.Reduce(reducer, ToFiring({0.1, 0.5, 0.2}), ToFiring({0.4, 0.9, 0.3})).y,
               WithinAbs(3.0, 1e-14));
  }
  // Configuration refuses inverted or non-finite consequents and oversize rule bases.
  CHECK(spread.Configure(yr, yl, 3) == Status::kInvalidArgument);
  const double bad[] = {0.0, nan, 1.0};
  CHECK(spread.Configure(bad, bad, 3) == Status::kInvalidArgument);
  CHECK(spread.Configure(yl, yr, 0) == Status::kCapacityExceeded);
  CHECK(spread.Configure(yl, yr, kCapacity + 1) == Status::kCapacityExceeded);
}

// An error far outside the sets fires them by denormal grades; 1/den of their sum overflows, so a
// normalisation by reciprocal alone gave inf * 0 = NaN weights (found by the fault matrix's
// 200 N shove). Both paper paths must stay finite and normalised there.
TEST_CASE("the paper's reduction and the adaptive gain stay finite on denormal firing",
          "[unit][it2][adaptive]") {
  const double tiny = 1e-310;  // a denormal double, as exp(-713) is
  const Firing lower = ToFiring({0.0, tiny, 0.0}), upper = ToFiring({tiny, 3 * tiny, tiny});
  const double yl[] = {1.0, 2.0, 3.0}, yr[] = {1.5, 2.5, 3.5};
  Cos rules;
  REQUIRE(rules.Configure(yl, yr, 3) == Status::kOk);
  const auto r = rules.Reduce(TypeReducer::kPaper, lower, upper);
  CHECK(std::isfinite(r.y_l));
  CHECK(std::isfinite(r.y_r));
  CHECK(r.y_l >= 1.0);
  CHECK(r.y_r <= 3.5);
  AdaptiveGain<double, 5> gain;
  REQUIRE(gain.Configure(AdaptiveGainParams<double>{}, TypeReducer::kPaper) == Status::kOk);
  const AdaptiveGain<double, 5>::Firing lo{0.0, tiny, 0.0, 0.0, 0.0};
  const AdaptiveGain<double, 5>::Firing hi{tiny, 3 * tiny, tiny, 0.0, 0.0};
  CHECK(std::isfinite(gain.Evaluate(lo, hi)));
  double sum_u = 0, sum_l = 0;
  for (int i = 0; i < 5; ++i) {
    REQUIRE(std::isfinite(gain.last_reduction().zeta_u[i]));
    REQUIRE(std::isfinite(gain.last_reduction().zeta_l[i]));
    sum_u += gain.last_reduction().zeta_u[i];
    sum_l += gain.last_reduction().zeta_l[i];
  }
  CHECK_THAT(sum_u, WithinAbs(1.0, 1e-12));
  CHECK_THAT(sum_l, WithinAbs(1.0, 1e-12));
  gain.Adapt(0.5, 1e-3);
  CHECK(std::isfinite(gain.Evaluate(lo, hi)));
}

TEST_CASE("an FIS fires on huge inputs without NaN", "[unit][it2]") {
  using Fis = exo::control::It2Fis<double, 1, 3, 3>;
  Fis::Sets sets{{{It2Membership<double>::GaussianUncertainMean(-1.1, -0.9, 0.5),
                   It2Membership<double>::GaussianUncertainMean(-0.1, 0.1, 0.5),
                   It2Membership<double>::GaussianUncertainMean(0.9, 1.1, 0.5)}}};
  Fis::Antecedents rules{{{0}, {1}, {2}}};
  Fis fis;
  REQUIRE(fis.Configure(sets, rules, {1.0, 2.0, 3.0}, {1.5, 2.5, 3.5}, TypeReducer::kEiasc) ==
          Status::kOk);
  for (const double x : {-1e300, -1.0, 0.0, 0.5, 1e300}) {
    const auto r = fis.Evaluate({x});
    CHECK(std::isfinite(r.y));
    CHECK(r.y >= 1.0);
    CHECK(r.y <= 3.5);
  }
  CHECK(fis.Evaluate({1e300}).fallback);  // no set covers it
  CHECK(fis.Evaluate({0.0}).y == Approx(2.25).margin(0.05));
  Fis::Antecedents bad{{{0}, {3}, {2}}};
  CHECK(fis.Configure(sets, bad, {1, 2, 3}, {1, 2, 3}, TypeReducer::kEiasc) == Status::kOutOfRange);
}

TEST_CASE("adaptive gains: a non-finite s leaves the centres untouched, checked or not",
          "[unit][it2][adaptive]") {
  // Adapt() and AdaptFinite() (the law's, which checks only the period) refuse a NaN or an
  // infinite s, and an s whose power overflows float; with a leak, a step that was taken would
  // move every centre, so an untouched centre means a refused step.
  // rate, p, K_min, K_max, K(0), dead zone, leak [1/s]: K2's law of the wearable AFITSMC.
  const AdaptiveGainParams<float> params{5.0F, 1.5F, 0.5F, 20.0F, 0.5F, 0.0F, 0.2F};
  AdaptiveGain<float, 5> gain;
  REQUIRE(gain.Configure(params, TypeReducer::kPaper) == Status::kOk);
  using GainFiring = AdaptiveGain<float, 5>::Firing;
  const GainFiring lower{0.0F, 0.1F, 0.6F, 0.1F, 0.0F};
  const GainFiring upper{0.1F, 0.4F, 0.9F, 0.4F, 0.1F};
  (void)gain.Evaluate(lower, upper);
  gain.Adapt(2.0F, 1e-3F);  // centres off rest, so that the leak would move them
  const auto upper_before = gain.upper_centres();
  const auto lower_before = gain.lower_centres();
  const float inf = std::numeric_limits<float>::infinity();
  for (const float s : {std::numeric_limits<float>::quiet_NaN(), inf, -inf, 3e38F}) {
    INFO("s " << s);
    (void)gain.Evaluate(lower, upper);
    gain.Adapt(s, 1e-3F);
    gain.AdaptFinite(s, 1e-3F);
    CHECK(gain.upper_centres() == upper_before);
    CHECK(gain.lower_centres() == lower_before);
  }
  gain.AdaptFinite(0.0F, 1e-3F);  // a finite s within the dead zone: the leak moves them
  CHECK_FALSE(gain.upper_centres() == upper_before);
}

TEST_CASE("adaptive gains grow with |s| and stay inside their bounds", "[unit][it2][adaptive]") {
  AdaptiveGain<double, 5> gain;
  AdaptiveGainParams<double> params;
  params.rate = 50.0;
  params.surface_power = 1.5;
  params.gain_min = 1.0;
  params.gain_max = 12.0;
  params.initial_gain = 5.0;
  REQUIRE(gain.Configure(params, TypeReducer::kPaper) == Status::kOk);
  using Gain5 = AdaptiveGain<double, 5>::Firing;
  const Gain5 lower{0.0, 0.1, 0.6, 0.1, 0.0};
  const Gain5 upper{0.1, 0.4, 0.9, 0.4, 0.1};
  CHECK_THAT(gain.Evaluate(lower, upper), WithinAbs(5.0, 1e-12));
  // s = 0: no drive.
  gain.Adapt(0.0, 1e-3);
  CHECK_THAT(gain.Evaluate(lower, upper), WithinAbs(5.0, 1e-12));
  // One Euler step: K grows by dt * (eta/2) |s|^p * (zeta_u . zeta_u + zeta_l . zeta_l).
  const auto& r = gain.last_reduction();
  double expected_growth = 0;
  for (int i = 0; i < 5; ++i) {
    expected_growth += r.zeta_u[i] * r.zeta_u[i] + r.zeta_l[i] * r.zeta_l[i];
  }
  const auto zeta = r;  // the weights the step uses
  gain.Adapt(0.5, 1e-3);
  double predicted = 0;
  for (int i = 0; i < 5; ++i) {
    predicted +=
        gain.upper_centres()[i] * zeta.zeta_u[i] + gain.lower_centres()[i] * zeta.zeta_l[i];
  }
  CHECK_THAT(predicted, WithinAbs(5.0 + 1e-3 * 25.0 * std::pow(0.5, 1.5) * expected_growth, 1e-12));
  // Hammer it: huge |s|, NaN, long time. The gain saturates at K_max and never leaves the box.
  for (int k = 0; k < 100000; ++k) {
    gain.Evaluate(lower, upper);
    gain.Adapt(k % 7 == 0 ? std::numeric_limits<double>::quiet_NaN() : 1e6, 1e-3);
    for (int i = 0; i < 5; ++i) {
      REQUIRE(gain.lower_centres()[i] <= gain.upper_centres()[i]);
      REQUIRE(gain.upper_centres()[i] <= params.gain_max / 2);
      REQUIRE(gain.lower_centres()[i] >= params.gain_min / 2);
    }
  }
  CHECK_THAT(gain.Evaluate(lower, upper), WithinAbs(12.0, 1e-12));
  // No firing: uniform weights, the mean over rules of W_U + W_L, still inside the bounds.
  double uniform = 0;
  for (int i = 0; i < 5; ++i) {
    uniform += (gain.upper_centres()[i] + gain.lower_centres()[i]) / 5.0;
  }
  const double no_firing = gain.Evaluate(Gain5{}, Gain5{});
  CHECK_THAT(no_firing, WithinAbs(uniform, 1e-12));
  CHECK(no_firing >= params.gain_min);
  CHECK(no_firing <= params.gain_max);
  REQUIRE(gain.Reset() == Status::kOk);
  CHECK_THAT(gain.Evaluate(lower, upper), WithinAbs(5.0, 1e-12));
  // Bad parameters and a reducer without weights are refused.
  params.gain_max = 0.5;
  CHECK(gain.Configure(params, TypeReducer::kPaper) == Status::kInvalidArgument);
  params.gain_max = 12.0;
  CHECK(gain.Configure(params, TypeReducer::kWuMendel) == Status::kInvalidArgument);
}

namespace {

// The wearable law's adaptation just above its dead zone, then inside it: steps of a fraction of a
// Q11.20 LSB per millisecond while it drives, then the leak alone. Returns the centres of the
// middle rule, upper and lower, after the drive (30 s) and after the leak (30 s more).
template <typename Scalar>
std::array<double, 4> DriveThenLeak() {
  AdaptiveGain<Scalar, 5> gain;
  AdaptiveGainParams<Scalar> params;
  params.rate = Scalar(5.0);
  params.surface_power = Scalar(1.5);
  params.gain_min = Scalar(0.0);
  params.gain_max = Scalar(10.0);
  params.initial_gain = Scalar(0.5);
  params.dead_zone = Scalar(0.05);
  params.leak_per_s = Scalar(0.2);
  REQUIRE(gain.Configure(params, TypeReducer::kPaper) == Status::kOk);
  using Firing5 = typename AdaptiveGain<Scalar, 5>::Firing;
  const Firing5 lower{Scalar(0.0), Scalar(0.2), Scalar(0.6), Scalar(0.1), Scalar(0.0)};
  const Firing5 upper{Scalar(0.1), Scalar(0.4), Scalar(0.9), Scalar(0.3), Scalar(0.05)};
  std::array<double, 4> centres{};
  for (int k = 0; k < 60000; ++k) {
    // |s| - dead zone between 0 and 0.006 N m while driving: (eta/2) 0.006^1.5 dt = 1.2e-6, 1.2
    // LSB of Q11.20 at most, times a weight below one half.
    const double excess = k < 30000 ? 0.003 * (1.0 + std::sin(1e-3 * k)) : -0.01;
    gain.Evaluate(lower, upper);
    gain.Adapt(Scalar(0.05 + excess), Scalar(1e-3));
    if (k == 29999 || k == 59999) {
      const int at = k == 29999 ? 0 : 2;
      centres[at] = static_cast<double>(gain.upper_centres()[2]);
      centres[at + 1] = static_cast<double>(gain.lower_centres()[2]);
    }
  }
  return centres;
}

}  // namespace

TEST_CASE("in Q11.20 the adapted centres follow double's through sub-LSB steps",
          "[unit][it2][adaptive]") {
  const auto reference = DriveThenLeak<double>();
  const auto fixed = DriveThenLeak<exo::Q20>();
  const double rest = 0.25;
  const double growth = reference[0] - rest;
  REQUIRE(growth > 2e-4);  // the drive moved the centre by hundreds of LSB in all
  for (int n = 0; n < 4; ++n) {
    INFO("centre " << n << ": double " << reference[n] << ", Q11.20 " << fixed[n]);
    CHECK(std::abs(fixed[n] - reference[n]) <= 0.01 * growth + 4.0 / (1 << 20));
  }
  // The leak took the offset down by e^-6 (to 0.25 %): both saw it.
  CHECK(reference[2] - rest < 0.01 * growth);
  CHECK(fixed[2] - rest < 0.01 * growth + 4.0 / (1 << 20));
  // What the bound catches: Euler steps rounded to Q11.20 lose the whole drive.
  double naive = rest;
  for (int k = 0; k < 30000; ++k) {
    const double excess = 0.003 * (1.0 + std::sin(1e-3 * k));
    const double step = 1e-3 * (2.5 * std::pow(excess, 1.5) * 0.3 - 0.2 * (naive - rest));
    naive += std::nearbyint(step * (1 << 20)) / (1 << 20);
  }
  CHECK(std::abs(naive - reference[0]) > 0.3 * growth);
}

TEST_CASE("FIS evaluation and adaptation allocate nothing", "[unit][it2]") {
  using Fis = exo::control::It2Fis<double, 1, 5, 5>;
  Fis::Sets sets{};
  for (int m = 0; m < 5; ++m) {
    const double c = -1.0 + 0.5 * m;
    sets[0][m] = It2Membership<double>::GaussianUncertainMean(c - 0.05, c + 0.05, 0.25);
  }
  Fis::Antecedents rules{{{0}, {1}, {2}, {3}, {4}}};
  Fis fis;
  REQUIRE(fis.Configure(sets, rules, {1, 2, 3, 4, 5}, {1.5, 2.5, 3.5, 4.5, 5.5},
                        TypeReducer::kEnhancedKarnikMendel) == Status::kOk);
  AdaptiveGain<double, 5> gain;
  REQUIRE(gain.Configure(AdaptiveGainParams<double>{}, TypeReducer::kEiasc) == Status::kOk);
  exo::test::AllocationScope scope;
  double sum = 0;
  for (int k = 0; k < 100000; ++k) {
    const double e = std::sin(1e-3 * k);
    sum += fis.Evaluate({e}).y;
    Fis::Firing lower, upper;
    fis.Fire({e}, &lower, &upper);
    sum += gain.Evaluate(lower, upper);
    gain.Adapt(e, 1e-3);
  }
  CHECK(scope.Allocations() == 0);
  CHECK(std::isfinite(sum));
}

namespace {

// The largest difference between the grid firing in Scalar and the sets' firing in double (the
// definition: It2Fis::Fire on MakeGainFisSets) over inputs in units of the scale.
template <typename Scalar>
double WorstGridFiringError(double scale, const std::vector<double>& inputs) {
  exo::control::GainFis<double> sets;
  const std::array<double, 5> unused{};
  REQUIRE(sets.Configure(exo::control::MakeGainFisSets(scale), exo::control::MakeGainFisRules(),
                         unused, unused, TypeReducer::kPaper) == Status::kOk);
  exo::control::GainFisFiring<Scalar> grid;
  REQUIRE(grid.Configure(static_cast<Scalar>(scale)) == Status::kOk);
  double worst = 0;
  for (const double u : inputs) {
    const Scalar x = static_cast<Scalar>(u * scale);
    std::array<double, 5> lower, upper;
    sets.Fire({static_cast<double>(x)}, &lower, &upper);
    std::array<Scalar, 5> grid_lower, grid_upper;
    grid.Fire(x, &grid_lower, &grid_upper);
    for (int k = 0; k < 5; ++k) {
      INFO("x " << static_cast<double>(x) << " set " << k);
      REQUIRE(static_cast<double>(grid_lower[k]) <= static_cast<double>(grid_upper[k]));
      worst = std::max({worst, std::fabs(static_cast<double>(grid_lower[k]) - lower[k]),
                        std::fabs(static_cast<double>(grid_upper[k]) - upper[k])});
    }
  }
  return worst;
}

}  // namespace

TEST_CASE("the gain FIS's grid firing equals its sets' firing within its bound", "[unit][it2]") {
  std::vector<double> inputs;
  for (int i = -80000; i <= 80000; ++i) {  // eight scales either side, densely
    inputs.push_back(i * 1e-4);
  }
  for (const double far : {9.0, 12.5, 40.0, 1e3}) {  // outside the sets
    inputs.push_back(far);
    inputs.push_back(-far);
  }
  for (int k = -2; k <= 2; ++k) {  // the means, centres and boundaries exactly
    for (const double offset : {-0.5, -0.1, 0.0, 0.1, 0.5}) {
      inputs.push_back(k + offset);
    }
  }
  for (const double scale : {1.0, 0.3, 2.5}) {
    INFO("scale " << scale);
    CHECK(WorstGridFiringError<double>(scale, inputs) < 1e-12);
    CHECK(WorstGridFiringError<float>(scale, inputs) < 1e-6);
    CHECK(WorstGridFiringError<exo::Q20>(scale, inputs) < 8.0 / (1 << 20));
  }
  exo::control::GainFisFiring<float> grid;
  CHECK(grid.Configure(0.0F) == Status::kInvalidArgument);
  CHECK(grid.Configure(1e-39F) == Status::kInvalidArgument);  // its reciprocal is not finite
  CHECK(grid.Configure(std::numeric_limits<float>::quiet_NaN()) == Status::kInvalidArgument);
  REQUIRE(grid.Configure(1.0F) == Status::kOk);
  std::array<float, 5> lower, upper;
  grid.Fire(std::numeric_limits<float>::infinity(), &lower, &upper);
  for (int k = 0; k < 5; ++k) {
    CHECK((lower[k] == 0.0F && upper[k] == 0.0F));
  }
}

namespace {

// PrepareOrdered skips Prepare's clipping; on the grid firing, whose intervals are finite and
// ordered by construction, both must give the same bits.
template <typename Scalar>
void CheckOrderedPreparation(const std::vector<double>& inputs) {
  using Gain = AdaptiveGain<Scalar, 5>;
  exo::control::GainFisFiring<Scalar> grid;
  REQUIRE(grid.Configure(Scalar(0.7)) == Status::kOk);
  for (const double x : inputs) {
    std::array<Scalar, 5> lower, upper;
    grid.Fire(static_cast<Scalar>(x), &lower, &upper);
    const auto clipped = Gain::Prepare(lower, upper);
    const auto ordered = Gain::PrepareOrdered(lower, upper);
    INFO("x " << x);
    REQUIRE(ordered.lower == clipped.lower);
    REQUIRE(ordered.upper == clipped.upper);
    REQUIRE(ordered.both == clipped.both);
    REQUIRE(ordered.raised == clipped.raised);
    REQUIRE(ordered.lowered == clipped.lowered);
    REQUIRE(ordered.sum_lower == clipped.sum_lower);
    REQUIRE(ordered.sum_upper == clipped.sum_upper);
  }
}

}  // namespace

TEST_CASE("the grid firing needs no clipping: PrepareOrdered equals Prepare on it",
          "[unit][it2][adaptive]") {
  std::vector<double> inputs;
  for (int i = -20000; i <= 20000; ++i) {
    inputs.push_back(i * 5e-4);
  }
  for (const double far : {1e3, 1e30, 1e300}) {
    inputs.push_back(far);
    inputs.push_back(-far);
  }
  CheckOrderedPreparation<double>(inputs);
  CheckOrderedPreparation<float>(inputs);
  CheckOrderedPreparation<exo::Q20>(inputs);
  // On a firing that is not ordered the two differ: the check above can fail.
  using Gain = AdaptiveGain<double, 5>;
  const Gain::Firing lower{0.5, 0.0, 0.0, 0.0, 0.0}, upper{0.2, 0.0, 0.0, 0.0, 0.0};
  CHECK(Gain::Prepare(lower, upper).lower[0] != Gain::PrepareOrdered(lower, upper).lower[0]);
}

TEST_CASE("in fixed point the side of the mean is the division's, bit for bit", "[unit][it2]") {
  // MeanSide<Q20> decides eq. (52)'s sgn(y_i - num / den) by exact comparisons; the oracle is the
  // sign against Q20's own (truncating) division. Centres and sums of the reducer's ranges (the
  // box below 1024, firing sums in (0, 5]), and centres placed on, one LSB off and at random
  // around each quotient, where a comparison that is one off shows.
  using Q = exo::Q20;
  std::mt19937 rng(20261219);
  std::uniform_int_distribution<std::int32_t> num_raw(-(1 << 30), 1 << 30);
  std::uniform_int_distribution<std::int32_t> den_raw(1, 5 << 20);
  std::uniform_int_distribution<std::int32_t> offset(-3, 3);
  int checked = 0, mismatches = 0, zero_sides = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    // Small denominators too: with den of a few LSB the quotient's truncation matters most.
    const std::int32_t den = trial % 4 == 0 ? 1 + trial % 7 : den_raw(rng);
    const std::int32_t num = trial % 3 == 0 ? num_raw(rng) / 4096 : num_raw(rng);
    const Q quotient = Q::FromRaw(num) / Q::FromRaw(den);
    if (std::abs(static_cast<double>(quotient)) >= 1024.0) continue;  // outside the box
    const exo::control::MeanSide<Q> side(Q::FromRaw(num), Q::FromRaw(den));
    for (int k = 0; k < 4; ++k) {
      const Q centre = Q::FromRaw(quotient.raw() + offset(rng));
      const int expected = centre > quotient ? 1 : (centre < quotient ? -1 : 0);
      mismatches += side.Of(centre) != expected;
      zero_sides += expected == 0;
      ++checked;
    }
  }
  INFO(checked << " comparisons, " << zero_sides << " on the quotient");
  CHECK(checked > 40000);
  CHECK(zero_sides > 4000);
  CHECK(mismatches == 0);
  // The comparison must be against the truncated quotient, not the exact mean: a centre one LSB
  // above a negative mean that truncation rounds up is on the mean, not above it.
  const Q num = Q::FromRaw(-7), den = Q::FromRaw(2 << 20);  // mean -3.5 LSB, quotient -3 LSB
  const exo::control::MeanSide<Q> negative(num, den);
  CHECK((num / den).raw() == -3);
  CHECK(negative.Of(Q::FromRaw(-3)) == 0);
  CHECK(negative.Of(Q::FromRaw(-2)) == 1);
  CHECK(negative.Of(Q::FromRaw(-4)) == -1);
}
