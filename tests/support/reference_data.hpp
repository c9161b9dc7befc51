// SPDX-License-Identifier: MIT
// Readers for the raw reference outputs in tests/data/reference (copied unchanged from the design
// reference, see tests/data/README.md). Parsing the files themselves, rather than retyping their
// numbers, keeps one source for every reference value.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace exo::test {

// Path of a file under tests/data.
std::string DataPath(const std::string& relative);

// oustaloup_tables.out: the 21-section Tustin table (Ts = 1 ms) and discrete step samples.
struct OustaloupTableRow {
  int k;
  double zero, pole, b0, b1, a1;
};
struct OustaloupTable {
  double gain = 0;
  std::vector<OustaloupTableRow> rows;
  std::map<int, double> step;  // n -> y[n]
};
OustaloupTable LoadOustaloupTable(double order);

// oustaloup_ref.out section B: continuous response vs ideal for one order and section count.
struct FrequencyRow {
  double w, ideal_db, ideal_deg, approx_db, approx_deg;
};
std::vector<FrequencyRow> LoadFrequencyResponse(double order, int sections);

// oustaloup_ref.out section D: step response of the continuous approximation vs exact.
struct StepRow {
  double t, exact, approx, relative_error_percent;
};
// `label` is "M=21", "M=10" (D^-0.5) or "D^-0.8".
std::vector<StepRow> LoadContinuousStep(const std::string& label);

// oustaloup_ref.out section E: discrete (Tustin, MPZ) vs continuous at Ts = 1 ms or 0.1 ms.
struct DiscreteRow {
  double w, cont_db, cont_deg, tustin_db, tustin_deg, mpz_db, mpz_deg;
};
std::vector<DiscreteRow> LoadDiscreteResponse(double sample_time_s);

// prec_1k_step.out: values of the double DF1 cascade (the study's reference) at t.
struct PrecisionRow {
  double t, exact, double_df1;
};
std::vector<PrecisionRow> LoadPrecisionStep1k();

// ripple.out: max magnitude and phase error over a band, for (order, sections).
struct RippleRow {
  double order;
  int sections;
  double narrow_db, narrow_deg, wide_db, wide_deg;  // [0.1, 10] and [0.01, 100] rad/s
};
std::vector<RippleRow> LoadRipple();

// it2_typereduction_ref.out TV-1: Mendel (2001) Example 9-4 centroids, exhaustive search.
struct CentroidRow {
  double m1, m2, c_l, c_r;
};
std::vector<CentroidRow> LoadMendelCentroids();

// it2_typereduction_ref.out TV-2: 5-rule centre-of-sets case and its published answers.
struct CosCase {
  std::vector<double> yl, yr, lower, upper;
  double exact_yl = 0, exact_yr = 0, exact_y = 0;
  double nie_tan = 0, bmm = 0;
  double wm_yl_min = 0, wm_yl_max = 0, wm_yr_min = 0, wm_yr_max = 0, wm_y = 0;
};
CosCase LoadFiveRuleCase();

}  // namespace exo::test
