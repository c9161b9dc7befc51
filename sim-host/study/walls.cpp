// SPDX-License-Identifier: MIT
#include "walls.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "exo/model/dynamics.hpp"
#include "transparency.hpp"

namespace exo::study {

OscillationFigures DetectOscillation(const std::vector<double>& signal, double dt_s,
                                     const OscillationCriterion& criterion) {
  // lround of a non-finite or out-of-range quotient is undefined: refuse it before.
  const double per_window = criterion.window_s / dt_s;
  if (!(std::isfinite(dt_s) && dt_s > 0 && std::isfinite(per_window) && per_window > 0 &&
        per_window < 1e12)) {
    throw std::invalid_argument("DetectOscillation: needs finite dt_s > 0 and window_s > 0");
  }
  OscillationFigures out;
  const auto n = static_cast<std::size_t>(std::max(1L, std::lround(per_window)));
  const std::size_t available = signal.size() / n;
  const std::size_t windows =
      std::min(available, static_cast<std::size_t>(std::max(criterion.windows, 1)));
  if (windows == 0) {
    return out;
  }
  const std::size_t first = signal.size() - windows * n;
  for (std::size_t w = 0; w < windows; ++w) {
    const auto begin = signal.begin() + static_cast<std::ptrdiff_t>(first + w * n);
    const auto [low, high] = std::minmax_element(begin, begin + static_cast<std::ptrdiff_t>(n));
    out.peak_to_peak_rad_s.push_back(*high - *low);
  }
  // Against the window before the last, not the first: a limit cycle that outlives a larger
  // transient keeps its level from window to window while the first window still holds the
  // transient.
  const double previous_p2p = out.peak_to_peak_rad_s[windows >= 2 ? windows - 2 : 0];
  const double last_p2p = out.peak_to_peak_rad_s.back();
  out.ratio = previous_p2p > 0 ? last_p2p / previous_p2p : 1.0;
  // A non-finite signal is the worst oscillation there is.
  const bool finite = std::all_of(signal.begin() + static_cast<std::ptrdiff_t>(first), signal.end(),
                                  [](double x) { return std::isfinite(x); });
  const double first_p2p = out.peak_to_peak_rad_s.front();
  out.mean_ratio = windows >= 2 && first_p2p > 0
                       ? std::pow(last_p2p / first_p2p, 1.0 / static_cast<double>(windows - 1))
                       : 1.0;
  out.oscillating =
      !finite || (last_p2p > criterion.threshold_rad_s &&
                  (out.ratio > criterion.decay_ratio || out.mean_ratio > criterion.decay_ratio));
  return out;
}

JointsOscillation DetectOscillationAnyJoint(const std::vector<std::vector<double>>& joints,
                                            double dt_s, const OscillationCriterion& criterion) {
  JointsOscillation worst;
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const OscillationFigures f = DetectOscillation(joints[j], dt_s, criterion);
    const double last = f.peak_to_peak_rad_s.empty() ? 0.0 : f.peak_to_peak_rad_s.back();
    const double worst_last =
        worst.figures.peak_to_peak_rad_s.empty() ? -1.0 : worst.figures.peak_to_peak_rad_s.back();
    const bool worse = worst.joint < 0 || (f.oscillating && !worst.figures.oscillating) ||
                       (f.oscillating == worst.figures.oscillating && last > worst_last);
    if (worse) {
      worst.figures = f;
      worst.joint = static_cast<int>(j);
    }
  }
  return worst;
}

BisectionResult BisectLog(const std::function<bool(double)>& stable, const LogBisection& search) {
  if (!(search.low > 0 && search.high > search.low && search.tolerance > 0)) {
    throw std::invalid_argument("BisectLog: needs 0 < low < high and tolerance > 0");
  }
  BisectionResult r;
  r.stable_at_low = stable(search.low);
  ++r.evaluations;
  if (!r.stable_at_low) {
    return r;
  }
  r.stable_at_high = stable(search.high);
  ++r.evaluations;
  if (r.stable_at_high) {
    r.value = search.high;
    return r;
  }
  double low = search.low, high = search.high;
  // Bounded: each midpoint halves log(high / low); 64 halvings reach any double's resolution.
  for (int i = 0; i < 64 && high / low > 1 + search.tolerance; ++i) {
    const double mid = std::sqrt(low * high);
    ++r.iterations;
    ++r.evaluations;
    if (stable(mid)) {
      low = mid;
    } else {
      high = mid;
    }
  }
  r.value = low;
  return r;
}

