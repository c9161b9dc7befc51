// SPDX-License-Identifier: MIT
// exo-study paper: every controller on s1-s3, with the paper's (default) gains and with gains tuned
// on the tuning scenario, and results.md beside the paper's Tables 1-3.
#pragma once

#include <string>

namespace exo::study {

struct PaperOptions {
  std::string scenarios_dir = "sim-host/scenarios";
  std::string out_dir = "out/paper";
  int tune_budget = 30;  // evaluations per controller
  int threads = 0;       // 0: one per hardware thread
  bool plots = true;
  // Only the apparent mass at s1-s3's poses (feel.hpp): results.md holds that section alone.
  bool feel_only = false;
};

// Returns the process exit status (0 ok, 1 a run failed).
int RunPaperStudy(const PaperOptions& options);

}  // namespace exo::study
