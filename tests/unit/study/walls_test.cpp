// SPDX-License-Identifier: MIT
// The virtual walls each controller renders (sim-host/study/walls.hpp, issue 32 point 4): the
// oscillation detector on synthetic signals and on every joint, the log bisection on a 1-DOF toy
// with a closed-form threshold, the closed loop (a wall far stiffer than the measured limit is
// detected as oscillating, and the shipped controllers render the device's wall on every joint),
// and the table's cells and the exit status.
#include "walls.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>

#include "exo/scenario/scenario.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 1e-3;

// 2 s of a signal at 1 kHz: the criterion's four windows of 0.5 s.
template <typename F>
std::vector<double> Signal(F f) {
  std::vector<double> x;
  for (int k = 0; k < 2000; ++k) x.push_back(f(k * kDt));
  return x;
}

exo::study::Scenario S1() {
  return exo::study::LoadScenario(std::string(EXO_SCENARIO_DIR) + "/s1.toml");
}

void Print(const char* what, const exo::study::WallRun& r) {
  std::printf(
      "%s: k %.4g, oscillating %d, p-p last %.4g rad/s, ratio %.3f, depth %.4g rad, "
      "fault %s\n",
      what, r.stiffness_nm_rad, r.oscillating ? 1 : 0,
      r.figures.peak_to_peak_rad_s.empty() ? 0.0 : r.figures.peak_to_peak_rad_s.back(),
      r.figures.ratio, r.depth_rad, r.fault.c_str());
}

}  // namespace

TEST_CASE(
    "walls: the oscillation detector passes a decaying ringing and a noisy push, fails a "
    "limit cycle and a growing oscillation",
    "[unit][study][walls]") {
  const exo::study::OscillationCriterion criterion;
  // A lightly damped ringing (damping ratio 0.02 at 5 Hz) still 10x above the threshold in the
  // last window: a threshold alone would call it oscillating; its decay clears it.
  const double w = 2 * kPi * 5, zeta = 0.02;
  const auto ringing = exo::study::DetectOscillation(
      Signal([&](double t) { return 2.0 * std::exp(-zeta * w * t) * std::sin(w * t); }), kDt,
      criterion);
  CHECK(ringing.peak_to_peak_rad_s.back() > 10 * criterion.threshold_rad_s);
  CHECK(ringing.ratio < criterion.decay_ratio);
  CHECK_FALSE(ringing.oscillating);
  // A large transient ringing out into a limit cycle (what admittance does on joint 1 of s1 at 1
  // 000 N m/rad): the first window is dominated by the transient, the last two keep their level.
  const auto outlived = exo::study::DetectOscillation(
      Signal([&](double t) {
        return 3.0 * std::exp(-6.0 * t) * std::sin(w * t) + 0.3 * std::sin(2 * kPi * 11 * t);
      }),
      kDt, criterion);
  CHECK(outlived.peak_to_peak_rad_s.back() < 0.5 * outlived.peak_to_peak_rad_s.front());
  CHECK(outlived.oscillating);
  // A limit cycle at 8 Hz, 0.1 rad/s amplitude.
  const auto cycle = exo::study::DetectOscillation(
      Signal([](double t) { return 0.1 * std::sin(2 * kPi * 8 * t); }), kDt, criterion);
  CHECK(cycle.ratio == Approx(1).margin(0.02));
  CHECK(cycle.oscillating);
  // Growing from below the threshold to above it.
  const auto growing = exo::study::DetectOscillation(
      Signal([](double t) { return 0.01 * std::exp(1.0 * t) * std::sin(2 * kPi * 12 * t); }), kDt,
      criterion);
  CHECK(growing.peak_to_peak_rad_s.front() < criterion.threshold_rad_s);
  CHECK(growing.oscillating);
  // A steady push on the plant's truth: a slow creep with a level residue of 0.02 rad/s
  // peak-to-peak (what the shipped controllers' last windows hold at the device's k): it keeps its
  // level window after window, so only the threshold clears it.
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> residue(-0.01, 0.01);
  const auto creep = exo::study::DetectOscillation(
      Signal([&](double t) { return 0.002 * t + residue(random); }), kDt, criterion);
  CHECK(creep.ratio > criterion.decay_ratio);
  CHECK_FALSE(creep.oscillating);
  // The criterion is for the plant's truth, not a motor's reply: the MIT velocity field (12 bits
  // over +-50 rad/s, drivers' mit_motor.hpp: 0.0244 rad/s a step) toggling by +-2 steps on the
  // same creep is 0.098 rad/s peak-to-peak, above the threshold.
  const double lsb = 100.0 / 4095.0;
  std::uniform_int_distribution<int> steps(-2, 2);
  const auto quantised = exo::study::DetectOscillation(
      Signal([&](double t) { return 0.002 * t + steps(random) * lsb; }), kDt, criterion);
  CHECK(quantised.peak_to_peak_rad_s.back() > criterion.threshold_rad_s);
  CHECK(quantised.oscillating);
  // A non-finite signal (a run that diverged) oscillates.
  std::vector<double> diverged = Signal([](double) { return 0.0; });
  diverged.back() = std::nan("");
  CHECK(exo::study::DetectOscillation(diverged, kDt, criterion).oscillating);
  // A window of a non-positive or non-finite period is refused (its sample count is undefined).
  CHECK_THROWS_AS(exo::study::DetectOscillation(diverged, 0.0, criterion), std::invalid_argument);
  CHECK_THROWS_AS(exo::study::DetectOscillation(diverged, -1e-3, criterion), std::invalid_argument);
  CHECK_THROWS_AS(exo::study::DetectOscillation(diverged, std::nan(""), criterion),
                  std::invalid_argument);
}