namespace {

// Below this |J_j|^2 [m^2/rad^2] (a 0.1 mm/rad lever) the hand cannot push joint j.
constexpr double kMinLever2 = 1e-8;

// The nearer soft edge of joint j from q, and the sign of a push into it.
double NearerEdge(const app::SoftLimits& walls, int j, double q, double* sign) {
  const double low = walls.low_rad[j], high = walls.high_rad[j];
  const bool to_high = std::abs(high - q) <= std::abs(q - low);
  *sign = to_high ? 1.0 : -1.0;
  return to_high ? high : low;
}

// The pose with joint j at its edge, and the cuff direction of that joint there: J_j [m/rad].
Eigen::Vector3d JointDirection(const Scenario& scenario, int joint) {
  const plant::PlantParams<5> params = MakePlantParams(scenario);
  const auto kin = model::ComputeKinematics(params.chain, scenario.q0);
  return model::ToolJacobian(kin).col(joint);
}

std::vector<ForceTerm> PushTerms(const Eigen::Vector3d& per_nm, const WallOptions& o) {
  std::vector<ForceTerm> terms;
  for (int axis = 0; axis < 3; ++axis) {
    ForceTerm push;
    push.kind = ForceTerm::Kind::kStep;
    push.axis = axis;
    push.amplitude_n = o.push_nm * per_nm[axis];
    push.start_s = o.push_start_s;
    ForceTerm pulse = push;
    pulse.amplitude_n = o.pulse_nm * per_nm[axis];
    pulse.start_s = o.pulse_start_s;
    pulse.end_s = o.pulse_start_s + o.pulse_s;
    terms.push_back(push);
    terms.push_back(pulse);
  }
  return terms;
}

Scenario AtEdge(const Scenario& scenario, int joint, const app::SoftLimits& walls, double* edge,
                double* sign) {
  Scenario s = scenario;
  *edge = NearerEdge(walls, joint, scenario.q0[joint], sign);
  s.q0[joint] = *edge;
  return s;
}

[[gnu::format(printf, 1, 2)]] std::string Format(const char* format, ...) {
  char text[160];
  std::va_list args;
  va_start(args, format);
  std::vsnprintf(text, sizeof text, format, args);
  va_end(args);
  return text;
}

bool TripsBeforePush(const WallRun& run, const WallOptions& options) {
  return run.tripped && run.fault_s >= 0 && run.fault_s < options.push_start_s;
}

}  // namespace

