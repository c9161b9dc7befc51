// SPDX-License-Identifier: MIT
// Population sweeps (docs/results.md, "Population sweep"): a sweep file names base scenarios,
// controllers and distributions or grids of the plant's and the human's parameters; case i is a
// pure function of (file, i), so shards of a sweep can run anywhere (GNU parallel, a Slurm array)
// and merge into the same bytes as one process.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "closed_loop.hpp"
#include "exo/scenario/scenario.hpp"
#include "tuner.hpp"

namespace exo::study {

// A bad sweep file ("FILE:LINE: message") or bad shards ("FILE:LINE: ..." or "case N: ...").
struct SweepError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Distribution {
  enum class Kind : std::uint8_t { kValue, kUniform, kLogUniform, kNormal, kGrid };
  Kind kind = Kind::kValue;
  double a = 0, b = 0;       // value: a; uniform, log_uniform: [a, b]; normal: mean a, deviation b
  double low = 0, high = 0;  // normal: clamped to [low, high] (the parameter's range by default)
  std::vector<double> grid;
};

struct SweepParameter {
  int id = 0;  // index into SweepParameterNames()
  Distribution distribution;
};

// The parameters a sweep can vary, in the order cases draw them. Names ending in _scale multiply
// the base scenario's value (every joint's, or every force term's); the others replace it.
const std::vector<std::string>& SweepParameterNames();

struct Sweep {
  std::string name;
  std::string description;
  std::string file;
  std::string fingerprint;  // FNV-1a 64 of the sweep file's and its scenarios' text, hex
  std::vector<Scenario> scenarios;
  std::vector<control::ControllerKind> controllers;
  std::size_t count = 0;
  std::uint64_t seed = 0;
  double duration_s = 0;  // > 0: every case lasts this long instead of its scenario
  std::vector<SweepParameter> parameters;  // in SweepParameterNames() order
  // `apparent_mass = true`: each case's apparent mass at its start pose, every controller and the
  // unpowered device (feel.hpp's cheap multisine), in its shard line and the summary.
  bool apparent_mass = false;
};

// Throws SweepError("FILE:LINE: message"); scenario paths are relative to the sweep file.
Sweep LoadSweep(const std::string& path);

struct SweepCase {
  std::size_t index = 0;
  int base = 0;                // index into Sweep::scenarios
  std::vector<double> values;  // one per Sweep::parameters
  Scenario scenario;           // the base scenario with the values applied
};

SweepCase MakeCase(const Sweep& sweep, std::size_t index);

// One controller on one case: with the device's limits; a run that trips is run again with the
// study's limits for its metrics, and the trip is kept.
struct CaseRun {
  control::ControllerKind controller{};
  Metrics metrics;
  bool finite = true;
  double max_command_nm = 0;
  long trip_tick = -1;  // with the device's limits (-1: none)
  app::FaultCause trip_cause = app::FaultCause::kNone;
  int trip_joint = -1;
  long study_fault_tick = -1;  // the rerun's own fault, if it had one
  // The closed loop linearised at the case's start pose (stability.hpp), as its JSON object; a
  // shard's runs have it, the tuner's do not.
  std::string stability_json;
  // With the sweep's apparent_mass: feel.hpp's ApparentMassJson at the case's start pose.
  std::string apparent_mass_json;
};

CaseRun RunCase(const Scenario& scenario, control::ControllerKind controller,
                const control::ControllerParams<double, 5>& params = {});

// The case's JSON line (no newline): its index, base scenario, parameters and every run; the
// unpowered device's apparent mass if given (a sweep with apparent_mass).
std::string CaseJson(const Sweep& sweep, const SweepCase& sweep_case,
                     const std::vector<CaseRun>& runs, const std::string& unpowered_mass_json = {});

// The options a study command can run a law with instead of its parameters' own (below 0: the
// parameters' own; a cutoff of 0 is the low-pass off, which today is also the parameters' own).
// Applied the same way everywhere, so that a case rerun with `sweep --case` or analysed with
// `stability` is the law its sweep ran (`run` offers the force cutoff only; `stability` the
// inertia factor and the cutoff: the passivity layer and the oscillation monitor have no linear
// part).
struct LawOptions {
  // The shared feed-forward's inertia_factor and the wearable afitsmc's own.
  double inertia_factor = -1;
  // The force low-pass's cutoff, Hz: every law's and the wearable law's own (docs/control.md).
  double force_cutoff_hz = -1;
  // False: the wearable afitsmc without its passivity layer (port_tank.hpp), the law as the
  // stability analysis linearises it (the layer acts only once its tank drains).
  bool passivity_layer = true;
  // False: the wearable afitsmc without its oscillation monitor (oscillation_monitor.hpp), which
  // widens the boundary layer only while s oscillates, so the linearisation cannot see it either.
  bool oscillation_monitor = true;
  bool IsDefault() const {
    return inertia_factor < 0 && force_cutoff_hz < 0 && passivity_layer && oscillation_monitor;
  }
};

inline void ApplyLawOptions(const LawOptions& law, control::ControllerParams<double, 5>* params) {
  if (law.inertia_factor >= 0) {
    params->feedforward.inertia_factor = law.inertia_factor;
    params->sliding.wearable_inertia_factor = law.inertia_factor;
  }
  if (law.force_cutoff_hz >= 0) {
    params->feedforward.force_cutoff_hz = law.force_cutoff_hz;
    params->sliding.wearable_force_cutoff_hz = law.force_cutoff_hz;
  }
  params->sliding.port.enabled = params->sliding.port.enabled && law.passivity_layer;
  params->sliding.oscillation_monitor =
      params->sliding.oscillation_monitor && law.oscillation_monitor;
}

struct ShardOptions {
  std::string sweep_path;
  std::string out_dir;
  std::size_t shard = 0, shards = 1;  // cases shard, shard + shards, ...
  int threads = 1;
  // Written in the header, so that shards of different laws do not merge.
  LawOptions law;
};

// Writes OUT/shard-K-of-N.jsonl (a header line, then one line per case in index order) through a
// .partial file, so that a shard's file exists only once it is complete. Returns its path.
std::string RunShard(const ShardOptions& options);
std::string ShardFileName(std::size_t shard, std::size_t shards);

struct MergeOptions {
  std::string out_dir;
  std::vector<std::string> shard_paths;
  bool plots = true;
};

// Checks that the shards are of one sweep and hold every case exactly once (SweepError naming
// the file and line, or the cases, otherwise); writes OUT/cases.jsonl, OUT/summary.md and plots.
void MergeShards(const MergeOptions& options);

// Objectives over a sweep's cases for the tuner: "STAT:METRIC", STAT one of median, mean, p95,
// worst; METRIC one of ise, rms_force, peak_force, chatter, vibration.
struct SweepObjective {
  enum class Stat : std::uint8_t { kMedian, kMean, kP95, kWorst } stat = Stat::kP95;
  std::string metric = "ise";
};
SweepObjective ParseSweepObjective(const std::string& text);  // throws SweepError
double MetricOf(const Metrics& metrics, const std::string& metric);
double Statistic(std::vector<double> values, SweepObjective::Stat stat);
// Linear-interpolation quantile (p in [0, 1]) of `sorted`; +inf anywhere above stays +inf.
double Quantile(const std::vector<double>& sorted, double p);

// The fairness tuner (tuner.hpp) on every case of a sweep: a candidate's score is its number of
// trips, then `objective` over the cases; the same budget for every controller.
TuneResult TuneOnSweep(const Sweep& sweep, control::ControllerKind controller,
                       const SweepObjective& objective, int budget, std::uint64_t seed,
                       int threads);

}  // namespace exo::study