TEST_CASE("walls: every joint is judged, and a held joint's oscillation counts",
          "[unit][study][walls]") {
  const exo::study::OscillationCriterion criterion;
  const double w = 2 * kPi * 5;
  // The pushed joint (1) rings out; held joint 3 keeps a limit cycle in its own wall; the others
  // are still.
  std::vector<std::vector<double>> joints(5, Signal([](double) { return 0.0; }));
  joints[0] = Signal([&](double t) { return 2.0 * std::exp(-0.1 * w * t) * std::sin(w * t); });
  joints[2] = Signal([](double t) { return 0.1 * std::sin(2 * kPi * 9 * t); });
  const auto judged = exo::study::DetectOscillationAnyJoint(joints, kDt, criterion);
  CHECK_FALSE(exo::study::DetectOscillation(joints[0], kDt, criterion).oscillating);
  CHECK(judged.figures.oscillating);
  CHECK(judged.joint == 2);
  // None oscillating: the largest last window is reported, still not oscillating.
  joints[2] = Signal([](double t) { return 0.02 * std::sin(2 * kPi * 9 * t); });
  const auto quiet = exo::study::DetectOscillationAnyJoint(joints, kDt, criterion);
  CHECK_FALSE(quiet.figures.oscillating);
  CHECK(quiet.joint == 2);
  CHECK(quiet.figures.peak_to_peak_rad_s.back() == Approx(0.04).margin(1e-3));
}

TEST_CASE("walls: the log bisection finds a 1-DOF toy's closed-form stability limit within 5 %",
          "[unit][study][walls]") {
  // A mass on a rendered spring k with damping b, integrated by semi-implicit Euler at h: the
  // update matrix [[1 - a, h (1 - c)], [-a / h, 1 - c]] (a = k h^2 / m, c = b h / m) has trace
  // 2 - a - c and determinant 1 - c; by Jury's test it is stable iff a < 4 - 2 c, i.e.
  // k < k* = (4 m - 2 b h) / h^2.
  const double m = 1e-3, b = 0.1, h = 1e-3;
  const double k_star = (4 * m - 2 * b * h) / (h * h);  // 3 800 N m/rad
  int calls = 0;
  const auto stable = [&](double k) {
    ++calls;
    double x = 1e-3, v = 0;
    std::vector<double> velocity;
    for (int n = 0; n < 2000; ++n) {
      v += h * (-k * x - b * v) / m;
      x += h * v;
      velocity.push_back(v);
    }
    return !exo::study::DetectOscillation(velocity, h, exo::study::OscillationCriterion{})
                .oscillating;
  };
  const exo::study::BisectionResult r = exo::study::BisectLog(stable, {});
  std::printf("toy: k* %.6g, found %.6g, %d iterations, %d evaluations\n", k_star, r.value,
              r.iterations, r.evaluations);
  CHECK(r.stable_at_low);
  CHECK_FALSE(r.stable_at_high);
  CHECK(r.value <= k_star);
  CHECK(r.value >= k_star / 1.05);
  // ceil(log2(ln(1e4) / ln(1.05))) midpoints, and the two ends.
  CHECK(r.iterations == 8);
  CHECK(r.evaluations == calls);
  CHECK(calls == 10);
  // The ends: stable everywhere is the top of the bracket; unstable at the bottom is 0.
  CHECK(exo::study::BisectLog([](double) { return true; }, {}).value == 1e4);
  CHECK(exo::study::BisectLog([](double) { return false; }, {}).value == 0);
}

