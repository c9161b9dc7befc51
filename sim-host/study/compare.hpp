// SPDX-License-Identifier: MIT
// Two runs of the same scenario side by side (exo-study compare): the firmware image in the loop
// (scripts/fil) against the in-process loop of the same scalar, or any two output folders.
// Metrics are compared relative to the second run; frames are compared per bus, in the order the
// plant received them, for the first N ticks (a tick's frames run from its SYNC to the next).
#pragma once

#include <string>
#include <vector>

namespace exo::study {

struct MetricDifference {
  std::string key;
  double a = 0, b = 0;
  double relative = 0;  // |a - b| / |b| (0 if both are 0)
};

// `keys` of two metrics.json files; throws std::runtime_error naming the file on a missing key.
std::vector<MetricDifference> CompareMetrics(const std::string& a_path, const std::string& b_path,
                                             const std::vector<std::string>& keys);

struct FrameComparison {
  long frames = 0;         // compared, both buses
  long equal = 0;          // bit-identical
  long torque_only = 0;    // MIT commands that differ in the torque field alone
  int max_torque_lsb = 0;  // the largest such difference [torque field LSB]
  long other = 0;          // any other difference (ID, length, another field, a missing frame)
  std::vector<std::string> first_differences;  // up to 20, each naming the bus, tick and frames
};

// The candump -L logs of two runs (the plant's --candump / exo-study run --candump), per
// interface, up to the SYNC that starts tick `ticks`.
FrameComparison CompareFrames(const std::string& a_path, const std::string& b_path, long ticks);

}  // namespace exo::study
