// SPDX-License-Identifier: MIT
// The virtual walls each controller renders (issue 32, point 4; docs/results.md "The virtual walls
// each controller renders"): the stiffest wall k [N m/rad] (the wall's damping b and width w as
// the device's, soft_limits.hpp) that the closed loop renders without an oscillation above the
// criterion's threshold, found by bisection on a log scale, beside the device's own k.
//
// The experiment: the scenario's pose at rest with one joint at its nearer soft edge and the
// other four held in narrow walls of their own (the same k); the hand pushes that joint into the
// wall with a steady push and then a short pulse on top; from 1 s after the pulse every joint's
// velocity is cut into windows, and the run oscillates when some joint's last window's
// peak-to-peak is above a threshold and not decaying against the one before, or when the device
// trips on anything but the hard range (a wall too soft for the push). Joint 5 the hand cannot
// push: it is released from inside its wall instead, a different experiment reported apart.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "closed_loop.hpp"
#include "exo/scenario/scenario.hpp"

namespace exo::study {

// The oscillation detector, on one joint's velocity sampled every dt [rad/s].
struct OscillationCriterion {
  double window_s = 0.5;  // each window's length [s]
  int windows = 4;        // the windows at the end of the signal that are judged
  // Above this peak-to-peak in the last window a ringing is felt: 0.05 rad/s is a 1.6 mrad (0.5
  // mm at a 0.3 m lever) oscillation at 5 Hz. It is a threshold on the plant's truth: the motor's
  // velocity reply (MIT, 12 bits over +-50 rad/s, 0.0244 rad/s a step) toggling by +-2 steps is
  // 0.098 rad/s peak-to-peak, above it (test). A limit cycle below it passes [rad/s].
  double threshold_rad_s = 0.05;
  // Not decaying: the last window keeps more than this share of the peak-to-peak of the window
  // before it. A ringing that loses 10 % or more per half second (a damping ratio of 0.0067 or
  // more at 5 Hz: exp(-2 pi 0.0067 5 0.5) = 0.9) decays; a limit cycle keeps 100 %, a growing
  // oscillation more. Against the first window instead, a limit cycle that outlives a larger
  // transient passed (measured: admittance, joint 1 on s1 at 1 000 N m/rad, 5.05, 1.25, 0.92,
  // 0.89 rad/s).
  // The same share is asked of the windows' mean ratio, (last / first)^(1 / (windows - 1)): a
  // ringing decays from every window to the next, a limit cycle only now and then. With the last
  // pair alone AFSMC's limit cycle on s2, joint 3 passed (1.69, 1.55, 1.58, 1.35 rad/s: 0.85 at
  // the end, 0.93 on average).
  double decay_ratio = 0.9;
};

struct OscillationFigures {
  std::vector<double> peak_to_peak_rad_s;  // per window, oldest first
  double ratio = 0;                        // last / the window before it
  double mean_ratio = 0;                   // (last / first)^(1 / (windows - 1)); 1 with one
  bool oscillating = false;
};

// Judges the last `windows` windows of `signal`; a signal shorter than that is judged on what it
// has (a single window cannot decay: its ratio is 1). A non-finite sample oscillates. Throws
// std::invalid_argument unless dt_s and the window are finite and positive.
OscillationFigures DetectOscillation(const std::vector<double>& signal, double dt_s,
                                     const OscillationCriterion& criterion);

// Every joint's velocity judged, the worst reported: an oscillating joint before a quiet one,
// then the larger last window's peak-to-peak. joints[j] is joint j's velocity every dt [rad/s].
struct JointsOscillation {
  OscillationFigures figures;  // the worst joint's
  int joint = -1;              // 0-based; -1 with no joints
};
JointsOscillation DetectOscillationAnyJoint(const std::vector<std::vector<double>>& joints,
                                            double dt_s, const OscillationCriterion& criterion);

// The largest x in [low, high] with stable(x), by bisection on log x until high / low <= 1 +
// tolerance, assuming stable(x) holds below some threshold and fails above it.
struct LogBisection {
  double low = 1, high = 1e4;
  double tolerance = 0.05;  // relative
};
struct BisectionResult {
  double value = 0;  // the largest stable x found; 0 if stable(low) fails
  bool stable_at_low = false, stable_at_high = false;
  int iterations = 0;   // midpoints evaluated
  int evaluations = 0;  // calls of stable(), the ends included
};
BisectionResult BisectLog(const std::function<bool(double)>& stable, const LogBisection& search);

struct WallOptions {
  // The steady push: the joint torque the hand's force asks of the pushed joint, J_j . f = push,
  // with f along J_j (the cuff's direction of motion for that joint). At the device's k = 20 N
  // m/rad, 2 N m is 0.1 rad deep, inside the 0.25 rad between the soft edge and the hard range
  // [N m].
  double push_nm = 2;
  double push_start_s = 0.5;
  // The excitation: the push doubled for pulse_s from pulse_start_s [N m, s].
  double pulse_nm = 2;
  double pulse_start_s = 1.5;
  double pulse_s = 0.05;
  double duration_s = 4.5;  // the criterion's windows end here
  // The other joints' soft range during the run: their start +- pin_rad [rad].
  double pin_rad = 0.005;
  // A joint the hand cannot push (joint 5) starts this deep in its wall, at rest, and is released:
  // the wall's width w, where its damping is full. Its wall asks k * 0.05 rad of the interaction
  // (15 N m, an AK60-6's peak, at k = 300 N m/rad); the force-feedback laws track that through
  // the cuff force's error rather than command it: WallRun::max_torque_nm says what the actuator
  // applied (3.2-5.3 N m at k_max on s1-s3, docs/results.md) [rad].
  double start_depth_rad = 0.05;
  OscillationCriterion criterion{};
  LogBisection search{};
  bool verbose = false;  // every run of the search on stderr
  app::DeviceDescription device{};
};

// One run at one wall stiffness.
struct WallRun {
  double stiffness_nm_rad = 0;
  OscillationFigures figures;  // the worst joint's (DetectOscillationAnyJoint)
  int judged_joint = -1;       // that joint, 0-based
  bool tripped = false;
  std::string fault = "none";  // the cause of a trip
  int fault_joint = -1;
  double fault_s = -1;       // when it tripped [s]
  double depth_rad = 0;      // the pushed joint's mean depth in the wall over the judged windows
  double max_depth_rad = 0;  // its deepest point over the run
  // Its farthest point outside the wall (negative depth) over the run [rad]: past the wall's
  // margin to the hard range on the other side, a runaway across the range, not a ringing.
  double min_depth_rad = 0;
  double max_torque_nm = 0;  // the largest |torque| the pushed joint's actuator applied
  bool released = false;     // the hand could not push: the joint was released inside its wall
  // Released, it crossed its range: past the soft edge opposite the wall it was released from.
  bool crossed_range = false;
  // figures.oscillating, a trip on anything but the hard range, or a release that crossed the range
  bool oscillating = false;
};

WallRun RunWall(const Scenario& scenario, control::ControllerKind controller, int joint,
                double stiffness_nm_rad, const WallOptions& options);

struct WallResult {
  std::string controller;
  control::ControllerKind kind = control::ControllerKind::kAfitsmc;
  int joint = 0;            // 0-based
  double edge_rad = 0;      // the soft edge pushed into
  double margin_rad = 0;    // from the edge to the hard range beyond it
  double lever_m = 0;       // |J_j| at the pose: the cuff's speed per joint speed [m/rad]
  double k_max_nm_rad = 0;  // the stiffest wall without an oscillation over the threshold
  BisectionResult search;
  WallRun at_device_k;  // the run at the device's k
  WallRun at_k_max;     // the run at k_max (its figures)
  WallRun above_k_max;  // the first unstable run above k_max (if the search found one)
  // The same experiment with the wall off (k = 0): an oscillation here is not the wall's.
  WallRun without_wall;
  // Stable at the device's k with the device's limits: false when device_trip is set.
  bool stable_at_device_k = false;
  // The paper's sliding-mode gains trip the device's speed limit before any push, wall or not:
  // then every run is made again with WallsStudyDevice(), and this names the device's trip.
  std::string device_trip;
  double seconds = 0;  // wall time of this controller and joint
};

// StudyDevice() (no speed, saturation or torque-rate check, the range out to what the replies
// encode) with the device's walls: where the paper's gains get a wall figure at all. With the
// device's range they trip the hard range on joint 5 before the push instead. Their margin to the
// hard range, and so "too soft" and "runaway", are against the encodable range.
app::DeviceDescription WallsStudyDevice(const app::DeviceDescription& device);

WallResult MeasureWall(const Scenario& scenario, control::ControllerKind controller, int joint,
                       const WallOptions& options);

// Below this k the push's static depth reaches half the way to the hard range, where the search
// counts the hard range as a wall too soft for the push: 2 push / margin [N m/rad] (16 at the
// device's 0.25 rad margin and a 2 N m push). The pulse doubles the push for 50 ms, so hard-range
// trips between this and twice it may be the pulse's overshoot: they count as oscillations.
double TooSoftBelow(const WallResult& result, const WallOptions& options);

// One cell of walls.md: k_max with its qualifiers ("too soft for the push", "oscillates without
// a wall", "runaway", "released"), and the run at the device's k with its last-window ratio.
std::string WallCell(const WallResult& result, const WallOptions& options);

// The controllers the device ships with (afitsmc, passivity, admittance, gravity).
bool IsShipped(control::ControllerKind controller);
// Exit status of `exo-study walls`: 1 if the device's wall oscillates for a shipped controller, or
// one trips before the push with the device's limits.
int WallsExitStatus(const std::vector<WallResult>& results);

void WriteWallsJson(const std::string& path, const std::string& scenario,
                    const std::vector<WallResult>& results, const WallOptions& options);
void WriteWallsTable(const std::string& path, const std::string& scenario,
                     const std::vector<WallResult>& results, const WallOptions& options);

}  // namespace exo::study
