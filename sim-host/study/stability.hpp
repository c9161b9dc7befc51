// SPDX-License-Identifier: MIT
// Stability of the coupled system (issue 31, docs/results.md "Stability of the coupled system"):
// the device, the cuff, the hand and a controller linearised at a case's start pose, as one
// discrete closed loop at the control period, and its eigenvalues.
//
//   plant       the truth model (plant.hpp) with its Coulomb friction left out, linearised by
//               central differences of the plant's own RK4 step over one tick about the pose held
//               by its true gravity torque: x(k+1) = A x(k) + B tau(k), x = (q, q', x_h, x_h')
//   measurement y(k) = (q, q', f_c) at t(k): the replies' position and velocity, the sensor's
//               force (no filter in the plant's sensor; quantisation left out)
//   delay       the command computed in tick k goes out in tick k+1's poll and is held over
//               [t(k+1), t(k+2)): tau(k) = u(k-1), one tick of pure delay on top of the hold
//   controller  its linear part about (q0, q' = 0, f_c = 0), written from its parameter struct:
//               the acceleration estimator, the fractional operators as their parallel sections,
//               the model terms (G'(q0), M(q0)), sat(s / phi) as K / phi with the gains at their
//               initial values; Coulomb compensation left out with the plant's Coulomb friction.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <string>
#include <utility>
#include <vector>

#include "exo/control/controller.hpp"
#include "exo/scenario/scenario.hpp"

namespace exo::study {

// x(k+1) = a x(k) + b u(k), y(k) = c x(k).
struct DiscretePlant {
  Eigen::MatrixXd a, b, c;
};

// x(k+1) = a x(k) + b y(k), u(k) = c x(k) + d y(k).
struct LinearController {
  Eigen::MatrixXd a, b, c, d;
};

// The closed loop's state matrix: plant, `delay_ticks` ticks of pure delay on the command (0 or
// more), controller. State: plant, delay line (oldest first), controller.
Eigen::MatrixXd ClosedLoopMatrix(const DiscretePlant& plant, const LinearController& controller,
                                 int delay_ticks);

// Exact discretisation with a zero-order hold: a_d = e^(A T), b_d = int_0^T e^(A t) dt B.
DiscretePlant DiscretiseZoh(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                            const Eigen::MatrixXd& c, double period_s);

struct Mode {
  std::complex<double> z;
  double damping_ratio = 1;  // of s = ln(z) / T: -Re(s) / |s|; 1 for z = 0
  double frequency_hz = 0;   // |Im(s)| / 2 pi
};

Mode ModeOf(std::complex<double> z, double period_s);

struct StabilityResult {
  std::string controller;
  // "full": the whole law; "partial": a part left out (`note` says which); "none": not
  // linearised (`note` says why), no eigenvalues.
  std::string linearised = "none";
  std::string note;
  std::vector<Mode> modes;  // every eigenvalue of the closed loop
  bool stable = false;      // every |z| < 1 (modes within kNeutral of z = 1 excepted, see below)
  double spectral_radius = 0;
  double min_damping_ratio = 1;  // least over the modes
  double frequency_hz = 0;       // of that mode
  int neutral_modes = 0;         // |z - 1| < kNeutral: a free position (no spring, no gravity)
  // Of the unstable modes: a real z > 1 is a drift (a divergence without oscillation), a complex
  // pair or a real z <= -1 an oscillation.
  bool drift = false, oscillation = false;
  // The least damped oscillatory mode (complex pair): its damping ratio and frequency (1, 0 if
  // none).
  double oscillation_damping_ratio = 1, oscillation_frequency_hz = 0;
  // The least damped mode's shape: |dq_j| of its eigenvector, scaled to the largest 1 (the first
  // five states of the closed loop are the joint positions).
  std::vector<double> mode_q;
};

inline constexpr double kNeutral = 1e-9;

// The modes' summary of a closed-loop matrix.
StabilityResult Analyse(const Eigen::MatrixXd& closed_loop, double period_s);

// The plant of a scenario linearised at its start pose (Coulomb friction left out).
DiscretePlant LinearisePlant(const Scenario& scenario, double period_s, int substeps = 10);

// The controller's linear part (empty matrices and `note` if it has none). `linearised` gets
// "full", "partial" or "none".
LinearController LineariseController(control::ControllerKind kind,
                                     const control::ControllerParams<double, 5>& params,
                                     const Eigen::Matrix<double, 5, 1>& q0, double period_s,
                                     std::string* linearised, std::string* note);

// The whole analysis of one case and controller, with the loop's period and delay.
StabilityResult AnalyseStability(const Scenario& scenario, control::ControllerKind kind,
                                 const control::ControllerParams<double, 5>& params = {});

// {"stable": ..., "min_damping_ratio": ..., "frequency_hz": ..., ...}; with `modes`, every
// eigenvalue as [re, im].
std::string StabilityJson(const StabilityResult& result, bool modes);

// `exo-study stability`: one case (DIR/stability.json, a line per controller on stdout), or the
// cases of a sweep's shard (DIR/stability-shard-K-of-N.jsonl) and their merge (DIR/stability.jsonl,
// DIR/summary.md, DIR/stability_damping.png; with the sweep's cases.jsonl, the confusion matrix
// against its trips).
struct StabilityShardOptions {
  std::string sweep_path, out_dir;
  std::size_t shard = 0, shards = 1;
  // The analysed controllers: the sweep's, or these.
  std::vector<control::ControllerKind> controllers;
  control::ControllerParams<double, 5> params{};
};
std::string RunStabilityShard(const StabilityShardOptions& options);

struct StabilityMergeOptions {
  std::string out_dir;
  std::vector<std::string> shard_paths;
  std::string trips_path;  // a sweep's cases.jsonl (optional)
  bool plots = true;
};
void MergeStability(const StabilityMergeOptions& options);

// Appends the analysis's section to a summary.md: per controller the unstable cases, and if the
// case lines' runs carry a "trip" (a sweep's), the confusion matrix against the trips; the plot
// OUT_DIR/stability_damping.png of the least damping ratio against the cuff's damping. Lines
// whose runs have no "stability" object add nothing.
void AppendStabilitySection(const std::string& summary_path, const std::string& out_dir,
                            const std::string& sweep, const std::vector<std::string>& case_lines,
                            bool plots);

// The trip margin read from a population, out of sample: the margin on the least oscillatory
// damping ratio ("oscillating with zeta < margin" predicts a trip) chosen on one half of the cases
// (even or odd index) and judged on the other. The choice: over -0.30 to 0 in steps of 0.01, the
// margin whose worse class (the share of the trips predicted, of the runs without one predicted)
// is best, the margin nearest zero among equals.
struct MarginSample {
  std::size_t index = 0;     // the case's
  double damping_ratio = 1;  // the least damped oscillatory mode's (1: none)
  bool tripped = false;
};
struct ClassShares {
  std::size_t trips_predicted = 0, trips = 0, quiet_predicted = 0, quiet = 0;
};
struct MarginChoice {
  double margin = 0;     // chosen on this half
  ClassShares chosen;    // on the half it was chosen on
  ClassShares held_out;  // on the other half
};
ClassShares SharesAt(const std::vector<MarginSample>& samples, double margin, int parity);
MarginChoice ChooseTripMargin(const std::vector<MarginSample>& samples, int parity);

// The Wilson score interval of a binomial share k / n at 95 % (z = 1.96): [low, high].
std::pair<double, double> WilsonInterval(std::size_t k, std::size_t n);

}  // namespace exo::study
