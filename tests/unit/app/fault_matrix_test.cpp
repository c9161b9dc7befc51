// SPDX-License-Identifier: MIT
// The fault matrix, in process (docs/safety.md): scenario s1 with one fault injected by the plant
// from t = 0.5 s. Every actuator-level fault (late, silent, out of range, error code, over
// temperature) is injected on every joint, each sensor fault once. For each fault: the expected
// reaction (ride through, or safe torque off with its cause) reached within its bound of the
// fault's first tick, every command on the bus finite and inside its motor's range, the damped
// hold on every joint but one whose actuator reported an error or the end of its range (released
// at once), the actuators out of motor mode after the hold, and the ground-truth log complete.
// The logs go to the temporary folder and are removed. Each case prints its measured reaction.
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "closed_loop.hpp"
#include "exo/app/control_loop_instances.hpp"
#include "exo/hal/loopback_can.hpp"
#include "exo/model/exo_model.hpp"
#include "exo/scenario/scenario.hpp"
#include "late_reply_bus.hpp"

namespace {

using exo::app::FaultCause;
using exo::app::SupervisorState;

constexpr double kFaultStart_s = 0.5;
constexpr int kMaxReactionTicks = 3;
// The damped stop's hold (app/device.hpp) and the speed the arm may reach in it.
constexpr int kHoldTicks = exo::app::SafeStopParams{}.hold_ticks;
constexpr double kMaxHoldSpeed_rad_s = 0.5;
// With one joint released (its actuator faulted), the others are held but its fall drags them:
// the bound of the held joints then (measured 0.544 rad/s with joint 3 released).
constexpr double kMaxHeldSpeedOneReleased_rad_s = 0.6;
// The torque-rate limit over one tick, with the float rounding of the command [N m].
const double kMaxCommandStep_nm =
    static_cast<double>(exo::app::DeviceDescription{}.torque_rate_limit_nm_s) * 1e-3 + 1e-4;

// A ground-truth log under the temporary folder, removed when the last copy of it goes.
struct TempFile {
  explicit TempFile(const std::string& name) {
    static int serial = 0;
    std::string safe = name;
    for (char& c : safe) {
      if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9'))) c = '_';
    }
    const std::string unique = "exo_fault_matrix_" + std::to_string(::getpid()) + "_" +
                               std::to_string(serial++) + "_" + safe + "_truth.csv";
    path = (std::filesystem::temp_directory_path() / unique).string();
  }
  ~TempFile() {
    std::error_code ignored;
    std::filesystem::remove(path, ignored);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  std::string path;
};

struct Observed {
  long onset_tick = -1;           // first tick with the fault active
  long first_fault_tick = -1;     // first tick that ended in fault
  bool commands_in_range = true;  // every tick's command finite and inside the motor's range
  bool held_in_fault = true;      // in the hold: every actuator still in motor mode but `released`
  bool released_at_once = true;   // the released joint out of motor mode from the trip's tick on
  bool released_in_fault = true;  // after the hold: every actuator out of motor mode after the tick
  long hold_ticks = 0;            // ticks of the damped hold
  long fault_ticks = 0;
  double max_speed_after_trip_rad_s = 0;  // the plant's fastest joint in the hold's time
  double max_hold_speed_rad_s = 0;        // the plant's fastest held joint during the hold
  double max_released_speed_rad_s = 0;    // the released joint's, in the hold's time
  double max_command_step_nm = 0;         // largest tick-to-tick change of any joint's command
  std::uint32_t malformed = 0;
  std::uint32_t unexpected = 0;
  int fault_bus_bits = 0;         // worst bus load of a tick in fault [bits]
  int steady_fault_bus_bits = 0;  // the last tick's, once the fault has lasted
  exo::study::RunResult result;
  std::shared_ptr<TempFile> truth;
  std::string truth_path;
};

// `push`: forces added to s1's from the fault's start on (the human as the fault). `released`: the
// joint expected to leave motor mode at the trip (its actuator faulted), -1 for none.
Observed RunWithFault(const std::string& name, const exo::plant::FaultPlan& plan,
                      const exo::app::DeviceDescription& device = {},
                      const std::vector<exo::study::ForceTerm>& push = {}, int released = -1) {
  exo::study::Scenario scenario =
      exo::study::LoadScenario(std::string(EXO_SCENARIO_DIR) + "/s1.toml");
  scenario.force.insert(scenario.force.end(), push.begin(), push.end());
  scenario.duration_s = kFaultStart_s + 1e-3 * (kHoldTicks + 100);  // the hold and the release
  scenario.faults = plan;
  scenario.faults.start_s = kFaultStart_s;
  Observed o;
  o.truth = std::make_shared<TempFile>(name);
  o.truth_path = o.truth->path;
  exo::study::RunOptions options;
  options.controller = exo::control::ControllerKind::kAfitsmc;
  options.keep_samples = false;
  options.truth_path = o.truth_path;
  options.device = device;
  const exo::app::LoopConfig layout;
  long tick = 0;
  Eigen::Matrix<double, 5, 1> last_command = Eigen::Matrix<double, 5, 1>::Zero();
  options.on_tick = [&](const exo::app::TickReport& report, const exo::plant::PlantPeer& peer) {
    o.max_command_step_nm = std::max(o.max_command_step_nm,
                                     (report.control.torque - last_command).cwiseAbs().maxCoeff());
    last_command = report.control.torque;
    if (report.state == SupervisorState::kFault && o.fault_ticks++ < kHoldTicks) {
      o.max_speed_after_trip_rad_s =
          std::max(o.max_speed_after_trip_rad_s, peer.plant().state().qd.cwiseAbs().maxCoeff());
    }
    if (report.damped_hold) {
      ++o.hold_ticks;
      for (int j = 0; j < 5; ++j) {
        if (j == released) {  // out of motor mode: it falls, the others brake
          o.max_released_speed_rad_s =
              std::max(o.max_released_speed_rad_s, std::fabs(peer.plant().state().qd[j]));
          continue;
        }
        o.max_hold_speed_rad_s =
            std::max(o.max_hold_speed_rad_s, std::fabs(peer.plant().state().qd[j]));
      }
    }
    if (o.onset_tick < 0 && peer.faults_active()) o.onset_tick = tick;
    if (o.first_fault_tick < 0 && report.state == SupervisorState::kFault)
      o.first_fault_tick = tick;
    for (int j = 0; j < 5; ++j) {
      const double t = report.control.torque[j];
      o.commands_in_range =
          o.commands_in_range && std::isfinite(t) &&
          std::fabs(t) <= static_cast<double>(layout.device.layout.actuators[j].ranges.torque_nm);
      if (report.state == SupervisorState::kFault && j == released) {
        o.released_at_once = o.released_at_once && !peer.motor_mode(j);
      } else if (report.state == SupervisorState::kFault && report.damped_hold) {
        o.held_in_fault = o.held_in_fault && peer.motor_mode(j);
      }
      if (report.state == SupervisorState::kFault && !report.damped_hold) {
        o.released_in_fault = o.released_in_fault && !peer.motor_mode(j) && report.safe_stop_sent;
        o.fault_bus_bits =
            std::max({o.fault_bus_bits, peer.bits_last_tick(0), peer.bits_last_tick(1)});
        o.steady_fault_bus_bits = std::max(peer.bits_last_tick(0), peer.bits_last_tick(1));
      }
    }
    o.malformed += report.malformed;
    o.unexpected += report.unexpected_replies;
    ++tick;
  };
  o.result = exo::study::RunInProcess(scenario, options);
  return o;
}

// Every row of the ground-truth log is complete: as many fields as the header, newline-ended.
bool TruthLogComplete(const std::string& path, std::uint32_t ticks) {
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (text.empty() || text.back() != '\n') return false;
  std::size_t fields = 0, rows = 0, start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    const std::string line = text.substr(start, end - start);
    const std::size_t commas = static_cast<std::size_t>(std::count(line.begin(), line.end(), ','));
    if (rows == 0) fields = commas;
    if (commas != fields) return false;
    ++rows;
    start = end + 1;
  }
  return rows >= ticks;  // header + one row per physics advance
}

void ExpectSafeTorqueOff(const std::string& name, const exo::plant::FaultPlan& plan,
                         FaultCause cause, int joint = -1,
                         long max_reaction_ticks = kMaxReactionTicks, int released = -1) {
  const Observed o = RunWithFault(name, plan, {}, {}, released);
  const long reaction = o.first_fault_tick - o.onset_tick + 1;
  std::printf(
      "fault-matrix: %-22s -> damped stop (%s%s), %ld tick(s) after onset; arm at most %.3f rad/s "
      "in the %ld-tick hold; bus load in fault up to %d bits per tick, then %d\n",
      name.c_str(), exo::app::FaultCauseName(o.result.fault_cause),
      o.result.fault_joint >= 0 ? (", joint " + std::to_string(o.result.fault_joint + 1)).c_str()
                                : "",
      reaction, o.max_hold_speed_rad_s, o.hold_ticks, o.fault_bus_bits, o.steady_fault_bus_bits);
  if (released >= 0) {
    std::printf("fault-matrix: %-22s    joint %d released at the trip, at most %.3f rad/s\n",
                name.c_str(), released + 1, o.max_released_speed_rad_s);
  }
  INFO(name);
  REQUIRE(o.onset_tick >= 0);
  REQUIRE(o.first_fault_tick >= o.onset_tick);
  CHECK(reaction <= max_reaction_ticks);
  CHECK(o.result.fault_cause == cause);
  if (joint >= 0) CHECK(o.result.fault_joint == joint);
  CHECK(o.result.final_state == SupervisorState::kFault);
  CHECK(o.commands_in_range);
  CHECK(o.result.max_command_nm <= 18.0);  // what the actuators decoded: inside the AK80-9's range
  CHECK(o.max_command_step_nm <= kMaxCommandStep_nm);
  CHECK(o.hold_ticks == kHoldTicks);
  CHECK(o.held_in_fault);
  CHECK(o.released_at_once);
  CHECK(o.max_hold_speed_rad_s <
        (released >= 0 ? kMaxHeldSpeedOneReleased_rad_s : kMaxHoldSpeed_rad_s));
  CHECK(o.released_in_fault);
  CHECK(TruthLogComplete(o.truth_path, o.result.ticks));
}

// The damped stop's common checks for the cases whose arm speed is not the stop's: commands in
// range and within `max_step_nm` per tick, the full hold in motor mode, then released.
void ExpectHeldThenReleased(const Observed& o, double max_step_nm) {
  CHECK(o.commands_in_range);
  CHECK(o.max_command_step_nm <= max_step_nm);
  CHECK(o.hold_ticks == kHoldTicks);
  CHECK(o.held_in_fault);
  CHECK(o.released_in_fault);
}

Observed ExpectRideThrough(const std::string& name, const exo::plant::FaultPlan& plan) {
  Observed o = RunWithFault(name, plan);
  std::printf(
      "fault-matrix: %-22s -> ride through (%u incomplete ticks, %u malformed, %u unexpected "
      "replies)\n",
      name.c_str(), o.result.incomplete_ticks, o.malformed, o.unexpected);
  INFO(name);
  CHECK(o.onset_tick >= 0);
  CHECK(o.first_fault_tick < 0);
  CHECK(o.result.final_state == SupervisorState::kRun);
  CHECK(o.commands_in_range);
  CHECK(o.result.max_command_nm <= 18.0);
  CHECK(o.max_command_step_nm <= kMaxCommandStep_nm);
  CHECK(o.result.finite);
  CHECK(TruthLogComplete(o.truth_path, o.result.ticks));
  return o;
}

}  // namespace

