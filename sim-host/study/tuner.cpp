// SPDX-License-Identifier: MIT
#include "tuner.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <random>

namespace exo::study {
namespace {

using Params = control::ControllerParams<double, 5>;
using control::ControllerKind;

struct Knob {
  std::string name;
  double low, high;  // searched log-uniformly
  std::function<void(Params&, double)> set;
};

std::vector<Knob> KnobsFor(ControllerKind kind) {
  std::vector<Knob> k;
  auto alpha1 = Knob{"alpha1", 0.05, 10, [](Params& p, double v) { p.sliding.alpha1 = v; }};
  auto alpha2 = Knob{"alpha2", 0.05, 10, [](Params& p, double v) { p.sliding.alpha2 = v; }};
  auto k1 = Knob{"k1", 0.01, 10, [](Params& p, double v) { p.sliding.k1 = v; }};
  auto k2 = Knob{"k2", 0.01, 5, [](Params& p, double v) { p.sliding.k2 = v; }};
  auto k3 = Knob{"k3", 1.01, 2, [](Params& p, double v) { p.sliding.k3 = v; }};
  switch (kind) {
    case ControllerKind::kSmc:
      k = {alpha1, k1};
      break;
    case ControllerKind::kFitsmc:
      k = {alpha1, alpha2, k1, k2, k3};
      break;
    case ControllerKind::kAfitsmc:
    case ControllerKind::kAfitsmcPaper:
      k = {alpha1,
           alpha2,
           k3,
           {"eta", 0.1, 50,
            [](Params& p, double v) {
              p.sliding.adapt_k1.rate = v;
              p.sliding.adapt_k2.rate = v;
            }},
           {"k1_max", 0.2, 20,
            [](Params& p, double v) {
              p.sliding.adapt_k1.gain_max = v;
              p.sliding.adapt_k1.initial_gain = std::min(p.sliding.adapt_k1.initial_gain, v);
              p.sliding.wearable_k1_initial = std::min(p.sliding.wearable_k1_initial, v);
            }},
           {"k2_max", 0.2, 10, [](Params& p, double v) {
              p.sliding.adapt_k2.gain_max = v;
              p.sliding.adapt_k2.initial_gain = std::min(p.sliding.adapt_k2.initial_gain, v);
              p.sliding.wearable_k2_initial = std::min(p.sliding.wearable_k2_initial, v);
            }}};
      break;
    case ControllerKind::kPassivity:
      k = {{"lambda", 1, 30, [](Params& p, double v) { p.passivity.lambda = v; }},
           {"kd", 0.3, 10, [](Params& p, double v) { p.passivity.damping = v; }},
           {"virtual_damping", 0.05, 3,
            [](Params& p, double v) { p.passivity.virtual_damping.setConstant(v); }}};
      break;
    case ControllerKind::kAfsmc:
      k = {{"lambda", 0.05, 10, [](Params& p, double v) { p.afsmc.lambda = v; }},
           {"phi", 0.02, 2, [](Params& p, double v) { p.afsmc.boundary_layer_nm = v; }},
           {"rate_gain", 0.05, 20, [](Params& p, double v) { p.afsmc.rate_gain = v; }},
           {"rate_approximator", 0.1, 50,
            [](Params& p, double v) { p.afsmc.rate_approximator = v; }}};
      break;
    case ControllerKind::kAdmittance:
      k = {{"kp", 3, 100, [](Params& p, double v) { p.admittance.stiffness = v; }},
           {"kd", 0.3, 10, [](Params& p, double v) { p.admittance.damping = v; }},
           {"virtual_damping", 0.05, 3,
            [](Params& p, double v) { p.admittance.virtual_damping.setConstant(v); }}};
      break;
    case ControllerKind::kGravity:
      break;  // nothing to tune
  }
  return k;
}

}  // namespace

double TuneObjective(const Metrics& m) {
  return m.ise + 1e-5 * m.chatter;
}

TuneResult Tune(const Scenario& tuning, ControllerKind controller, int budget, std::uint64_t seed) {
  RunOptions options;
  options.controller = controller;
  options.study_limits = true;
  options.keep_samples = false;
  return TuneWith(controller, budget, seed, [&](const Params& params) {
    RunOptions candidate = options;
    candidate.params = params;
    const RunResult r = RunInProcess(tuning, candidate);
    return TuneScore{0,
                     r.finite ? TuneObjective(r.metrics) : std::numeric_limits<double>::infinity()};
  });
}

TuneResult TuneWith(ControllerKind controller, int budget, std::uint64_t seed,
                    const TuneEvaluation& evaluate) {
  TuneResult best;
  best.controller = controller;
  TuneScore best_score = evaluate(Params{});
  best.default_objective = best_score.objective;
  best.default_trips = best_score.trips;
  best.evaluations = 1;
  const std::vector<Knob> knobs = KnobsFor(controller);
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> best_values(knobs.size(), std::nan(""));
  for (int e = 1; e < budget && !knobs.empty(); ++e) {
    Params candidate{};
    std::vector<double> values;
    for (const Knob& knob : knobs) {
      const double v = knob.low * std::pow(knob.high / knob.low, unit(random));
      knob.set(candidate, v);
      values.push_back(v);
    }
    const TuneScore score = evaluate(candidate);
    ++best.evaluations;
    if (score.BetterThan(best_score)) {
      best_score = score;
      best.params = candidate;
      best_values = values;
    }
  }
  best.objective = best_score.objective;
  best.trips = best_score.trips;
  for (std::size_t i = 0; i < knobs.size(); ++i) {
    best.gains.emplace_back(knobs[i].name, best_values[i]);  // NaN: the defaults stayed best
  }
  return best;
}

}  // namespace exo::study