WallRun RunWall(const Scenario& scenario, control::ControllerKind controller, int joint,
                double stiffness_nm_rad, const WallOptions& options) {
  if (joint < 0 || joint >= 5) {
    throw std::invalid_argument("RunWall: joint must be 0-4");
  }
  app::DeviceDescription device = options.device;
  device.walls.stiffness_nm_rad = static_cast<float>(stiffness_nm_rad);
  double edge = 0, sign = 1;
  Scenario s = AtEdge(scenario, joint, device.walls, &edge, &sign);
  // Five joints holding a 3-D cuff point yield to any push through the other four (the null
  // space): the pushed joint leaves the wall and the cuff force returns to zero. The other joints
  // are held in walls of their own, a narrow soft range about their start (docs/results.md).
  for (int i = 0; i < 5; ++i) {
    if (i == joint) continue;
    const auto at = static_cast<float>(s.q0[i]);
    const auto pin = static_cast<float>(options.pin_rad);
    device.walls.low_rad[i] = std::max(device.limits.position_low_rad[i], at - pin);
    device.walls.high_rad[i] = std::min(device.limits.position_high_rad[i], at + pin);
  }
  const Eigen::Vector3d direction = JointDirection(s, joint);
  // f = push J_j / |J_j|^2 asks J_j . f = push of the joint, and nothing along the cuff's other
  // directions that this joint cannot feel.
  const double lever2 = direction.squaredNorm();
  const bool pushable = lever2 > kMinLever2;
  const Eigen::Vector3d per_nm =
      pushable ? Eigen::Vector3d(sign * direction / lever2) : Eigen::Vector3d::Zero();
  if (!pushable) {
    // The hand cannot reach this joint (joint 5: the cuff sits on the pronation axis) and the
    // plant has no joint torque of its own to push with: the joint starts in the wall, as deep at
    // every k, and is released. The wall pushes it out, so this is a release transient, not a
    // contact held against a push (its stored energy k d^2 / 2 grows with k; a fixed push's
    // F^2 / 2k falls).
    s.q0[joint] = edge + sign * options.start_depth_rad;
  }
  const RunResult result =
      RunPush(s, controller, PushTerms(per_nm, options), options.duration_s, device);
  WallRun run;
  run.stiffness_nm_rad = stiffness_nm_rad;
  run.released = !pushable;
  // The loop's period, from the samples (every tick's: RunPush keeps them all).
  const double dt =
      result.samples.size() >= 2 ? result.samples[1].t_s - result.samples[0].t_s : 1e-3;
  std::vector<std::vector<double>> qd(5);
  for (auto& x : qd) x.reserve(result.samples.size());
  const double judged_from =
      options.duration_s - options.criterion.windows * options.criterion.window_s;
  double depth_sum = 0;
  int depth_n = 0;
  for (const Sample& sample : result.samples) {
    const double depth = sign * (sample.q[joint] - edge);
    run.max_depth_rad = std::max(run.max_depth_rad, depth);
    run.min_depth_rad = std::min(run.min_depth_rad, depth);
    run.max_torque_nm = std::max(run.max_torque_nm, std::abs(sample.torque[joint]));
    if (sample.t_s > judged_from) {
      depth_sum += depth;
      ++depth_n;
    }
    for (int i = 0; i < 5; ++i) qd[i].push_back(sample.qd[i]);
  }
  run.depth_rad = depth_n > 0 ? depth_sum / depth_n : 0;
  // Every joint: the push loads the four held joints' walls at the same k as well.
  const JointsOscillation judged = DetectOscillationAnyJoint(qd, dt, options.criterion);
  run.figures = judged.figures;
  run.judged_joint = judged.joint;
  run.tripped = result.fault_tick >= 0 || !result.finite;
  if (run.tripped) {
    run.fault = result.fault_tick >= 0 ? app::FaultCauseName(result.fault_cause) : "not finite";
    run.fault_joint = result.fault_joint;
    run.fault_s = result.fault_tick >= 0 ? static_cast<double>(result.fault_tick) * dt : -1;
  }
  // The hard range reached by the pushed joint on the wall's side is a wall too soft for the
  // push, not an oscillation, while the push's static depth is at least half the way there (a
  // lightly damped contact overshoots up to twice its static depth); a stiffer wall that throws a
  // joint to its hard range oscillates. The 50 ms pulse is left out of the depth: TooSoftBelow
  // states the band it leaves.
  const double margin =
      sign > 0 ? static_cast<double>(options.device.limits.position_high_rad[joint]) - edge
               : edge - static_cast<double>(options.device.limits.position_low_rad[joint]);
  const bool too_soft = result.fault_tick >= 0 &&
                        result.fault_cause == app::FaultCause::kPositionLimit &&
                        result.fault_joint == joint && run.max_depth_rad > 0 &&
                        options.push_nm >= 0.5 * margin * stiffness_nm_rad;
  if (run.released) {
    // The farthest point on the other side: past the opposite soft edge is across the range.
    const double opposite = sign > 0 ? static_cast<double>(device.walls.low_rad[joint])
                                     : static_cast<double>(device.walls.high_rad[joint]);
    run.crossed_range = run.min_depth_rad < -std::abs(edge - opposite);
  }
  run.oscillating = run.tripped ? !too_soft : (run.figures.oscillating || run.crossed_range);
  return run;
}

app::DeviceDescription WallsStudyDevice(const app::DeviceDescription& device) {
  app::DeviceDescription study = StudyDevice(device);
  study.walls = device.walls;
  return study;
}

