// SPDX-License-Identifier: MIT
// Checks for target images: the same reference values as the host Catch2 tests, without
// exceptions or heap. A failed check prints file, line and values; the image's exit status is the
// number of failures, so ctest fails the test.
#pragma once

#include <cmath>

#include "exo/target/semihost.hpp"

namespace exo::test {

struct CheckTally {
  int checks = 0;
  int failures = 0;
};
inline CheckTally g_tally{};

inline void ReportFailure(const char* file, int line, const char* what, double actual,
                          double expected, double tolerance) {
  ++g_tally.failures;
  exo::target::Print(file);
  exo::target::Print(":");
  exo::target::PrintInt(line);
  exo::target::Print(": check failed: ");
  exo::target::Print(what);
  exo::target::Print("\n  actual ");
  exo::target::PrintDouble(actual, 17);
  exo::target::Print(" expected ");
  exo::target::PrintDouble(expected, 17);
  exo::target::Print(" tolerance ");
  exo::target::PrintDouble(tolerance, 3);
  exo::target::Print("\n");
}

inline void CheckNear(const char* file, int line, const char* what, double actual, double expected,
                      double tolerance) {
  ++g_tally.checks;
  // Written so that a NaN fails the check.
  if (!(std::fabs(actual - expected) <= tolerance)) {
    ReportFailure(file, line, what, actual, expected, tolerance);
  }
}

inline void CheckTrue(const char* file, int line, const char* what, bool condition) {
  ++g_tally.checks;
  if (!condition) {
    ReportFailure(file, line, what, 0.0, 1.0, 0.0);
  }
}

// Prints the summary line and returns the exit status (the failure count).
inline int Finish(const char* suite) {
  exo::target::Print(suite);
  exo::target::Print(": ");
  exo::target::PrintInt(g_tally.checks - g_tally.failures);
  exo::target::Print(" checks passed, ");
  exo::target::PrintInt(g_tally.failures);
  exo::target::Print(" failed\n");
  return g_tally.failures;
}

}  // namespace exo::test

#define EXO_CHECK(condition) ::exo::test::CheckTrue(__FILE__, __LINE__, #condition, (condition))
#define EXO_CHECK_NEAR(actual, expected, tolerance)                                                \
  ::exo::test::CheckNear(__FILE__, __LINE__, #actual " ~ " #expected, static_cast<double>(actual), \
                         static_cast<double>(expected), static_cast<double>(tolerance))
