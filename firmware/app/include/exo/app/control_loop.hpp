// SPDX-License-Identifier: MIT
// The firmware application: the tick policy over the bus schedule (DESIGN.md section 2). Each
// tick the supervisor (supervisor.hpp, docs/safety.md) decides what the buses carry: waiting for
// the devices, the poll sends enter-motor-mode frames; running, the torques the controller
// computed in the previous tick, and the controller then computes the next ones from what came
// back, with the virtual walls' tau_d (soft_limits.hpp) and its command slewed to the torque-rate
// limit; in fault, the damped stop: the torque ramped to zero with the damping gain kd for the hold
// time, then zero torque and the exit frame to every actuator, every tick while the fault lasts.
// An actuator that reported an error code or the end of its encoder's range (a likely encoder
// fault: its speed, and so its damping, cannot be trusted) leaves motor mode at once instead.
// The frames themselves are bus_schedule.hpp's; the devices' ranges and units are the drivers'.
// Heap-free; the buses and the clock come from the board's composition root. Commands leaving here
// are always finite and inside the motor's torque range, and the controllers' torque limits are the
// motors' ranges (drivers::BusLayout::TorqueLimitNm).
#pragma once

#include <array>
#include <cstdint>

#include "exo/app/bus_schedule.hpp"
#include "exo/app/device.hpp"
#include "exo/app/soft_limits.hpp"
#include "exo/app/supervisor.hpp"
#include "exo/control/controller.hpp"
#include "exo/hal/can.hpp"
#include "exo/hal/clock.hpp"

namespace exo::app {

struct LoopConfig {
  DeviceDescription device{};            // the devices, their limits, the walls, the safe stop
  std::uint32_t period_us = 1000;        // control period
  std::uint32_t reply_timeout_us = 300;  // per poll round
  // Ticks a bus must report bus-off before the loop starts its recovery (and between retries):
  // 100 ms. The supervisor has tripped by then (a bus-off is a fault), so recovery only lets the
  // safe stop's frames out again; the hold-off keeps a shorted or unpowered bus from being
  // hammered with recoveries (each costs 128 x 11 bit times) and lets an intermittent fault show.
  std::uint32_t bus_off_recovery_ticks = 100;
};

struct TickReport {
  std::uint32_t tick = 0;
  bool replies_complete = false;                   // every actuator answered
  bool sensor_fresh = false;                       // a complete sample arrived this tick
  std::uint32_t malformed = 0;                     // frames dropped this tick
  std::uint32_t unexpected_replies = 0;            // late, duplicate or unsolicited replies dropped
  std::uint32_t tx_refused = 0;                    // frames a full transmit queue refused
  bool bus_recovery_requested = false;             // bus-off recovery started on some bus
  SupervisorState state = SupervisorState::kBoot;  // after this tick
  FaultCause cause = FaultCause::kNone;
  int fault_joint = -1;
  // Zero torque and the exit frame went to every actuator: every frame accepted and every bus
  // reported them gone (false on a stalled controller, whatever was attempted).
  bool safe_stop_sent = false;
  bool damped_hold = false;   // in fault, the hold: torque ramped to zero with kd, in motor mode
  bool rate_limited = false;  // the command was slewed to the torque-rate limit
  int sensor_repeats = 0;     // consecutive bit-identical sensor samples
  int step_periods = 0;       // control periods the controller's step covered (0: it did not step)
  bool temperature_warning = false;                   // a motor at or above its warning temperature
  control::ControlOutput<double, kJoints> control{};  // as double for logs, whatever the Scalar
};

// kReducers: the IT2 type reducers compiled in (a board ships control::kFirmwareReducers);
// kControllers: the controllers compiled in (a board ships its production controller only).
template <typename Scalar, control::ReducerSet kReducers = control::kAllReducers,
          control::ControllerSet kControllers = control::kEveryController>
class ControlLoop {
 public:
  using Joint = Eigen::Matrix<Scalar, kJoints, 1>;
  using Schedule = BusSchedule<Scalar>;

  ControlLoop(std::array<hal::CanBus*, kMaxBuses> buses, hal::Clock* clock)
      : bus_(buses, clock), clock_(clock) {}

