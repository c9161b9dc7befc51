// SPDX-License-Identifier: MIT
// Oustaloup operators against the reference tables (tests/data/reference), never against
// themselves: section tables, continuous and discrete frequency responses, discrete step samples,
// the exact step t^a / Gamma(1 + a), the float precision study, and refusal of bad input.
#include "exo/control/oustaloup.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include "alloc_counter.hpp"
#include "oustaloup_alternatives.hpp"
#include "reference_data.hpp"

using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using exo::control::CheckOustaloupSpec;
using exo::control::DesignOustaloup;
using exo::control::Discretization;
using exo::control::FractionalOperator;
using exo::control::OustaloupCheck;
using exo::control::OustaloupDesign;
using exo::control::OustaloupSpec;

namespace {

constexpr double kPaperBandLow = 1e-3;  // rad/s, paper section 3.1
constexpr double kPaperBandHigh = 1e3;  // rad/s
constexpr double kTs1k = 1e-3;          // s

OustaloupSpec Spec(double order, int sections, double ts = kTs1k,
                   Discretization method = Discretization::kTustin) {
  return OustaloupSpec{order, sections, kPaperBandLow, kPaperBandHigh, ts, method};
}

double Decibels(std::complex<double> h) {
  return 20.0 * std::log10(std::abs(h));
}
double Degrees(std::complex<double> h) {
  return std::arg(h) * 180.0 / exo::control::kPi;
}

// The paper's operators, checked at compile time.
static_assert(CheckOustaloupSpec(OustaloupSpec{-0.5, exo::control::SectionsFromFomconN(10), 1e-3,
                                               1e3, 1e-3},
                                 21) == OustaloupCheck::kOk);
static_assert(CheckOustaloupSpec(OustaloupSpec{-0.8, 21, 1e-3, 1e3, 1e-3}, 20) ==
              OustaloupCheck::kTooManySections);

}  // namespace

TEST_CASE("invalid specifications are refused with their reason", "[unit][oustaloup]") {
  OustaloupDesign<21> design;
  auto check = [&](OustaloupSpec spec) { return DesignOustaloup(spec, &design); };
  CHECK(check(Spec(-2.0, 21)) == OustaloupCheck::kOrderOutOfRange);
  CHECK(check(Spec(2.0, 21)) == OustaloupCheck::kOrderOutOfRange);
  CHECK(check(Spec(std::nan(""), 21)) == OustaloupCheck::kOrderOutOfRange);
  CHECK(check(Spec(-0.5, 0)) == OustaloupCheck::kNoSections);
  CHECK(check(Spec(-0.5, 22)) == OustaloupCheck::kTooManySections);
  CHECK(check(OustaloupSpec{-0.5, 21, 1e3, 1e-3, kTs1k}) == OustaloupCheck::kBandInvalid);
  CHECK(check(OustaloupSpec{-0.5, 21, 0.0, 1e3, kTs1k}) == OustaloupCheck::kBandInvalid);
  CHECK(check(OustaloupSpec{-0.5, 21, 1e-3, 1e3, 0.0}) == OustaloupCheck::kSampleTimeInvalid);
  // pi / 1 ms = 3141.6 rad/s: 3000 is allowed, 3200 is not.
  CHECK(check(OustaloupSpec{-0.5, 21, 1e-3, 3000.0, kTs1k}) == OustaloupCheck::kOk);
  CHECK(check(OustaloupSpec{-0.5, 21, 1e-3, 3200.0, kTs1k}) == OustaloupCheck::kBandAboveNyquist);

  FractionalOperator<double, 21> op;
  REQUIRE(op.Configure(Spec(-0.5, 21)) == OustaloupCheck::kOk);
  const double y1 = op.Step(1.0);
  CHECK(op.Configure(Spec(-0.5, 40)) == OustaloupCheck::kTooManySections);
  // A refused configuration changes nothing.
  CHECK(op.sections() == 21);
  CHECK(op.output() == y1);
}

