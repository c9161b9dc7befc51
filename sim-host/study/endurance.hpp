// SPDX-License-Identifier: MIT
// exo-study endurance: every controller on a long scenario (endurance.toml: three identical
// 10-minute blocks), with the device's own limits; per controller its metrics.json (windows of
// 60 s, blocks, the feedback left 1 s after a push ends) and a decimated timeseries.csv; together
// summary.md, windows.csv and plots of ISE and of K1/K2 per window.
#pragma once

#include <string>

#include "exo/app/device.hpp"

namespace exo::study {

struct EnduranceOptions {
  std::string scenario_path = "sim-host/scenarios/endurance.toml";
  std::string out_dir = "out/endurance";
  int threads = 0;      // 0: one per hardware thread
  int csv_every = 100;  // timeseries.csv keeps every Nth tick
  bool plots = true;
  app::DeviceDescription device{};  // the device whose limits the runs use
};

// Returns the process exit status (0 ok, 1 a run was not finite).
int RunEnduranceStudy(const EnduranceOptions& options);

}  // namespace exo::study
