// SPDX-License-Identifier: MIT
// The apparent mass at the cuff where a user compares controllers (issue 32, point 3; docs/
// results.md "What the wearer feels: every controller"): a cheap form of the transparency
// benchmark (transparency.hpp) for `exo-study paper` and `exo-study sweep`, its JSON, the paper's
// table and Bode figures, and the sweep summary's section.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "exo/scenario/scenario.hpp"
#include "transparency.hpp"

namespace exo::study {

// The benchmark's lines, line amplitude and 2 s of settling (so the same operating point of the
// friction and the boundary layers), one amplitude, no breakaway, `periods` periods. Why these: a
// 5 s period keeps the full run's 0.2 Hz grid and its 24 lines, so the peak push is the same as
// the full run's; 1 s of settling leaves afitsmc's adaptation short of its state (7 % off at 1 Hz
// along z on s1). The cost is 3 x 7 s of simulated time per subject against the full run's 135 s.
TransparencyOptions QuickFeelOptions(int periods = 1);

struct ApparentMass {
  std::array<double, 3> fitted_kg{};  // the fit over 0.5-5 Hz, x y z (base frame)
  std::array<double, 3> at_1hz_kg{};  // |Z(1 Hz)| / (2 pi 1 Hz)
  bool faulted = false;
  std::string fault;
  double seconds = 0;  // wall time of the measurement
};

// |Z| / w at the line nearest 1 Hz (the table's "|Z| at 1 Hz" over w) and the fitted mass.
ApparentMass ApparentMassOf(const TransparencyResult& result);

ApparentMass MeasureApparentMass(const Scenario& scenario, const TransparencySubject& subject,
                                 const TransparencyOptions& options = QuickFeelOptions());

// {"fitted_kg": [x, y, z], "at_1hz_kg": [x, y, z]} (null entries, and "fault", if it tripped).
std::string ApparentMassJson(const ApparentMass& mass);

// exo-study paper's subjects: every controller with its default gains, afitsmc with its
// passivity layer off (afitsmc-no-port-layer) and the unpowered device.
std::vector<TransparencySubject> PaperFeelSubjects();

// Each subject at each scenario's pose. Writes OUT/apparent_mass.json, OUT/bode-SCENARIO.{dat,png}
// (gnuplot if present and plots) and returns the results.md section. threads as Parallel's.
// `subjects` must hold the unpowered device (the "% unpowered" reference); throws
// std::invalid_argument if not.
std::string RunPaperFeel(const std::vector<Scenario>& scenarios,
                         const std::vector<TransparencySubject>& subjects,
                         const std::string& out_dir, int threads, bool plots);

// exo-study paper: PaperFeelSubjects() at the scenarios (s1-s3) poses.
std::string RunPaperFeel(const std::vector<Scenario>& scenarios, const std::string& out_dir,
                         int threads, bool plots);

// The sweep summary's section: median and p95 of each controller's and the unpowered device's
// apparent mass per axis over the cases (nothing if the lines carry none).
void AppendApparentMassSection(const std::string& summary_path,
                               const std::vector<std::string>& case_lines);

}  // namespace exo::study