  // The controllers' torque limits are the actuators' ranges of the device's layout; parameters
  // asking for more than a motor's range, or an invalid device, are refused.
  Status Configure(const LoopConfig& config, control::ControllerKind kind,
                   const model::Chain<Scalar, kJoints>& nominal,
                   const control::ControllerParams<Scalar, kJoints>& params) {
    const drivers::BusLayout& layout = config.device.layout;
    if (config.period_us == 0 || config.bus_off_recovery_ticks == 0 ||
        config.device.Validate() != Status::kOk) {
      return Status::kInvalidArgument;
    }
    control::ControllerParams<Scalar, kJoints> limited = params;
    for (int j = 0; j < kJoints; ++j) {
      const Scalar motor_limit = static_cast<Scalar>(layout.TorqueLimitNm(j));
      if (params.feedforward.torque_limit_nm[j] > motor_limit) {
        return Status::kInvalidArgument;
      }
      limited.feedforward.torque_limit_nm[j] = motor_limit;
    }
    Status status =
        bus_.Configure(layout, config.reply_timeout_us, config.device.safe_stop.kd_nms_rad);
    if (status != Status::kOk) {
      return status;
    }
    config_ = config;
    // Once, in double: 1e-6 alone is about one LSB of a Q11.20 scalar.
    period_s_ = static_cast<Scalar>(static_cast<double>(config.period_us) * 1e-6);
    torque_step_nm_ =
        static_cast<Scalar>(static_cast<double>(config.device.torque_rate_limit_nm_s) *
                            static_cast<double>(config.period_us) * 1e-6);
    status = controller_.Configure(kind, nominal, limited);
    if (status != Status::kOk) {
      return status;
    }
    command_.setZero();
    tick_ = 0;
    supervisor_.Configure(config.device.limits);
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

  // The explicit recovery command (docs/safety.md): accepted in fault once the damped hold is over
  // and the supervisor's recovery conditions hold (healthy ticks in a row, every joint slow); the
  // next ticks put the actuators in motor mode again.
  bool RequestRecovery() {
    if ((supervisor_.state() == SupervisorState::kFault && InDampedHold()) ||
        !supervisor_.RequestRecovery()) {
      return false;
    }
    confirmed_ = {};
    released_ = {};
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
      const bool holding = state == SupervisorState::kFault && InDampedHold();
      // In run, a joint that missed its last answer is quiet for this tick (bus_schedule.hpp):
      // unanswered, so the supervisor counts it missing. In fault every frame goes out.
      bus_.Poll(start_us, holding ? Schedule::PollFrame::kDamping : Schedule::PollFrame::kCommand,
                command_, &answered, released_, state == SupervisorState::kRun);
      report.replies_complete = true;
      for (const bool a : answered) {
        report.replies_complete = report.replies_complete && a;
      }
      if (state == SupervisorState::kRun) {
        RunController(answered, &report);
      } else {
        (void)supervisor_.CheckInputs(Health(answered));  // for the recovery's precondition
      }
      if (supervisor_.state() == SupervisorState::kFault) {
        MarkFaultedActuators(answered);
      }
    }
    report.malformed = bus_.traffic().malformed;
    report.unexpected_replies = bus_.traffic().unexpected_replies;
    report.sensor_fresh = bus_.sensor().fresh();
    report.sensor_repeats = bus_.sensor().repeats();
    bus_.ConsumeSensorSample();
    if (supervisor_.state() == SupervisorState::kFault) {
      const bool tripped_now = state != SupervisorState::kFault;
      if (tripped_now) {
        // Only a trip from run holds: actuators that never answered have nothing to brake.
        fault_ticks_ = state == SupervisorState::kRun ? 0 : config_.device.safe_stop.hold_ticks;
      }
      if (InDampedHold()) {
        // The damped stop: the torque falls to zero at the rate limit, with kd. Tripped in this
        // tick, the poll sent the last torques: the first damping frames go out now; later
        // ticks' polls carry them.
        SlewTowards(Joint::Zero(), 1, &command_);
        if (tripped_now) {
          bus_.SendDamping(command_, released_);
        }
        report.damped_hold = true;
      } else {
        command_.setZero();
        // After the hold (or without one), the exit frames. The poll has sent zero torque with kd,
        // or, tripped in this tick with no hold, the last torques: zero torque goes out first.
        report.safe_stop_sent = bus_.SafeStop(tripped_now);
      }
      if (fault_ticks_ < config_.device.safe_stop.hold_ticks) {
        ++fault_ticks_;  // counts to the hold's end only: a fault may last for days
      }
    } else if (supervisor_.state() != SupervisorState::kRun) {
      command_.setZero();
    }
    report.tx_refused = bus_.traffic().tx_refused;
    report.bus_recovery_requested = bus_.RecoverBusOff(config_.bus_off_recovery_ticks);
    report.control.torque = command_.template cast<double>();
    report.state = supervisor_.state();
    report.cause = supervisor_.cause();
    report.fault_joint = supervisor_.fault_joint();
    report.temperature_warning = supervisor_.temperature_warning();
    last_tick_overran_ = clock_->NowMicros() - start_us > config_.period_us;
    ++tick_;
    return report;
  }