namespace {

// at_device_k: the run at the device's k if already made with these options, else null.
WallResult MeasureWallWith(const Scenario& scenario, control::ControllerKind controller, int joint,
                           const WallOptions& options, const WallRun* at_device_k) {
  WallResult out;
  out.controller = control::ControllerName(controller);
  out.kind = controller;
  out.joint = joint;
  double sign = 1;
  const Scenario s = AtEdge(scenario, joint, options.device.walls, &out.edge_rad, &sign);
  out.margin_rad =
      sign > 0 ? static_cast<double>(options.device.limits.position_high_rad[joint]) - out.edge_rad
               : out.edge_rad - static_cast<double>(options.device.limits.position_low_rad[joint]);
  out.lever_m = JointDirection(s, joint).norm();
  std::vector<WallRun> runs;
  out.search = BisectLog(
      [&](double k) {
        runs.push_back(RunWall(scenario, controller, joint, k, options));
        if (options.verbose) {
          const WallRun& r = runs.back();
          std::fprintf(stderr, "walls:   %s joint %d k %.4g: %s, p-p", out.controller.c_str(),
                       joint + 1, k, r.oscillating ? "oscillating" : "stable");
          for (const double p : r.figures.peak_to_peak_rad_s) std::fprintf(stderr, " %.3g", p);
          std::fprintf(stderr, " rad/s (joint %d), ratio %.3g, depth %.3g rad, fault %s\n",
                       r.judged_joint + 1, r.figures.ratio, r.depth_rad, r.fault.c_str());
        }
        return !runs.back().oscillating;
      },
      options.search);
  out.k_max_nm_rad = out.search.value;
  const double device_k = options.device.walls.stiffness_nm_rad;
  out.at_device_k = at_device_k != nullptr
                        ? *at_device_k
                        : RunWall(scenario, controller, joint, device_k, options);
  out.stable_at_device_k = !out.at_device_k.oscillating;
  out.without_wall = RunWall(scenario, controller, joint, 0, options);
  for (const WallRun& r : runs) {
    if (r.stiffness_nm_rad == out.k_max_nm_rad) out.at_k_max = r;
    if (r.oscillating && r.stiffness_nm_rad > out.k_max_nm_rad &&
        (out.above_k_max.stiffness_nm_rad == 0 ||
         r.stiffness_nm_rad < out.above_k_max.stiffness_nm_rad)) {
      out.above_k_max = r;
    }
  }
  return out;
}

}  // namespace