TEST_CASE("walls: a wall far stiffer than its measured limit is detected as oscillating",
          "[unit][study][walls]") {
  // On s1 the bisection finds 698 N m/rad for gravity compensation on joint 1 and 294 for the
  // admittance controller on joint 2 (docs/results.md); about ten times that rings on.
  const exo::study::WallOptions options;
  const exo::study::Scenario s1 = S1();
  const exo::study::WallRun gravity =
      exo::study::RunWall(s1, exo::control::ControllerKind::kGravity, 0, 7000, options);
  const exo::study::WallRun admittance =
      exo::study::RunWall(s1, exo::control::ControllerKind::kAdmittance, 1, 3200, options);
  Print("gravity joint 1", gravity);
  Print("admittance joint 2", admittance);
  CHECK(gravity.oscillating);
  CHECK(admittance.oscillating);
  // Both end on the speed limit within 0.1 s: at this k the walls (the pushed joint's and the four
  // held ones' +-5 mrad) ring up from the first ticks, and the device's velocity check is how a
  // growing oscillation ends on the device before any window of it is complete, so the trip
  // cannot be asked to be another. What can be asked: it is the wall's. The same runs without a
  // wall neither trip nor oscillate.
  for (const auto* r : {&gravity, &admittance}) {
    CHECK(r->tripped);
    CHECK(r->fault == "velocity-limit");
  }
  const exo::study::WallRun gravity_free =
      exo::study::RunWall(s1, exo::control::ControllerKind::kGravity, 0, 0, options);
  const exo::study::WallRun admittance_free =
      exo::study::RunWall(s1, exo::control::ControllerKind::kAdmittance, 1, 0, options);
  Print("gravity joint 1, no wall", gravity_free);
  Print("admittance joint 2, no wall", admittance_free);
  CHECK_FALSE(gravity_free.tripped);
  CHECK_FALSE(gravity_free.oscillating);
  CHECK_FALSE(admittance_free.tripped);
  CHECK_FALSE(admittance_free.oscillating);
}

TEST_CASE(
    "walls: the shipped controllers render the device's wall on every joint without an "
    "oscillation on any joint",
    "[unit][study][walls]") {
  const exo::study::WallOptions options;
  const double k = options.device.walls.stiffness_nm_rad;
  const exo::study::Scenario s1 = S1();
  for (const auto kind :
       {exo::control::ControllerKind::kAfitsmc, exo::control::ControllerKind::kPassivity,
        exo::control::ControllerKind::kAdmittance, exo::control::ControllerKind::kGravity}) {
    for (int joint = 0; joint < 5; ++joint) {
      const exo::study::WallRun r = exo::study::RunWall(s1, kind, joint, k, options);
      const std::string name =
          std::string(exo::control::ControllerName(kind)) + " joint " + std::to_string(joint + 1);
      Print(name.c_str(), r);
      INFO(name);
      CHECK_FALSE(r.oscillating);
      CHECK_FALSE(r.tripped);
      // The push did load the wall (joint 5 the hand cannot push: it starts in the wall).
      CHECK(r.max_depth_rad > 0.02);
      if (joint < 4) CHECK(r.depth_rad > 0.01);
      CHECK(r.released == (joint == 4));
      CHECK(r.judged_joint >= 0);
    }
  }
}