TEST_CASE("fault matrix: no fault runs to the end", "[fault]") {
  exo::study::Scenario scenario =
      exo::study::LoadScenario(std::string(EXO_SCENARIO_DIR) + "/s1.toml");
  scenario.duration_s = 1.0;
  exo::study::RunOptions options;
  options.keep_samples = false;
  const exo::study::RunResult r = exo::study::RunInProcess(scenario, options);
  CHECK(r.fault_tick < 0);
  CHECK(r.final_state == SupervisorState::kRun);
  CHECK(r.incomplete_ticks == 0);
}

// 0.03 % per frame: a lost reply costs its joint two ticks (the quiet tick), so two lost in a row
// trip (docs/safety.md); at this rate that has a probability of about 0.1 % over the run, in
// which about 3 replies are expected lost (this seed loses frames in 9 ticks).
TEST_CASE("fault matrix: occasional frame loss rides through", "[fault]") {
  exo::plant::FaultPlan plan;
  plan.loss_probability = {0.0003, 0.0003};
  const Observed o = ExpectRideThrough("loss 0.03 % both buses", plan);
  CHECK(o.result.incomplete_ticks > 0);  // the loss happened and was ridden through
}

// Honest time: the step after an incomplete tick covers every period since the last step, so
// over a run with frame loss the steps account for every tick in run, none twice.
TEST_CASE("fault matrix: after a lost frame the next step covers the elapsed periods", "[fault]") {
  exo::study::Scenario scenario =
      exo::study::LoadScenario(std::string(EXO_SCENARIO_DIR) + "/s1.toml");
  scenario.duration_s = 2.0;
  scenario.faults.loss_probability = {0.0003, 0.0003};  // as in the case above
  exo::study::RunOptions options;
  options.controller = exo::control::ControllerKind::kAfitsmc;
  options.keep_samples = false;
  long run_ticks = 0, covered = 0, skipped = 0, uncovered = 0;  // uncovered: since the last step
  int longest = 0;
  options.on_tick = [&](const exo::app::TickReport& report, const exo::plant::PlantPeer&) {
    if (report.state != SupervisorState::kRun) {
      return;
    }
    ++run_ticks;
    covered += report.step_periods;
    skipped += report.step_periods == 0 ? 1 : 0;
    uncovered = report.step_periods == 0 ? uncovered + 1 : 0;
    longest = std::max(longest, report.step_periods);
  };
  const auto r = exo::study::RunInProcess(scenario, options);
  std::printf("honest time: %ld ticks in run, %ld without a step, longest step %d periods\n",
              run_ticks, skipped, longest);
  CHECK(r.fault_tick < 0);
  CHECK(skipped > 0);
  CHECK(longest >= 2);
  CHECK(covered + uncovered == run_ticks);  // every period once; the last skipped ones pending
}