WallResult MeasureWall(const Scenario& scenario, control::ControllerKind controller, int joint,
                       const WallOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const WallRun at_device_k =
      RunWall(scenario, controller, joint, options.device.walls.stiffness_nm_rad, options);
  if (!TripsBeforePush(at_device_k, options)) {
    WallResult out = MeasureWallWith(scenario, controller, joint, options, &at_device_k);
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
  }
  // As the paper's runs (StudyDevice()): the gains cannot run on the device's limits at all, so
  // the wall is what is left to measure with the motion checks off.
  WallOptions study = options;
  study.device = WallsStudyDevice(options.device);
  WallResult out = MeasureWallWith(scenario, controller, joint, study, nullptr);
  out.device_trip =
      at_device_k.fault +
      (at_device_k.fault_joint >= 0 ? Format(", joint %d", at_device_k.fault_joint + 1)
                                    : std::string()) +
      Format(", at %.3g s", at_device_k.fault_s);
  out.stable_at_device_k = false;  // on the device it tripped
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

double TooSoftBelow(const WallResult& result, const WallOptions& options) {
  return result.margin_rad > 0 ? 2 * options.push_nm / result.margin_rad : 0.0;
}

namespace {

// Out of the wall by more than the margin to the hard range: it crossed the range.
bool RanAway(const WallRun& run, double margin_rad) {
  return run.oscillating && !run.tripped && run.min_depth_rad < -margin_rad;
}

}  // namespace

std::string WallCell(const WallResult& r, const WallOptions& o) {
  const WallRun& d = r.at_device_k;
  const std::string limits = r.device_trip.empty() ? "" : " [study limits]";
  if (TripsBeforePush(d, o)) {
    // With the study's limits too, it trips on what they keep (the cuff force, the hard range).
    return "trips before the push (" + d.fault + Format(", %.3g s)", d.fault_s) + limits;
  }
  if (r.without_wall.oscillating) {
    // Not the wall's: the same experiment without any wall oscillates.
    const auto& p = r.without_wall.figures.peak_to_peak_rad_s;
    return Format("oscillates without a wall (%.3g rad/s p-p", p.empty() ? 0.0 : p.back()) +
           Format(", joint %d)", r.without_wall.judged_joint + 1) + limits;
  }
  std::string cell;
  if (!r.search.stable_at_low) {
    cell = Format("< %.4g", o.search.low);
  } else if (r.k_max_nm_rad <= TooSoftBelow(r, o)) {
    cell = Format("too soft for the push (k <= %.3g)", TooSoftBelow(r, o));
  } else {
    cell = (r.search.stable_at_high ? ">= " : "") + Format("%.4g", r.k_max_nm_rad);
  }
  const double device_k = o.device.walls.stiffness_nm_rad;
  if (!d.oscillating) {
    cell += Format(" (stable at %.4g, ratio %.2f)", device_k, d.figures.ratio);
  } else if (RanAway(d, r.margin_rad) || d.crossed_range) {
    cell += Format(" (RUNAWAY across the range at %.4g)", device_k);
  } else {
    cell += Format(" (OSCILLATES at %.4g, joint %d)", device_k, d.judged_joint + 1);
  }
  if (d.released) cell += ", released";
  return cell + limits;
}

bool IsShipped(control::ControllerKind controller) {
  using K = control::ControllerKind;
  return controller == K::kAfitsmc || controller == K::kPassivity || controller == K::kAdmittance ||
         controller == K::kGravity;
}

int WallsExitStatus(const std::vector<WallResult>& results) {
  for (const WallResult& r : results) {
    // A shipped controller measured with the study's limits could not run on the device's.
    if (IsShipped(r.kind) && (!r.stable_at_device_k || !r.device_trip.empty())) return 1;
  }
  return 0;
}

namespace {

nlohmann::ordered_json RunJson(const WallRun& r) {
  nlohmann::ordered_json j;
  j["k_nm_rad"] = r.stiffness_nm_rad;
  j["oscillating"] = r.oscillating;
  j["peak_to_peak_rad_s"] = r.figures.peak_to_peak_rad_s;
  j["ratio_last_previous"] = r.figures.ratio;
  j["mean_ratio"] = r.figures.mean_ratio;
  j["judged_joint"] = r.judged_joint >= 0 ? nlohmann::ordered_json(r.judged_joint + 1)
                                          : nlohmann::ordered_json(nullptr);
  j["fault"] = r.fault;
  j["fault_s"] =
      r.fault_s >= 0 ? nlohmann::ordered_json(r.fault_s) : nlohmann::ordered_json(nullptr);
  j["fault_joint"] = r.fault_joint >= 0 ? nlohmann::ordered_json(r.fault_joint + 1)
                                        : nlohmann::ordered_json(nullptr);
  j["depth_rad"] = r.depth_rad;
  j["max_depth_rad"] = r.max_depth_rad;
  j["min_depth_rad"] = r.min_depth_rad;
  j["max_torque_nm"] = r.max_torque_nm;
  j["released"] = r.released;
  j["crossed_range"] = r.crossed_range;
  return j;
}

std::ofstream OpenOut(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  return out;
}

}  // namespace

void WriteWallsJson(const std::string& path, const std::string& scenario,
                    const std::vector<WallResult>& results, const WallOptions& o) {
  nlohmann::ordered_json j;
  j["scenario"] = scenario;
  j["device_k_nm_rad"] = o.device.walls.stiffness_nm_rad;
  j["wall_damping_nms_rad"] = o.device.walls.damping_nms_rad;
  j["wall_width_rad"] = o.device.walls.damping_ramp_rad;
  j["experiment"] = {{"push_nm", o.push_nm},   {"push_start_s", o.push_start_s},
                     {"pulse_nm", o.pulse_nm}, {"pulse_start_s", o.pulse_start_s},
                     {"pulse_s", o.pulse_s},   {"duration_s", o.duration_s}};
  j["criterion"] = {{"signal",
                     "every joint's velocity (plant truth), the worst joint reported: the push "
                     "loads the pushed joint's wall and the four held joints' walls at the same k"},
                    {"window_s", o.criterion.window_s},
                    {"windows", o.criterion.windows},
                    {"threshold_rad_s", o.criterion.threshold_rad_s},
                    {"decay_ratio", o.criterion.decay_ratio},
                    {"rule",
                     "oscillating: last window's peak-to-peak > threshold and, against the "
                     "window before it or on the windows' mean ratio, > decay_ratio; a trip on "
                     "anything but the hard range; a released joint past the soft edge opposite "
                     "its wall"},
                    {"joint_5",
                     "the hand cannot push it: released from start_depth_rad inside its wall, a "
                     "release transient, reported apart"},
                    {"start_depth_rad", o.start_depth_rad}};
  j["search"] = {{"low_nm_rad", o.search.low},
                 {"high_nm_rad", o.search.high},
                 {"tolerance", o.search.tolerance},
                 {"scale", "log"}};
  for (const WallResult& r : results) {
    nlohmann::ordered_json x;
    x["controller"] = r.controller;
    x["joint"] = r.joint + 1;
    x["edge_rad"] = r.edge_rad;
    x["lever_m"] = r.lever_m;
    x["margin_rad"] = r.margin_rad;
    x["k_max_nm_rad"] = r.k_max_nm_rad;
    x["too_soft_for_the_push"] = r.k_max_nm_rad <= TooSoftBelow(r, o);
    x["too_soft_below_nm_rad"] = TooSoftBelow(r, o);
    x["oscillates_without_wall"] = r.without_wall.oscillating;
    x["cell"] = WallCell(r, o);
    x["k_max_is_bracket_top"] = r.search.stable_at_high;
    x["unstable_at_bracket_bottom"] = !r.search.stable_at_low;
    x["stable_at_device_k"] = r.stable_at_device_k;
    x["limits"] = r.device_trip.empty() ? "device" : "study";
    if (!r.device_trip.empty()) x["device_trip"] = r.device_trip;
    x["iterations"] = r.search.iterations;
    x["evaluations"] = r.search.evaluations;
    x["at_device_k"] = RunJson(r.at_device_k);
    x["at_k_max"] = RunJson(r.at_k_max);
    if (r.above_k_max.stiffness_nm_rad > 0) x["first_unstable_above"] = RunJson(r.above_k_max);
    x["without_wall"] = RunJson(r.without_wall);
    x["seconds"] = r.seconds;
    j["walls"].push_back(x);
  }
  OpenOut(path) << j.dump(2) << "\n";
}

void WriteWallsTable(const std::string& path, const std::string& scenario,
                     const std::vector<WallResult>& results, const WallOptions& o) {
  std::vector<std::string> controllers;
  for (const WallResult& r : results) {
    if (std::find(controllers.begin(), controllers.end(), r.controller) == controllers.end()) {
      controllers.push_back(r.controller);
    }
  }
  std::ofstream out = OpenOut(path);
  char line[512];
  std::snprintf(line, sizeof line,
                "Stiffest wall without an oscillation above %.3g rad/s peak-to-peak on any joint, "
                "k_max [N m/rad], on %s; the device's k = %.4g N m/rad (b = %.3g N m s/rad, w = "
                "%.3g rad), and the run there (its last window's ratio to the one before). Every "
                "run of joints 1-4 is a contact of the pushed joint and of the four others, held "
                "in walls of +-%.3g rad at the same k. Joint 5 the hand cannot push: it is "
                "released from %.3g rad inside its wall, a release transient, not a contact.\n\n",
                o.criterion.threshold_rad_s, scenario.c_str(),
                static_cast<double>(o.device.walls.stiffness_nm_rad),
                static_cast<double>(o.device.walls.damping_nms_rad),
                static_cast<double>(o.device.walls.damping_ramp_rad), o.pin_rad, o.start_depth_rad);
  out << line << "| controller | joint 1 | joint 2 | joint 3 | joint 4 | joint 5 (released) |\n"
      << "| --- | --- | --- | --- | --- | --- |\n";
  for (const std::string& c : controllers) {
    out << "| " << c;
    for (int joint = 0; joint < 5; ++joint) {
      const auto it = std::find_if(results.begin(), results.end(), [&](const WallResult& r) {
        return r.controller == c && r.joint == joint;
      });
      out << " | " << (it == results.end() ? std::string("-") : WallCell(*it, o));
    }
    out << " |\n";
  }
}

}  // namespace exo::study