// The wearable law's oscillation monitor hunted here with a 30 ms average (docs/control.md, "The
// wearable law, re-derived", item 10): joint 1 pushed on s3 and joint 4, held in its narrow wall,
// oscillated at 0.2 rad/s peak to peak. Every joint on s3 is run, as on s1 above.
TEST_CASE("walls: the wearable law renders the device's wall on every joint of s3 as well",
          "[unit][study][walls]") {
  const exo::study::WallOptions options;
  const exo::study::Scenario s3 =
      exo::study::LoadScenario(std::string(EXO_SCENARIO_DIR) + "/s3.toml");
  for (int joint = 0; joint < 5; ++joint) {
    const exo::study::WallRun r =
        exo::study::RunWall(s3, exo::control::ControllerKind::kAfitsmc, joint,
                            options.device.walls.stiffness_nm_rad, options);
    const std::string name = "afitsmc s3 joint " + std::to_string(joint + 1);
    Print(name.c_str(), r);
    INFO(name);
    CHECK_FALSE(r.oscillating);
    CHECK_FALSE(r.tripped);
  }
}

TEST_CASE(
    "walls: the table says too soft, oscillating without a wall, runaway and the device's ratio, "
    "and the exit status fails a shipped controller's wall",
    "[unit][study][walls]") {
  const exo::study::WallOptions options;
  exo::study::WallResult r;
  r.kind = exo::control::ControllerKind::kAfitsmc;
  r.margin_rad = 0.25;
  r.search.stable_at_low = true;
  r.k_max_nm_rad = 237;
  r.stable_at_device_k = true;
  r.at_device_k.figures.ratio = 0.834;
  r.at_device_k.figures.peak_to_peak_rad_s = {0.1, 0.02};
  const std::string plain = exo::study::WallCell(r, options);
  INFO(plain);
  CHECK(plain.find("237") != std::string::npos);
  CHECK(plain.find("ratio 0.83") != std::string::npos);
  // 2 N m over half the 0.25 rad margin: 16 N m/rad and below the hard range is the push's.
  CHECK(exo::study::TooSoftBelow(r, options) == Approx(16));
  exo::study::WallResult soft = r;
  soft.k_max_nm_rad = 12;
  CHECK(exo::study::WallCell(soft, options).find("too soft for the push") != std::string::npos);
  exo::study::WallResult unwalled = r;
  unwalled.without_wall.oscillating = true;
  unwalled.without_wall.figures.peak_to_peak_rad_s = {2.0, 2.3};
  CHECK(exo::study::WallCell(unwalled, options).find("oscillates without a wall") !=
        std::string::npos);
  exo::study::WallResult runaway = r;
  runaway.stable_at_device_k = false;
  runaway.at_device_k.oscillating = true;
  runaway.at_device_k.min_depth_rad = -1.0;
  CHECK(exo::study::WallCell(runaway, options).find("RUNAWAY") != std::string::npos);
  exo::study::WallResult ringing = runaway;
  ringing.at_device_k.min_depth_rad = -0.01;
  ringing.at_device_k.judged_joint = 2;
  CHECK(exo::study::WallCell(ringing, options).find("OSCILLATES at 20, joint 3") !=
        std::string::npos);
  // The exit status: a shipped controller's wall that oscillates at the device's k fails; AFSMC's
  // (not shipped) does not.
  CHECK(exo::study::WallsExitStatus({r}) == 0);
  CHECK(exo::study::WallsExitStatus({r, runaway}) == 1);
  exo::study::WallResult afsmc = runaway;
  afsmc.kind = exo::control::ControllerKind::kAfsmc;
  CHECK(exo::study::WallsExitStatus({r, afsmc}) == 0);
}