TEST_CASE("fault matrix: a lost bus is a safe torque off", "[fault]") {
  exo::plant::FaultPlan plan;
  plan.loss_probability = {0.0, 1.0};
  ExpectSafeTorqueOff("loss 100 % bus 1", plan, FaultCause::kReplyMissing, 3);
}

TEST_CASE("fault matrix: a lost bus 0 is a safe torque off", "[fault]") {
  exo::plant::FaultPlan plan;
  plan.loss_probability = {1.0, 0.0};
  ExpectSafeTorqueOff("loss 100 % bus 0", plan, FaultCause::kReplyMissing, 0);
}

TEST_CASE("fault matrix: both buses lost is a safe torque off", "[fault]") {
  exo::plant::FaultPlan plan;
  plan.loss_probability = {1.0, 1.0};
  ExpectSafeTorqueOff("loss 100 % both buses", plan, FaultCause::kReplyMissing, 0);
}

// Every actuator-level fault on every joint: an actuator's position on its bus (first polled, or
// after another) must not change the reaction. Late replies are the mean case: a reply that
// arrives a tick late waits in the receive queue and used to be taken as the first polled
// actuator's answer of the next tick (joints 1 and 4), which ran the loop on stale state.
struct ActuatorFault {
  const char* name;
  int exo::plant::FaultPlan::*joint;
  FaultCause cause;
  long bound_ticks;
  bool released;  // the joint leaves motor mode at the trip instead of holding
};

// Joints first..last (0-based): every joint by default.
void ExpectOnEveryJoint(const ActuatorFault& fault, int first = 0, int last = 4) {
  for (int j = first; j <= last; ++j) {
    exo::plant::FaultPlan plan;
    plan.*fault.joint = j;
    ExpectSafeTorqueOff(std::string(fault.name) + " motor " + std::to_string(j + 1), plan,
                        fault.cause, j, fault.bound_ticks, fault.released ? j : -1);
  }
}