TEST_CASE("design and Tustin sections match the reference tables", "[unit][oustaloup]") {
  for (const double order : {-0.5, -0.8}) {
    const auto table = exo::test::LoadOustaloupTable(order);
    OustaloupDesign<21> design;
    REQUIRE(DesignOustaloup(Spec(order, 21), &design) == OustaloupCheck::kOk);
    CHECK_THAT(design.gain, WithinRel(table.gain, 1e-11));
    for (const auto& row : table.rows) {
      INFO("order " << order << " section " << row.k);
      const int k = row.k - 1;
      CHECK_THAT(design.zeros_rad_s[k], WithinRel(row.zero, 1e-11));
      CHECK_THAT(design.poles_rad_s[k], WithinRel(row.pole, 1e-11));
      const auto c = exo::control::DiscretizeSection(design.zeros_rad_s[k], design.poles_rad_s[k],
                                                     kTs1k, Discretization::kTustin);
      CHECK_THAT(c.b0, WithinAbs(row.b0, 1e-14));
      CHECK_THAT(c.b1, WithinAbs(row.b1, 1e-14));
      CHECK_THAT(c.a1, WithinAbs(row.a1, 1e-14));
      // delta is 1 + a1 computed without the cancellation.
      CHECK_THAT(c.delta, WithinRel(1.0 + row.a1, 1e-8));
    }
  }
}

TEST_CASE("continuous frequency response matches the reference", "[unit][oustaloup]") {
  for (const double order : {-0.5, -0.8, 0.5, 0.2}) {
    for (const int sections : {21, 10}) {
      const auto rows = exo::test::LoadFrequencyResponse(order, sections);
      OustaloupDesign<21> design;
      REQUIRE(DesignOustaloup(Spec(order, sections), &design) == OustaloupCheck::kOk);
      for (const auto& row : rows) {
        INFO("order " << order << " M " << sections << " w " << row.w);
        const auto h = design.Response(row.w);
        // The table prints 3 decimals.
        CHECK_THAT(Decibels(h), WithinAbs(row.approx_db, 1.5e-3));
        CHECK_THAT(Degrees(h), WithinAbs(row.approx_deg, 1.5e-3));
        const std::complex<double> ideal = std::pow(std::complex<double>(0.0, row.w), order);
        CHECK_THAT(Decibels(ideal), WithinAbs(row.ideal_db, 1.5e-3));
      }
    }
  }
}

TEST_CASE("band-edge phase is half the ideal", "[unit][oustaloup]") {
  // The design is symmetric in log frequency, so both edges have the same phase exactly. That
  // phase tends to half the ideal r * 90 deg as M grows: 5e-5 deg off at M = 21, 0.05 deg at
  // M = 10 (the reference table prints -22.500 and -22.455 for r = -0.5). docs/fractional.md.
  for (const double order : {-0.5, -0.8, 0.5, 0.2, -1.5, 1.3}) {
    for (const int sections : {10, 21}) {
      OustaloupDesign<21> design;
      REQUIRE(DesignOustaloup(Spec(order, sections), &design) == OustaloupCheck::kOk);
      const double half_ideal_deg = order * 45.0;
      const double low_edge = Degrees(design.Response(kPaperBandLow));
      const double high_edge = Degrees(design.Response(kPaperBandHigh));
      INFO("order " << order << " M " << sections);
      CHECK_THAT(low_edge, WithinAbs(high_edge, 1e-9));
      CHECK_THAT(low_edge, WithinAbs(half_ideal_deg, sections == 21 ? 1e-4 : 0.05));
    }
  }
}

TEST_CASE("error against the ideal vs section count matches the ripple table",
          "[unit][oustaloup]") {
  for (const auto& row : exo::test::LoadRipple()) {
    OustaloupDesign<21> design;
    REQUIRE(DesignOustaloup(Spec(row.order, row.sections), &design) == OustaloupCheck::kOk);
    // Same grids as the reference: 2001 and 4001 log-spaced points.
    auto worst = [&](double low, double high, int points, double* db, double* deg) {
      *db = 0;
      *deg = 0;
      for (int i = 0; i < points; ++i) {
        const double w = low * std::pow(high / low, static_cast<double>(i) / (points - 1));
        const auto h = design.Response(w);
        const std::complex<double> ideal = std::pow(std::complex<double>(0.0, w), row.order);
        *db = std::max(*db, std::fabs(Decibels(h) - Decibels(ideal)));
        *deg = std::max(*deg, std::fabs(Degrees(h) - Degrees(ideal)));
      }
    };
    double narrow_db = 0, narrow_deg = 0, wide_db = 0, wide_deg = 0;
    worst(0.1, 10.0, 2001, &narrow_db, &narrow_deg);
    worst(0.01, 100.0, 4001, &wide_db, &wide_deg);
    INFO("order " << row.order << " M " << row.sections);
    // 4 significant decimals in the table.
    CHECK_THAT(narrow_db, WithinAbs(row.narrow_db, 1.5e-4));
    CHECK_THAT(wide_db, WithinAbs(row.wide_db, 1.5e-4));
    CHECK_THAT(narrow_deg, WithinAbs(row.narrow_deg, 1.5e-3));
    CHECK_THAT(wide_deg, WithinAbs(row.wide_deg, 1.5e-3));
  }
}