// smc's paper gains trip the device's speed limit within 10 ms, before any push: the measurement
// is made again with the study's limits (the device's walls kept) and says so; a shipped
// controller that needed that would fail the exit status, whatever its wall did.
TEST_CASE("walls: the paper's gains are measured with the study's limits and say so",
          "[unit][study][walls]") {
  exo::study::WallOptions options;
  options.search.low = 10;  // a short search: the retry, not k_max, is under test
  options.search.high = 40;
  options.search.tolerance = 1;
  const exo::study::WallResult smc =
      exo::study::MeasureWall(S1(), exo::control::ControllerKind::kSmc, 1, options);
  const std::string cell = exo::study::WallCell(smc, options);
  INFO(smc.device_trip << " | " << cell);
  CHECK(smc.device_trip.find("velocity-limit") != std::string::npos);
  CHECK(cell.find("[study limits]") != std::string::npos);
  // Every run after the retry had the study's limits: no speed trip, whatever else the paper's
  // switching does (it oscillates or trips on the cuff force, depending on rounding).
  CHECK(smc.at_device_k.fault != "velocity-limit");
  CHECK(smc.without_wall.fault != "velocity-limit");
  CHECK_FALSE(smc.stable_at_device_k);  // on the device it tripped
  // The study device: StudyDevice()'s checks and range, the device's walls.
  const auto study = exo::study::WallsStudyDevice(options.device);
  const auto plain_study = exo::study::StudyDevice(options.device);
  CHECK(study.walls.stiffness_nm_rad == options.device.walls.stiffness_nm_rad);
  CHECK(study.walls.low_rad == options.device.walls.low_rad);
  CHECK(study.walls.high_rad == options.device.walls.high_rad);
  CHECK(study.limits.position_low_rad == plain_study.limits.position_low_rad);
  CHECK(study.limits.position_high_rad == plain_study.limits.position_high_rad);
  CHECK(std::isinf(study.limits.velocity_limit_rad_s[4]));
  exo::study::WallResult shipped = smc;
  shipped.kind = exo::control::ControllerKind::kAfitsmc;
  shipped.stable_at_device_k = true;
  CHECK(exo::study::WallsExitStatus({shipped}) == 1);
  shipped.device_trip.clear();
  CHECK(exo::study::WallsExitStatus({shipped}) == 0);
}

// A limit cycle that happens to shrink from one window to the last (AFSMC on s2, joint 3: 1.69,
// 1.55, 1.58, 1.35 rad/s) does not decay on average; a ringing decays from every window to the
// next.
TEST_CASE("walls: a limit cycle that shrinks at its last window still oscillates",
          "[unit][study][walls]") {
  const exo::study::OscillationCriterion criterion;
  const double windows[] = {1.69, 1.55, 1.58, 1.35};  // peak-to-peak per 0.5 s window [rad/s]
  const auto signal = Signal([&](double t) {
    const int w = std::min(3, static_cast<int>(t / 0.5));
    return 0.5 * windows[w] * std::sin(2 * kPi * 7.0 * t);
  });
  const auto cycle = exo::study::DetectOscillation(signal, kDt, criterion);
  INFO("ratio " << cycle.ratio << ", mean ratio " << cycle.mean_ratio);
  CHECK(cycle.ratio < criterion.decay_ratio);  // the last pair alone would pass it
  CHECK(cycle.mean_ratio > criterion.decay_ratio);
  CHECK(cycle.oscillating);
}

// Joint 5 released from a stiff wall (gravity compensation at 67 N m/rad on s1, where its speed
// decays) is thrown across its range, past the other soft edge: a runaway all the same.
TEST_CASE("walls: a release that crosses the range is not stable", "[unit][study][walls]") {
  const exo::study::WallOptions options;
  const exo::study::WallRun thrown =
      exo::study::RunWall(S1(), exo::control::ControllerKind::kGravity, 4, 67, options);
  Print("gravity joint 5 at 67", thrown);
  INFO("min depth " << thrown.min_depth_rad);
  CHECK(thrown.released);
  CHECK(thrown.crossed_range);
  CHECK(thrown.oscillating);
  const exo::study::WallRun held =
      exo::study::RunWall(S1(), exo::control::ControllerKind::kGravity, 4, 20, options);
  CHECK_FALSE(held.crossed_range);
}