// [long]: under the sanitizers the late and silent replies' code runs in the mean-bus cases below
// and in "a silent actuator is sent its safety frames"; every joint of both runs in host-debug.
TEST_CASE("fault matrix: late replies on every joint are dropped, then a safe torque off",
          "[fault][long]") {
  ExpectOnEveryJoint({"late replies", &exo::plant::FaultPlan::late_motor, FaultCause::kReplyMissing,
                      kMaxReactionTicks, false});
}

// The late reply on an asynchronous bus (late_reply_bus.hpp): joint j's answer to tick k arrives
// right after tick k + 1's frame to it, stamped after that frame left. What the tick observed, one
// entry per tick.
struct TickSeen {
  SupervisorState state;
  bool complete;
  int step_periods;
  std::uint32_t unexpected;
};

struct MeanRun {
  std::vector<TickSeen> ticks;
  exo::study::RunResult result;
  std::unique_ptr<exo::testing::LateReplyBus> fake;
};

// s1 for `duration_s` with the fake on joint j's bus, armed at tick `onset` (the (onset + 1)-th
// SYNC) on.
MeanRun RunWithMeanBus(int j, exo::testing::LateReplyBus::Mode mode, long onset,
                       double duration_s) {
  exo::study::Scenario scenario =
      exo::study::LoadScenario(std::string(EXO_SCENARIO_DIR) + "/s1.toml");
  scenario.duration_s = duration_s;
  MeanRun run;
  exo::study::RunOptions options;
  options.controller = exo::control::ControllerKind::kAfitsmc;
  options.keep_samples = false;
  const exo::drivers::MitActuator actuator = exo::app::DeviceDescription{}.layout.actuators[j];
  options.firmware_bus = [&](int bus, exo::hal::CanBus* node,
                             exo::hal::Clock* clock) -> exo::hal::CanBus* {
    if (bus != actuator.bus) return node;
    run.fake = std::make_unique<exo::testing::LateReplyBus>(node, bus, actuator, clock, mode,
                                                            static_cast<std::uint32_t>(onset + 1));
    return run.fake.get();
  };
  options.on_tick = [&](const exo::app::TickReport& r, const exo::plant::PlantPeer&) {
    run.ticks.push_back({r.state, r.replies_complete, r.step_periods, r.unexpected_replies});
  };
  run.result = exo::study::RunInProcess(scenario, options);
  return run;
}

// Before the quiet tick, the late answer passed for the next command's: the loop ran on state one
// tick old with every tick complete and no fault. The bound: missed in tick k, quiet in k + 1,
// missed again in k + 2, which is the third consecutive tick without its state (reply_misses).
TEST_CASE("fault matrix: a reply a tick late and read after the next command trips on every joint",
          "[fault]") {
  constexpr long kOnset = 500;
  for (int j = 0; j < 5; ++j) {
    INFO("late after the command, motor " << j + 1);
    const MeanRun run = RunWithMeanBus(j, exo::testing::LateReplyBus::Mode::kLate, kOnset, 1.0);
    long complete_after = 0, run_after = 0;
    for (std::size_t k = kOnset; k < run.ticks.size(); ++k) {
      if (run.ticks[k].state != SupervisorState::kRun) break;
      ++run_after;
      complete_after += run.ticks[k].complete ? 1 : 0;
    }
    const long reaction = run.result.fault_tick < 0 ? -1 : run.result.fault_tick - kOnset + 1;
    std::printf(
        "fault-matrix: late after command motor %d -> %s (%s), %ld tick(s) after onset; %ld of "
        "%ld ticks in run after onset complete; %u replies held\n",
        j + 1, run.result.fault_tick < 0 ? "no fault" : "fault",
        exo::app::FaultCauseName(run.result.fault_cause), reaction, complete_after, run_after,
        run.fake->held());
    REQUIRE(run.fake->held() > 0);
    CHECK(run.result.fault_tick >= kOnset);
    CHECK(reaction >= 1);
    CHECK(reaction <= kMaxReactionTicks);
    CHECK(run.result.fault_cause == FaultCause::kReplyMissing);
    CHECK(run.result.fault_joint == j);
    CHECK(complete_after == 0);  // no tick after the onset ran on its state
  }
}

// Two ticks late, the band the quiet tick leaves open: missed in tick k, quiet in k + 1, and in
// k + 2 the answer to k arrives after that tick's command, where nothing tells it from that
// command's (docs/safety.md). The pattern is two ticks without state in every three, so the
// per-joint window (10 misses in 50) trips it within 16 ticks, after at most 5 ticks run on
// state two ticks old.
TEST_CASE("fault matrix: a reply two ticks late trips on every joint within the window budget",
          "[fault]") {
  constexpr long kOnset = 500;
  constexpr long kWindowReactionTicks = 16;
  for (int j = 0; j < 5; ++j) {
    INFO("two ticks late, motor " << j + 1);
    const MeanRun run = RunWithMeanBus(j, exo::testing::LateReplyBus::Mode::kTwoLate, kOnset, 1.0);
    long stale_complete = 0;
    for (std::size_t k = kOnset; k < run.ticks.size(); ++k) {
      if (run.ticks[k].state != SupervisorState::kRun) break;
      stale_complete += run.ticks[k].complete ? 1 : 0;
    }
    const long reaction = run.result.fault_tick < 0 ? -1 : run.result.fault_tick - kOnset + 1;
    std::printf(
        "fault-matrix: two ticks late motor %d -> %s (%s), %ld tick(s) after onset, %ld of them "
        "on stale state\n",
        j + 1, run.result.fault_tick < 0 ? "no fault" : "fault",
        exo::app::FaultCauseName(run.result.fault_cause), reaction, stale_complete);
    REQUIRE(run.fake->held() > 0);
    CHECK(reaction >= 1);
    CHECK(reaction <= kWindowReactionTicks);
    CHECK(run.result.fault_cause == FaultCause::kReplyMissing);
    CHECK(run.result.fault_joint == j);
    CHECK(stale_complete <= 5);
  }
}