TEST_CASE("continuous step response matches t^a / Gamma(1 + a) within the tabulated error",
          "[unit][oustaloup]") {
  struct Case {
    const char* label;
    double order;
    int sections;
  };
  for (const Case c : {Case{"M=21", -0.5, 21}, Case{"M=10", -0.5, 10}, Case{"D^-0.8", -0.8, 21}}) {
    OustaloupDesign<21> design;
    REQUIRE(DesignOustaloup(Spec(c.order, c.sections), &design) == OustaloupCheck::kOk);
    for (const auto& row : exo::test::LoadContinuousStep(c.label)) {
      INFO(c.label << " t " << row.t);
      const double exact = std::pow(row.t, -c.order) / std::tgamma(1.0 - c.order);
      // The table prints 6 decimals.
      CHECK_THAT(exact, WithinAbs(row.exact, 1.5e-6));
      const double approx = exo::test::ContinuousStepResponse(design, row.t);
      CHECK_THAT(approx, WithinAbs(row.approx, 1.5e-6));
      const double error_percent = 100.0 * (approx - exact) / exact;
      CHECK_THAT(error_percent, WithinAbs(row.relative_error_percent, 2e-3));
    }
  }
}

TEST_CASE("discrete step samples match the reference to 1e-9", "[unit][oustaloup]") {
  for (const double order : {-0.5, -0.8}) {
    const auto table = exo::test::LoadOustaloupTable(order);
    FractionalOperator<double, 21> op;
    REQUIRE(op.Configure(Spec(order, 21)) == OustaloupCheck::kOk);
    for (int n = 1; n <= 1000; ++n) {
      const double y = op.Step(1.0);
      if (auto it = table.step.find(n); it != table.step.end()) {
        INFO("order " << order << " n " << n);
        CHECK_THAT(y, WithinAbs(it->second, 1e-9));
      }
    }
  }
}

TEST_CASE("discrete frequency response, Tustin and matched pole-zero", "[unit][oustaloup]") {
  for (const double ts : {1e-3, 1e-4}) {
    for (const auto& row : exo::test::LoadDiscreteResponse(ts)) {
      INFO("Ts " << ts << " w " << row.w);
      const auto tustin = exo::test::DiscreteResponse(Spec(-0.5, 21, ts), row.w);
      const auto mpz =
          exo::test::DiscreteResponse(Spec(-0.5, 21, ts, Discretization::kMatchedPoleZero), row.w);
      // The table prints 3 decimals of dB and 2 of degrees.
      CHECK_THAT(Decibels(tustin), WithinAbs(row.tustin_db, 1.5e-3));
      CHECK_THAT(Degrees(tustin), WithinAbs(row.tustin_deg, 1.5e-2));
      CHECK_THAT(Decibels(mpz), WithinAbs(row.mpz_db, 1.5e-3));
      CHECK_THAT(Degrees(mpz), WithinAbs(row.mpz_deg, 1.5e-2));
    }
  }
}

TEST_CASE("the realisation has the response of its sections", "[unit][oustaloup]") {
  // Drive the operator with a sine and compare the steady state with the section product: the
  // cascade wiring (gain, order of sections, residual form) is what this checks, for both rules.
  for (const auto method : {Discretization::kTustin, Discretization::kMatchedPoleZero}) {
    const double w = 2.0 * exo::control::kPi * 5.0;  // 5 Hz: fast sections settle within 2 s
    const OustaloupSpec spec{-0.5, 21, 1.0, 1e3, kTs1k, method};  // band from 1 rad/s
    const auto h = exo::test::DiscreteResponse(spec, w);
    FractionalOperator<double, 21> op;
    REQUIRE(op.Configure(spec) == OustaloupCheck::kOk);
    double worst = 0;
    for (int n = 1; n <= 20000; ++n) {
      const double t = n * kTs1k;
      const double y = op.Step(std::sin(w * t));
      if (t > 15.0) {
        const double expected = std::abs(h) * std::sin(w * t + std::arg(h));
        worst = std::max(worst, std::fabs(y - expected));
      }
    }
    INFO("method " << static_cast<int>(method));
    CHECK(worst < 1e-4 * std::abs(h));
  }
}

