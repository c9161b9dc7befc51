// SPDX-License-Identifier: MIT
// Host benchmark helpers. Times are wall-clock and noisy on a shared machine: each figure is the
// best of several repetitions, and comparisons are made side by side in one run.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>

namespace exo::bench {

// Best-of-`repetitions` nanoseconds per call of `body`, each repetition `calls` calls long.
template <typename Body>
double BestNanosecondsPerCall(Body&& body, int calls, int repetitions = 5) {
  double best = 1e300;
  for (int r = 0; r < repetitions; ++r) {
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < calls; ++i) {
      body();
    }
    const auto stop = std::chrono::steady_clock::now();
    const double ns = std::chrono::duration<double, std::nano>(stop - start).count() / calls;
    best = std::min(best, ns);
  }
  return best;
}

inline void Report(const char* what, double value, const char* unit) {
  std::printf("bench: %s = %.6g %s\n", what, value, unit);
}

}  // namespace exo::bench