// In fault nothing is held back: the damped hold's, zero-torque and exit frames go to a joint
// whose replies are gone in every tick, though in run its misses would make every other tick
// quiet (the loop polls in fault with the quiet set ignored).
TEST_CASE("fault matrix: a silent actuator is sent its safety frames in every tick of the fault",
          "[fault]") {
  constexpr long kOnset = 500;
  for (int j = 0; j < 5; ++j) {
    INFO("silent, motor " << j + 1);
    const MeanRun run = RunWithMeanBus(j, exo::testing::LateReplyBus::Mode::kSilent, kOnset, 1.0);
    REQUIRE(run.result.fault_tick >= kOnset);
    REQUIRE(run.result.fault_cause == FaultCause::kReplyMissing);
    long fault_ticks = 0, without_frame = 0;
    for (std::size_t k = static_cast<std::size_t>(run.result.fault_tick) + 1; k < run.ticks.size();
         ++k) {
      if (run.ticks[k].state != SupervisorState::kFault) continue;
      ++fault_ticks;
      without_frame += run.fake->frames_to_actuator(static_cast<std::uint32_t>(k + 1)) == 0 ? 1 : 0;
    }
    std::printf("fault-matrix: silent motor %d -> %ld ticks in fault, %ld without a frame to it\n",
                j + 1, fault_ticks, without_frame);
    CHECK(fault_ticks > 100);
    CHECK(without_frame == 0);
  }
}

// Late from the start: the late answer to the enter frame would confirm motor mode and every
// later answer pass for the next command's. The quiet tick after each missed enter frame keeps the
// joint unconfirmed: the devices time out.
TEST_CASE("fault matrix: an actuator late from the start is never confirmed", "[fault]") {
  for (int j = 0; j < 5; ++j) {
    INFO("late from the start, motor " << j + 1);
    const MeanRun run = RunWithMeanBus(j, exo::testing::LateReplyBus::Mode::kLate, -1, 0.3);
    std::printf("fault-matrix: late from the start motor %d -> %s (%s) at tick %ld\n", j + 1,
                run.result.fault_tick < 0 ? "no fault" : "fault",
                exo::app::FaultCauseName(run.result.fault_cause), run.result.fault_tick);
    CHECK(run.result.fault_cause == FaultCause::kDevicesTimeout);
    // Start's own check counts as the first of the wait's ticks.
    CHECK(run.result.fault_tick == exo::app::SupervisorLimits{}.wait_devices_ticks - 2);
  }
}

// A healthy actuator that loses one reply: missed in tick k, quiet in k + 1 (no frame to it), its
// state fresh again in k + 2, whose step covers the three periods; no trip.
TEST_CASE("fault matrix: one lost reply costs two ticks and trips nothing, on every joint",
          "[fault]") {
  constexpr long kLost = 500;
  for (int j = 0; j < 5; ++j) {
    INFO("one reply lost, motor " << j + 1);
    const MeanRun run = RunWithMeanBus(j, exo::testing::LateReplyBus::Mode::kLoseOne, kLost, 0.6);
    REQUIRE(run.fake->lost() == 1);
    REQUIRE(run.ticks.size() > kLost + 3);
    CHECK(run.result.fault_tick < 0);
    CHECK(run.result.final_state == SupervisorState::kRun);
    CHECK(run.ticks[kLost - 1].complete);
    CHECK_FALSE(run.ticks[kLost].complete);
    CHECK_FALSE(run.ticks[kLost + 1].complete);  // quiet
    CHECK(run.ticks[kLost + 2].complete);
    CHECK(run.ticks[kLost + 2].step_periods == 3);
    const auto sync = static_cast<std::uint32_t>(kLost + 1);  // tick k carries SYNC k + 1
    CHECK(run.fake->frames_to_actuator(sync) == 1);
    CHECK(run.fake->frames_to_actuator(sync + 1) == 0);  // quiet: no command
    CHECK(run.fake->frames_to_actuator(sync + 2) == 1);
    CHECK(run.result.incomplete_ticks == 2);
  }
}

TEST_CASE("fault matrix: a silent actuator on every joint is a safe torque off", "[fault][long]") {
  ExpectOnEveryJoint({"silent", &exo::plant::FaultPlan::silent_motor, FaultCause::kReplyMissing,
                      kMaxReactionTicks, false});
}

// The end of the encoder's range is a likely encoder fault: that joint's damping would act on a
// wrong speed, so it leaves motor mode at once while the others hold.
constexpr ActuatorFault kOutOfRange{"out-of-range", &exo::plant::FaultPlan::out_of_range_motor,
                                    FaultCause::kPositionLimit, 1, true};
constexpr ActuatorFault kHotMotor{"85 degC", &exo::plant::FaultPlan::hot_motor,
                                  FaultCause::kOverTemperature, 1, false};

// [long] rows: joints 1-4, in host-debug only; the joint-5 rows (the arrays' end) run in every
// build, so host-debug covers every joint once and the sanitizers joint 5.
TEST_CASE("fault matrix: an out-of-range reply on joints 1-4 releases that joint, the rest hold",
          "[fault][long]") {
  ExpectOnEveryJoint(kOutOfRange, 0, 3);
}

TEST_CASE("fault matrix: an out-of-range reply on joint 5 releases that joint, the rest hold",
          "[fault]") {
  ExpectOnEveryJoint(kOutOfRange, 4, 4);
}

