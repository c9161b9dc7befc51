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
#include <vector>

#include "exo/control/controller.hpp"
#include "exo/scenario/scenario.hpp"

namespace exo::study {

// x(k+1) = a x(k) + b u(k), y(k) = c x(k); LinearisePlant's also `b_force`, the input of the
// hand's voluntary force [per N, base frame], held over the tick as the torques are.
struct DiscretePlant {
  Eigen::MatrixXd a, b, c, b_force;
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
  // Of the least damped oscillatory mode, if it is unstable: its growth rate ln|z| / T [1/s], and
  // the Coulomb friction the linearisation leaves out, as a describing function (below): the
  // amplitude of the mode's fastest joint velocity below which the friction holds it [rad/s]
  // (0: it grows from rest; -1: no unstable oscillation).
  double growth_per_s = 0;
  double friction_threshold_rad_s = -1;
  double initial_amplitude_rad_s = 0;  // that amplitude in the case's start (speeds and push)
  // That mode's eigenvalue and right eigenvector (closed-loop state), for the above.
  std::complex<double> oscillation_z;
  Eigen::VectorXcd oscillation_vector;
};

inline constexpr double kNeutral = 1e-9;

// The modes' summary of a closed-loop matrix.
StabilityResult Analyse(const Eigen::MatrixXd& closed_loop, double period_s);

// The plant of a scenario linearised at its start pose (Coulomb friction left out).
DiscretePlant LinearisePlant(const Scenario& scenario, double period_s, int substeps = 10);

// The equivalent viscous damping of tau = F tanh(q' / w) for q' = V sin(wt), its describing
// function [N m s/rad]: F / w for V << w, 4 F / (pi V) for V >> w.
double CoulombEquivalentDamping(double coulomb_nm, double width_rad_s, double amplitude_rad_s);

// Coulomb friction against an unstable oscillation (docs/results.md, "Stability of the coupled
// system"): the net friction of each joint (the plant's less a law's compensation, each
// F_j tanh(q'_j / w_j)), as the viscous damping of its describing function at the mode's joint
// velocities, moves ln|z| by its first-order sensitivity to each joint's damping (left and right
// eigenvectors; the damping acts on the plant's input, as the friction does). `threshold_rad_s`:
// the amplitude of the mode's fastest joint velocity at which the friction just holds it [rad/s];
// smaller oscillations decay, larger ones grow (an unstable limit cycle: the friction's damping
// falls as 1/V); 0 if the friction cannot hold it at any amplitude, kHeldEverywhere if it holds
// it up to that. `initial_rad_s`: the same amplitude of the mode in the case's start: the
// projection of `initial_state` (closed-loop state) on it, and of a step input that adds
// `step_per_tick` to the state in every tick from the start (the hand's push at t = 0).
struct JointFriction {
  double coulomb_nm = 0, width_rad_s = 0.02;
};
struct FrictionInputs {
  std::vector<JointFriction> plant, compensation;  // per joint
  Eigen::VectorXd initial_state, step_per_tick;    // closed-loop state
};
struct FrictionVerdict {
  double threshold_rad_s = -1, initial_rad_s = 0;
};
inline constexpr double kHeldEverywhere = 100;
// `modes`: Analyse's result for `closed_loop`, with an unstable oscillation_z.
FrictionVerdict FrictionAgainstOscillation(const Eigen::MatrixXd& closed_loop,
                                           const Eigen::MatrixXd& plant_b,
                                           const StabilityResult& modes,
                                           const FrictionInputs& inputs);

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

}  // namespace exo::study
