// SPDX-License-Identifier: MIT
// Outputs of the study: time series (CSV), metrics (JSON), plots (gnuplot, PNG).
#pragma once

#include <string>
#include <vector>

#include "closed_loop.hpp"

namespace exo::study {

void WriteTimeSeries(const std::string& path, const std::vector<Sample>& samples);
void WriteMetricsJson(const std::string& path, const std::string& scenario,
                      const std::string& controller, const RunResult& result);
// Plots of the time series in `dir`; false if gnuplot is not available (nothing written).
bool WritePlots(const std::string& dir, const std::string& title);

}  // namespace exo::study