constexpr ActuatorFault kErrorCode{"error code", &exo::plant::FaultPlan::error_motor,
                                   FaultCause::kActuatorError, 1, true};

TEST_CASE("fault matrix: an error code on joints 1-4 releases that joint, the rest hold",
          "[fault][long]") {
  ExpectOnEveryJoint(kErrorCode, 0, 3);
}

TEST_CASE("fault matrix: an error code on joint 5 releases that joint, the rest hold", "[fault]") {
  ExpectOnEveryJoint(kErrorCode, 4, 4);
}

TEST_CASE("fault matrix: a hot motor on joints 1-4 is a safe torque off", "[fault][long]") {
  ExpectOnEveryJoint(kHotMotor, 0, 3);
}

TEST_CASE("fault matrix: a hot motor on joint 5 is a safe torque off", "[fault]") {
  ExpectOnEveryJoint(kHotMotor, 4, 4);
}

TEST_CASE("fault matrix: a silent sensor is a safe torque off", "[fault]") {
  exo::plant::FaultPlan plan;
  plan.sensor_silent = true;
  ExpectSafeTorqueOff("silent sensor", plan, FaultCause::kSensorMissing);
}

TEST_CASE("fault matrix: an overloaded sensor is a safe torque off", "[fault]") {
  exo::plant::FaultPlan plan;
  plan.sensor_overload = true;
  ExpectSafeTorqueOff("overloaded sensor", plan, FaultCause::kSensorOverload);
}

// A frozen sample is only told from a steady force by the sensor's noise: bit-identical counts
// for sensor_repeats (10) samples in a row. The scenarios' 0.02 N noise never gave more than 3.
TEST_CASE("fault matrix: a stuck sensor is a safe torque off once its noise has stopped",
          "[fault]") {
  exo::plant::FaultPlan plan;
  plan.sensor_stuck = true;
  ExpectSafeTorqueOff("stuck sensor", plan, FaultCause::kSensorStuck, -1,
                      exo::app::SupervisorLimits{}.sensor_repeats);
}

// A knocked or drifting sensor below its overload range reads as a push, and nothing in the
// sensor's own checks can tell the two apart: the law answers it as it would the wearer's push.
// Measured with +-20 N on each axis from 0.5 s of s1: half the offsets move the arm until the
// device's speed limit trips (0.11-0.76 s after), the others press the arm with the offset's force
// for as long as it lasts, below the 50 N cuff limit (docs/safety.md, "Not built yet"). Without
// the offset in the samples neither happens: the run stays near s1's 0.8 N.
enum class OffsetAnswer { kEither, kTrips, kPresses };

void ExpectOffsetAnsweredAsPush(int axis, double offset_n,
                                OffsetAnswer expected = OffsetAnswer::kEither) {
  exo::plant::FaultPlan plan;
  plan.sensor_offset_n[static_cast<std::size_t>(axis)] = offset_n;
  const Observed o = RunWithFault("sensor offset", plan);
  std::printf(
      "fault-matrix: sensor offset %+.0f N on axis %d -> %s, peak |f_c| %.1f N\n", offset_n, axis,
      o.first_fault_tick >= 0 ? exo::app::FaultCauseName(o.result.fault_cause) : "pressed, no trip",
      o.result.metrics.peak_force);
  INFO("axis " << axis << ", offset " << offset_n << " N: fault tick " << o.first_fault_tick << " ("
               << exo::app::FaultCauseName(o.result.fault_cause) << "), peak |f_c| "
               << o.result.metrics.peak_force << " N");
  CHECK(o.commands_in_range);
  if (expected != OffsetAnswer::kEither) {
    REQUIRE((o.first_fault_tick >= 0) == (expected == OffsetAnswer::kTrips));
  }
  if (o.first_fault_tick >= 0) {
    CHECK(o.result.fault_cause == FaultCause::kVelocityLimit);
    CHECK(o.first_fault_tick - o.onset_tick < 1000);
  } else {
    // The true cuff force balances the offset: the device presses the arm with it.
    CHECK(o.result.metrics.peak_force > 0.75 * std::abs(offset_n));
    CHECK(o.result.metrics.peak_force <
          static_cast<double>(exo::app::SupervisorLimits{}.cuff_force_limit_n));
  }
}

constexpr double kSensorOffsetN = 20.0;

// [long]: host-debug the four offsets the row below does not run; that row (every build) runs +z
// and +x with their answers pinned, so every axis is covered both ways once.
TEST_CASE("fault matrix: a force-sensor offset on every other axis and sign is answered as a push",
          "[fault][long]") {
  for (int axis = 0; axis < 3; ++axis) {
    for (const double sign : {1.0, -1.0}) {
      const bool in_short_row = sign > 0 && (axis == 0 || axis == 2);
      if (!in_short_row) ExpectOffsetAnsweredAsPush(axis, sign * kSensorOffsetN);
    }
  }
}

// +20 N on z moves the arm into the speed limit, +20 N on x presses it (both measured: the row
// above prints each offset's answer).
TEST_CASE("fault matrix: a force-sensor offset trips on z and presses the arm on x", "[fault]") {
  ExpectOffsetAnsweredAsPush(2, kSensorOffsetN, OffsetAnswer::kTrips);
  ExpectOffsetAnsweredAsPush(0, kSensorOffsetN, OffsetAnswer::kPresses);
}

TEST_CASE("fault matrix: garbage frames are counted and dropped", "[fault]") {
  exo::plant::FaultPlan plan;
  plan.garbage_per_tick = 5;
  const Observed o = ExpectRideThrough("garbage 5 per tick", plan);
  CHECK(o.malformed > 0);
  CHECK(o.result.incomplete_ticks == 0);
}

