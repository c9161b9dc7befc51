// SPDX-License-Identifier: MIT
// The fairness tuner: every controller gets the same automated search with the same budget on the
// tuning scenario (never on s1-s3). Log-uniform random search over each controller's own gains,
// seeded, objective J = ISE + 1e-5 * chatter (so that a gain set that buys ISE with a chattering
// command does not win).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "closed_loop.hpp"

namespace exo::study {

// What a candidate scored: fewer trips win, then the smaller objective.
struct TuneScore {
  int trips = 0;
  double objective = 0;
  bool BetterThan(const TuneScore& other) const {
    return trips != other.trips ? trips < other.trips : objective < other.objective;
  }
};

struct TuneResult {
  control::ControllerKind controller{};
  control::ControllerParams<double, 5> params{};
  double objective = 0;              // of the best candidate
  double default_objective = 0;      // of the paper's / default gains
  int trips = 0, default_trips = 0;  // cases that tripped (sweep tuning; 0 on one scenario)
  int evaluations = 0;
  std::vector<std::pair<std::string, double>> gains;  // the tuned values, for the report
};

double TuneObjective(const Metrics& m);

// `budget` evaluations (the default parameters count as the first).
TuneResult Tune(const Scenario& tuning, control::ControllerKind controller, int budget,
                std::uint64_t seed);

// The same search with any score of a candidate's parameters (a sweep's p95 ISE, say).
using TuneEvaluation = std::function<TuneScore(const control::ControllerParams<double, 5>&)>;
TuneResult TuneWith(control::ControllerKind controller, int budget, std::uint64_t seed,
                    const TuneEvaluation& evaluate);

}  // namespace exo::study