TEST_CASE("float residual form with compensation stays within 1e-5 of double over 1000 s",
          "[unit][oustaloup][precision]") {
  const auto reference = exo::test::LoadPrecisionStep1k();
  FractionalOperator<double, 21> exact_op;
  FractionalOperator<float, 21, true> compensated;
  FractionalOperator<float, 21, false> plain_residual;
  exo::test::DirectFormCascade<float> plain_df1;
  REQUIRE(exact_op.Configure(Spec(-0.5, 21)) == OustaloupCheck::kOk);
  REQUIRE(compensated.Configure(Spec(-0.5, 21)) == OustaloupCheck::kOk);
  REQUIRE(plain_residual.Configure(Spec(-0.5, 21)) == OustaloupCheck::kOk);
  REQUIRE(plain_df1.Configure(Spec(-0.5, 21)));

  double error_compensated = 0, error_residual = 0, error_df1 = 0;
  std::size_t next_row = 0;
  constexpr int kSamples = 1000000;  // 1000 s at 1 kHz
  for (int n = 1; n <= kSamples; ++n) {
    const double y = exact_op.Step(1.0);
    error_compensated =
        std::max(error_compensated, std::fabs(static_cast<double>(compensated.Step(1.0F)) - y));
    error_residual =
        std::max(error_residual, std::fabs(static_cast<double>(plain_residual.Step(1.0F)) - y));
    error_df1 = std::max(error_df1, std::fabs(static_cast<double>(plain_df1.Step(1.0F)) - y));
    if (next_row < reference.size() && std::fabs(n * kTs1k - reference[next_row].t) < 1e-9) {
      INFO("t " << reference[next_row].t);
      // The study's double DF1 cascade, printed with 6 decimals.
      CHECK_THAT(y, WithinAbs(reference[next_row].double_df1, 1.5e-6));
      ++next_row;
    }
  }
  CHECK(next_row == reference.size());
  CHECK(error_compensated < 1e-5);  // reference: 5.5e-6
  CHECK(error_residual > 1e-3);     // reference: 0.035: compensation is needed in float
  CHECK(error_df1 > 0.1);           // reference: 0.41: the plain float direct form fails
}

TEST_CASE("the expanded 21st-order direct form diverges even in double", "[unit][oustaloup]") {
  exo::test::ExpandedDirectForm expanded;
  REQUIRE(expanded.Configure(Spec(-0.5, 21)));
  double worst = 0;
  for (int n = 1; n <= 1000; ++n) {
    const double y = expanded.Step(1.0);
    worst =
        std::isfinite(y) ? std::max(worst, std::fabs(y)) : std::numeric_limits<double>::infinity();
  }
  // The stable cascade stays below its DC gain of 31.6; the expanded form explodes.
  CHECK(worst > 1e6);
}

TEST_CASE("non-finite input is refused and the memory survives it", "[unit][oustaloup]") {
  FractionalOperator<double, 21> op;
  FractionalOperator<double, 21> twin;
  REQUIRE(op.Configure(Spec(-0.5, 21)) == OustaloupCheck::kOk);
  REQUIRE(twin.Configure(Spec(-0.5, 21)) == OustaloupCheck::kOk);
  for (int n = 0; n < 100; ++n) {
    op.Step(1.0);
    twin.Step(1.0);
  }
  const double held = op.output();
  CHECK(op.Step(std::numeric_limits<double>::quiet_NaN()) == held);
  CHECK(op.Step(std::numeric_limits<double>::infinity()) == held);
  CHECK(op.refused_inputs() == 2);
  for (int n = 0; n < 100; ++n) {
    CHECK(op.Step(1.0) == twin.Step(1.0));
  }
  op.Reset();
  CHECK(op.output() == 0.0);
  CHECK(op.Step(0.0) == 0.0);
}

TEST_CASE("stepping allocates nothing", "[unit][oustaloup]") {
  FractionalOperator<float, 21> op_float;
  FractionalOperator<double, 21> op_double;
  REQUIRE(op_float.Configure(Spec(-0.8, 21)) == OustaloupCheck::kOk);
  REQUIRE(op_double.Configure(Spec(0.2, 21)) == OustaloupCheck::kOk);
  exo::test::AllocationScope scope;
  float sum = 0;
  for (int n = 0; n < 100000; ++n) {
    sum += op_float.Step(std::sin(0.001F * static_cast<float>(n)));
    sum += static_cast<float>(op_double.Step(1.0));
  }
  CHECK(scope.Allocations() == 0);
  CHECK(std::isfinite(sum));
}