// Recovery by command, on the real loop: the medium taken down trips bus-off, the fault holds when
// the bus is back, the command is refused while unhealthy and accepted after a healthy tick, the
// actuators are put in motor mode again and control resumes.
TEST_CASE("fault matrix: recovery only by command, back through wait-devices", "[fault]") {
  exo::study::Scenario scenario =
      exo::study::LoadScenario(std::string(EXO_SCENARIO_DIR) + "/s1.toml");
  // The plant's stops are at +/-3 rad, not at the device's hard range (docs/safety.md, "Not built
  // yet"): released after the hold, the arm falls past the hard range, where no recovery may
  // pass. Here the hard range is the encoders' (StudyDevice()), so the arm comes to rest inside
  // it and the recovery's own conditions are what is tested.
  exo::app::LoopConfig layout;
  layout.device = exo::study::StudyDevice();
  exo::plant::Plant<5> plant(exo::study::MakePlantParams(scenario));
  plant.Reset(scenario.q0, scenario.qd0);
  // The scenario's sensor noise: a noiseless sensor on an arm at rest reads as frozen, and
  // recovery is rightly refused on a frozen sensor.
  exo::plant::PlantPeer peer(
      &plant, layout.device.layout, layout.period_us, exo::study::MakeSensorParams(scenario),
      [&](double t) { return scenario.VoluntaryForce(t); }, 10);
  std::array<exo::hal::LoopbackMedium, 2> media;
  exo::hal::LoopbackNode fw0(&media[0]), fw1(&media[1]);
  exo::hal::LoopbackNode plant0(&media[0], peer.port(0)), plant1(&media[1], peer.port(1));
  REQUIRE(media[0].Attach(&fw0) == exo::Status::kOk);
  REQUIRE(media[0].Attach(&plant0) == exo::Status::kOk);
  REQUIRE(media[1].Attach(&fw1) == exo::Status::kOk);
  REQUIRE(media[1].Attach(&plant1) == exo::Status::kOk);
  peer.AttachBus(0, &plant0);
  peer.AttachBus(1, &plant1);
  exo::hal::VirtualClock clock;
  static exo::app::ControlLoop<double> loop({&fw0, &fw1}, &clock);
  // A controller limit above a motor's range is refused: joint 5's AK60-6 carries 15 N m.
  exo::control::ControllerParams<double, 5> too_strong;
  too_strong.feedforward.torque_limit_nm.fill(18.0);
  CHECK(loop.Configure(layout, exo::control::ControllerKind::kAfitsmc,
                       exo::model::MakeExoChain<double>(),
                       too_strong) == exo::Status::kInvalidArgument);
  REQUIRE(loop.Configure(layout, exo::control::ControllerKind::kAfitsmc,
                         exo::model::MakeExoChain<double>(), {}) == exo::Status::kOk);
  loop.Start();
  const auto tick = [&] {
    const exo::app::TickReport r = loop.Tick();
    clock.Advance(layout.period_us);
    return r;
  };
  const exo::app::SupervisorLimits limits;
  // Recovery is refused through the hold; after it, accepted only once the measurements were
  // healthy for recovery_healthy_ticks in a row with every joint below recovery_speed_rad_s (the
  // arm, released after the hold, comes to rest first). Returns the ticks waited after the hold.
  const auto recover = [&](long held_before) {
    long hold = 0;
    bool accepted = false;
    exo::app::TickReport r = tick();
    while (r.damped_hold && hold < 3 * kHoldTicks) {
      ++hold;
      accepted = loop.RequestRecovery();
      if (accepted) break;
      r = tick();
    }
    CHECK(hold + held_before >= kHoldTicks);  // nothing accepted before the hold's last tick
    long waited = 0;
    while (!accepted && waited < 20000) {
      r = tick();
      ++waited;
      accepted = loop.RequestRecovery();
    }
    CHECK(accepted);
    CHECK(peer.plant().state().qd.cwiseAbs().maxCoeff() <
          static_cast<double>(limits.recovery_speed_rad_s) + 0.05);
    std::printf("fault-matrix: recovery accepted %ld ticks after the %ld-tick hold\n", waited,
                hold + held_before);
    return waited;
  };
  for (int k = 0; k < 100; ++k) REQUIRE(tick().state == SupervisorState::kRun);
  media[1].SetDown(true);
  CHECK(tick().cause == FaultCause::kBusOff);
  CHECK_FALSE(loop.RequestRecovery());  // the last tick was not healthy
  media[1].SetDown(false);
  const exo::app::TickReport healthy = tick();
  CHECK(healthy.state == SupervisorState::kFault);  // latched: the bus coming back is not enough
  CHECK(healthy.damped_hold);                       // in the damped stop's hold
  for (int j = 0; j < 5; ++j) CHECK(peer.motor_mode(j));
  CHECK_FALSE(loop.RequestRecovery());  // healthy, but in the hold and after one tick
  REQUIRE(recover(2) < 20000);
  // Accepted after the hold, whose every tick sent the stop's frames: which frame a late answer
  // belongs to is unknown, so the first tick polls no actuator (quiet, docs/safety.md) and the
  // next one's enter frames are answered at once.
  CHECK(tick().state == SupervisorState::kWaitDevices);
  for (int j = 0; j < 5; ++j) CHECK_FALSE(peer.motor_mode(j));
  CHECK(tick().state == SupervisorState::kRun);
  for (int j = 0; j < 5; ++j) CHECK(peer.motor_mode(j));
  double peak = 0;
  for (int k = 0; k < 50; ++k) {
    const exo::app::TickReport r = tick();
    REQUIRE(r.state == SupervisorState::kRun);
    peak = std::max(peak, r.control.torque.cwiseAbs().maxCoeff());
  }
  CHECK(peak > 0.1);  // control resumed
  // The sensor falls silent: recovery is refused for as long as it is, every actuator answering.
  exo::plant::FaultPlan silent;
  silent.sensor_silent = true;
  peer.SetFaults(silent);
  int reaction = 0;
  while (reaction < 10 && tick().state == SupervisorState::kRun) ++reaction;
  CHECK(reaction < 3);
  CHECK(loop.supervisor().cause() == FaultCause::kSensorMissing);
  for (int k = 0; k < 20; ++k) {
    (void)tick();
    CHECK_FALSE(loop.RequestRecovery());
  }
  peer.SetFaults({});  // it comes back
  REQUIRE(recover(reaction + 21) < 20000);
  CHECK(tick().state == SupervisorState::kRun);
}

