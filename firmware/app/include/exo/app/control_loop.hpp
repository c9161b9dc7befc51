// SPDX-License-Identifier: MIT
// The firmware application: the tick policy over the bus schedule (DESIGN.md section 2). Each
// tick the supervisor (supervisor.hpp, docs/safety.md) decides what the buses carry: waiting for
// the devices, the poll sends enter-motor-mode frames; running, the torques the controller
// computed in the previous tick, and the controller then computes the next ones from what came
// back; in fault, zero torque followed by the exit frame to every actuator, every tick while the
// fault lasts. The frames themselves are bus_schedule.hpp's; the devices' ranges and units are
// the drivers'. Heap-free; the buses and the clock come from the board's composition root.
// Commands leaving here are always finite and inside the motor's torque range, and the
// controllers' torque limits are the motors' ranges (drivers::BusLayout::TorqueLimitNm).
#pragma once

#include <array>
#include <cstdint>

#include "exo/app/bus_schedule.hpp"
#include "exo/app/supervisor.hpp"
#include "exo/control/controller.hpp"
#include "exo/hal/can.hpp"
#include "exo/hal/clock.hpp"

namespace exo::app {

struct LoopConfig {
  drivers::BusLayout layout{};           // which device sits where
  std::uint32_t period_us = 1000;        // control period
  std::uint32_t reply_timeout_us = 300;  // per poll round
  SupervisorLimits limits{};
};

struct TickReport {
  std::uint32_t tick = 0;
  bool replies_complete = false;                   // every actuator answered
  bool sensor_fresh = false;                       // a complete sample arrived this tick
  std::uint32_t malformed = 0;                     // frames dropped this tick
  std::uint32_t unexpected_replies = 0;            // late, duplicate or unsolicited replies dropped
  SupervisorState state = SupervisorState::kBoot;  // after this tick
  FaultCause cause = FaultCause::kNone;
  int fault_joint = -1;
  bool safe_stop_sent = false;  // zero torque and the exit frame went to every actuator
  int sensor_repeats = 0;       // consecutive bit-identical sensor samples
  int step_periods = 0;  // control periods the controller's step covered (0: it did not step)
  bool temperature_warning = false;                   // a motor at or above its warning temperature
  control::ControlOutput<double, kJoints> control{};  // as double for logs, whatever the Scalar
};

// kReducers: the IT2 type reducers compiled in (a board ships control::kFirmwareReducers).
template <typename Scalar, control::ReducerSet kReducers = control::kAllReducers>
class ControlLoop {
 public:
  using Joint = Eigen::Matrix<Scalar, kJoints, 1>;
  using Schedule = BusSchedule<Scalar>;

  ControlLoop(std::array<hal::CanBus*, kMaxBuses> buses, hal::Clock* clock)
      : bus_(buses, clock), clock_(clock) {}

  // The controllers' torque limits are replaced by the actuators' ranges of `config.layout`.
  Status Configure(const LoopConfig& config, control::ControllerKind kind,
                   const model::Chain<Scalar, kJoints>& nominal,
                   const control::ControllerParams<Scalar, kJoints>& params) {
    if (config.period_us == 0) {
      return Status::kInvalidArgument;
    }
    Status status = bus_.Configure(config.layout, config.reply_timeout_us);
    if (status != Status::kOk) {
      return status;
    }
    control::ControllerParams<Scalar, kJoints> limited = params;
    for (int j = 0; j < kJoints; ++j) {
      limited.feedforward.torque_limit_nm[j] = static_cast<Scalar>(config.layout.TorqueLimitNm(j));
    }
    config_ = config;
    // Once, in double: 1e-6 alone is about one LSB of a Q11.20 scalar.
    period_s_ = static_cast<Scalar>(static_cast<double>(config.period_us) * 1e-6);
    status = controller_.Configure(kind, nominal, limited);
    if (status != Status::kOk) {
      return status;
    }
    command_.setZero();
    tick_ = 0;
    supervisor_.Configure(config.limits);
    return Status::kOk;
  }

  // Boots the supervisor, puts every actuator in motor mode (their answers confirm it) and starts
  // and biases the sensor. Running once every actuator answered; otherwise the ticks retry.
  void Start() {
    supervisor_.Boot();
    confirmed_ = {};
    bus_.StartDevices(&confirmed_);
    controller_.Reset();
    periods_since_step_ = 1;
    supervisor_.DevicesChecked(AllConfirmed());
  }

  // The explicit recovery command (docs/safety.md): accepted in fault once a tick was healthy;
  // the next ticks put the actuators in motor mode again.
  bool RequestRecovery() {
    if (!supervisor_.RequestRecovery()) {
      return false;
    }
    confirmed_ = {};
    command_.setZero();
    controller_.Reset();
    periods_since_step_ = 1;
    return true;
  }