  // Zero torque to every actuator, then the exit frame: the stop at shutdown (no hold). True if
  // every frame left (as TickReport::safe_stop_sent).
  bool Stop() {
    command_.setZero();
    return bus_.SafeStop(true);
  }

  const Supervisor& supervisor() const { return supervisor_; }
  const Joint& position() const { return bus_.position(); }
  const Joint& velocity() const { return bus_.velocity(); }
  const Joint& command() const { return command_; }
  std::uint32_t tick() const { return tick_; }
  const LoopConfig& config() const { return config_; }
  int RoundTripsPerTick() const { return config_.device.layout.RoundTripsPerTick(); }

 private:
  bool InDampedHold() const { return fault_ticks_ < config_.device.safe_stop.hold_ticks; }

  // In fault, an actuator that answered with an error code or with the end of its encoder's range
  // is released (latched until a recovery): damping it would brake on a speed that is not known.
  void MarkFaultedActuators(const JointFlags& answered) {
    for (int j = 0; j < kJoints; ++j) {
      const drivers::MitActuator& a = config_.device.layout.actuators[j];
      released_[j] =
          released_[j] || (answered[j] && (bus_.actuator_error()[j] != 0 ||
                                           a.AtRangeEnd(static_cast<float>(bus_.position()[j]))));
    }
  }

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

  // Moves `command` towards `target`, each joint by at most the torque-rate limit over `periods`;
  // true if some joint was held back.
  bool SlewTowards(const Joint& target, int periods, Joint* command) const {
    const Scalar max_step = torque_step_nm_ * static_cast<Scalar>(periods);
    bool limited = false;
    for (int j = 0; j < kJoints; ++j) {
      const Scalar step = target[j] - (*command)[j];
      if (step > max_step || step < -max_step) {
        (*command)[j] += step > Scalar(0) ? max_step : -max_step;
        limited = true;
      } else {
        (*command)[j] = target[j];
      }
    }
    return limited;
  }

  // Supervised control: inputs checked, the controller stepped only on a complete tick, its result
  // checked and slewed to the torque-rate limit; a missing reply (not yet a fault) holds the last
  // command for the tick (a drop to zero would be a torque step the rate limit forbids).
  void RunController(const JointFlags& answered, TickReport* report) {
    if (!supervisor_.CheckInputs(Health(answered))) {
      return;
    }
    if (!report->replies_complete) {
      report->control.status = Status::kTimeout;
      ++periods_since_step_;  // the supervisor trips before this passes its miss limit
      return;
    }
    control::Measurements<Scalar, kJoints> m;
    m.q = bus_.position();
    m.qd = bus_.velocity();
    m.cuff_force = bus_.force();
    m.desired_interaction_nm = WallTorque<Scalar, kJoints>(config_.device.walls, m.q, m.qd);
    // Honest time: after skipped ticks the step covers every period since the last one, so the
    // velocity change, the integrals and the operators' samples are not compressed into one.
    const Scalar dt_s = period_s_ * static_cast<Scalar>(periods_since_step_);
    report->step_periods = periods_since_step_;
    periods_since_step_ = 1;
    const auto out = controller_.Step(m, dt_s);
    const bool finite = out.status == Status::kOk && out.torque.allFinite();
    Joint slewed = command_;
    const bool rate_limited = finite && SlewTowards(out.torque, report->step_periods, &slewed);
    report->rate_limited = rate_limited;
    if (!supervisor_.CheckOutputs(finite, out.saturated, rate_limited)) {
      return;
    }
    command_ = slewed;
    report->control.error = out.error.template cast<double>();
    report->control.surface = out.surface.template cast<double>();
    report->control.gain1 = out.gain1.template cast<double>();
    report->control.gain2 = out.gain2.template cast<double>();
    report->control.port_energy_j = static_cast<double>(out.port_energy_j);
    report->control.active_scale = static_cast<double>(out.active_scale);
    report->control.status = out.status;
    report->control.saturated = out.saturated;
  }

  Schedule bus_;
  hal::Clock* clock_;
  LoopConfig config_{};
  control::Controller<Scalar, kJoints, 21, kReducers, kControllers> controller_;
  Joint command_ = Joint::Zero();
  bool last_tick_overran_ = false;
  JointFlags confirmed_{};  // answered the enter frame
  JointFlags released_{};   // out of motor mode for the fault: the actuator itself faulted
  Supervisor supervisor_;
  Scalar period_s_ = Scalar(0);        // control period [s]
  Scalar torque_step_nm_ = Scalar(0);  // the torque-rate limit over one period [N m]
  int fault_ticks_ = 0;                // ticks since the last trip, up to the hold's length
  int periods_since_step_ = 1;         // control periods since the controller last stepped
  std::uint32_t tick_ = 0;
};

}  // namespace exo::app