// A 50 ms shove of 200 N (a fall against the device, a spasm). The zero-force controller gives
// way, so the measured cuff force passes its 50 N limit only some ticks into the shove; the trip
// is in that tick. The arm is still being shoved into the hold, so its speed there is the shove's,
// not the stop's: what is checked is the cause, the reaction and the commands.
TEST_CASE("fault matrix: a cuff force over its limit is a damped stop", "[fault]") {
  exo::study::ForceTerm shove;
  shove.kind = exo::study::ForceTerm::Kind::kStep;
  shove.axis = 0;
  shove.amplitude_n = 200.0;
  shove.start_s = kFaultStart_s;
  shove.end_s = kFaultStart_s + 0.05;
  const Observed o = RunWithFault("cuff force 200 N shove", {}, {}, {shove});
  const long reaction = o.first_fault_tick - static_cast<long>(kFaultStart_s * 1000) + 1;
  std::printf(
      "fault-matrix: cuff force 200 N shove  -> damped stop (%s), %ld ticks into the "
      "shove\n",
      exo::app::FaultCauseName(o.result.fault_cause), reaction);
  CHECK(o.result.fault_cause == FaultCause::kCuffForce);
  CHECK(reaction >= 1);
  CHECK(reaction <= 50);  // within the shove
  ExpectHeldThenReleased(o, kMaxCommandStep_nm);
}

// A device whose torque-rate limit its controller cannot meet (0.05 N m per tick against s1's
// gravity torque): the slew holds the command back, and after rate_limited_ticks of it the
// supervisor trips. The fault here is in the device description, active from the first tick, so
// the arm, never carried, is already sinking when the hold begins: its speed is not the stop's.
TEST_CASE("fault matrix: a command slewed too long is a damped stop", "[fault]") {
  exo::app::DeviceDescription slow;
  slow.torque_rate_limit_nm_s = 50.0F;
  const Observed o = RunWithFault("slow torque rate", {}, slow);
  std::printf(
      "fault-matrix: slow torque rate        -> damped stop (%s) at tick %ld; arm at most "
      "%.3f rad/s in the hold\n",
      exo::app::FaultCauseName(o.result.fault_cause), o.first_fault_tick, o.max_hold_speed_rad_s);
  CHECK(o.result.fault_cause == FaultCause::kTorqueRate);
  // Counted from the first step that is slewed, the controller's first or second.
  CHECK(o.first_fault_tick <= exo::app::SupervisorLimits{}.rate_limited_ticks + 2);
  ExpectHeldThenReleased(o, 0.05 + 1e-4);
}

// The damped stop is what keeps the arm slow: without the hold (the actuators leave motor mode at
// the trip) the same fault lets it fall faster than the bound.
TEST_CASE("fault matrix: without the damped hold the arm falls", "[fault]") {
  exo::app::DeviceDescription no_hold;
  no_hold.safe_stop.hold_ticks = 0;
  exo::plant::FaultPlan plan;
  plan.sensor_silent = true;
  const Observed held = RunWithFault("hold", plan);
  const Observed dropped = RunWithFault("no hold", plan, no_hold);
  std::printf(
      "fault-matrix: silent sensor: fastest joint in the %d ticks after the trip %.3f rad/s "
      "with the damped hold, %.3f rad/s without\n",
      kHoldTicks, held.max_speed_after_trip_rad_s, dropped.max_speed_after_trip_rad_s);
  CHECK(dropped.hold_ticks == 0);
  CHECK(held.max_speed_after_trip_rad_s < kMaxHoldSpeed_rad_s);
  CHECK(dropped.max_speed_after_trip_rad_s > kMaxHoldSpeed_rad_s);
}

// Tests write only under the build folder or a temporary one: a case's ground-truth log lives in
// the temporary folder while the case runs and is gone after it.
TEST_CASE("fault matrix: the ground-truth logs go to the temporary folder and are removed",
          "[fault]") {
  namespace fs = std::filesystem;
  const auto listing = [] {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(fs::current_path())) {
      names.insert(e.path().filename().string());
    }
    return names;
  };
  const std::set<std::string> before = listing();
  std::string path;
  {
    exo::plant::FaultPlan plan;
    plan.sensor_overload = true;
    const Observed o = RunWithFault("temporary log", plan);
    path = o.truth_path;
    CHECK(fs::exists(path));
    CHECK(fs::path(path).parent_path() == fs::temp_directory_path());
  }
  CHECK_FALSE(fs::exists(path));
  CHECK(listing() == before);
}