  TickReport Tick() {
    TickReport report;
    report.tick = tick_;
    const std::uint64_t start_us = clock_->NowMicros();
    bus_.BeginTick(tick_);
    const SupervisorState state = supervisor_.state();
    if (state == SupervisorState::kWaitDevices) {
      bus_.Poll(start_us, Schedule::PollFrame::kEnter, command_, &confirmed_);
      supervisor_.DevicesChecked(AllConfirmed());
    } else {
      JointFlags answered{};
      bus_.Poll(start_us, Schedule::PollFrame::kCommand, command_, &answered);
      report.replies_complete = true;
      for (const bool a : answered) {
        report.replies_complete = report.replies_complete && a;
      }
      if (state == SupervisorState::kRun) {
        RunController(answered, &report);
      } else {
        (void)supervisor_.CheckInputs(Health(answered));  // for the recovery's precondition
      }
    }
    report.malformed = bus_.traffic().malformed;
    report.unexpected_replies = bus_.traffic().unexpected_replies;
    report.sensor_fresh = bus_.sensor().fresh();
    report.sensor_repeats = bus_.sensor().repeats();
    bus_.ConsumeSensorSample();
    if (supervisor_.state() != SupervisorState::kRun) {
      command_.setZero();
    }
    if (supervisor_.state() == SupervisorState::kFault) {
      // Already in fault, the poll has just sent zero torque: the exit frames follow. Tripped in
      // this tick, the poll sent the last torques: zero torque goes out first.
      bus_.SafeStop(state != SupervisorState::kFault);
      report.safe_stop_sent = true;
    }
    report.control.torque = command_.template cast<double>();
    report.state = supervisor_.state();
    report.cause = supervisor_.cause();
    report.fault_joint = supervisor_.fault_joint();
    report.temperature_warning = supervisor_.temperature_warning();
    last_tick_overran_ = clock_->NowMicros() - start_us > config_.period_us;
    ++tick_;
    return report;
  }

  // Zero torque to every actuator, then the exit frame: the safe stop.
  void Stop() {
    command_.setZero();
    bus_.SafeStop(true);
  }

  const Supervisor& supervisor() const { return supervisor_; }
  const Joint& position() const { return bus_.position(); }
  const Joint& velocity() const { return bus_.velocity(); }
  const Joint& command() const { return command_; }
  std::uint32_t tick() const { return tick_; }
  const LoopConfig& config() const { return config_; }
  int RoundTripsPerTick() const { return config_.layout.RoundTripsPerTick(); }

 private:
  bool AllConfirmed() const {
    bool all = true;
    for (const bool c : confirmed_) all = all && c;
    return all;
  }

  TickHealth Health(const JointFlags& answered) const {
    TickHealth h;
    for (int j = 0; j < kJoints; ++j) {
      h.replied[j] = answered[j];
      h.position_rad[j] = static_cast<float>(bus_.position()[j]);
      h.velocity_rad_s[j] = static_cast<float>(bus_.velocity()[j]);
      h.actuator_error[j] = bus_.actuator_error()[j];
      h.temperature_known[j] = bus_.temperature_known()[j];
      h.temperature_c[j] = bus_.temperature_c()[j];
    }
    h.cuff_force_n = bus_.force().template cast<float>().norm();
    h.sensor_fresh = bus_.sensor().fresh();
    h.sensor_overload = bus_.sensor().overload();
    h.sensor_repeats = bus_.sensor().repeats();
    h.force_finite = bus_.force().allFinite();
    h.bus_off = bus_.bus_off();
    h.overrun = last_tick_overran_;
    return h;
  }

  // Supervised control: inputs checked, the controller stepped only on a complete tick, its result
  // checked; a missing reply (not yet a fault) commands zero torque for the tick.
  void RunController(const JointFlags& answered, TickReport* report) {
    if (!supervisor_.CheckInputs(Health(answered))) {
      return;
    }
    if (!report->replies_complete) {
      command_.setZero();
      report->control.status = Status::kTimeout;
      ++periods_since_step_;  // the supervisor trips before this passes its miss limit
      return;
    }
    control::Measurements<Scalar, kJoints> m;
    m.q = bus_.position();
    m.qd = bus_.velocity();
    m.cuff_force = bus_.force();
    // Honest time: after skipped ticks the step covers every period since the last one, so the
    // velocity change, the integrals and the operators' samples are not compressed into one.
    const Scalar dt_s = period_s_ * static_cast<Scalar>(periods_since_step_);
    report->step_periods = periods_since_step_;
    periods_since_step_ = 1;
    const auto out = controller_.Step(m, dt_s);
    const bool finite = out.status == Status::kOk && out.torque.allFinite();
    if (!supervisor_.CheckOutputs(finite, out.saturated)) {
      return;
    }
    command_ = out.torque;
    report->control.error = out.error.template cast<double>();
    report->control.surface = out.surface.template cast<double>();
    report->control.gain1 = out.gain1.template cast<double>();
    report->control.gain2 = out.gain2.template cast<double>();
    report->control.status = out.status;
    report->control.saturated = out.saturated;
  }

  Schedule bus_;
  hal::Clock* clock_;
  LoopConfig config_{};
  control::Controller<Scalar, kJoints, 21, kReducers> controller_;
  Joint command_ = Joint::Zero();
  bool last_tick_overran_ = false;
  JointFlags confirmed_{};  // answered the enter frame
  Supervisor supervisor_;
  Scalar period_s_ = Scalar(0);  // control period [s]
  int periods_since_step_ = 1;   // control periods since the controller last stepped
  std::uint32_t tick_ = 0;
};

}  // namespace exo::app
