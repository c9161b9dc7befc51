// SPDX-License-Identifier: MIT
// The firmware application: one control tick over the CAN buses (DESIGN.md section 2).
//   1. SYNC (tick counter mod 256) on every bus;
//   2. the force sensor's two frames for this tick (the latest complete sample is used);
//   3. one MIT command per actuator (the torque computed in the previous tick), each answered at
//      once with its state: the commands on different buses are sent together and their replies
//      collected together, since the buses are independent;
//   4. the controller computes the torques for the next tick.
// Heap-free; the buses and the clock come from the board's composition root. Commands leaving
// here are always finite and inside the motor's torque range. The supervisor (supervisor.hpp,
// docs/safety.md) decides each tick: waiting for the devices, the tick polls with enter-motor-mode
// frames; running, with the torques; in fault, with zero torque followed by the exit frame to
// every actuator, every tick while the fault lasts. A reply counts only for a motor polled in this
// tick and not yet answered: late, duplicate or unsolicited replies are counted and dropped.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "exo/control/controller.hpp"
#include "exo/drivers/mit_motor.hpp"
#include "exo/drivers/rft_sensor.hpp"
#include "exo/drivers/sync_frame.hpp"
#include "exo/hal/can.hpp"
#include "exo/hal/clock.hpp"
#include "supervisor.hpp"

namespace exo::app {

inline constexpr int kJoints = 5;
inline constexpr int kMaxBuses = 2;

struct MotorConfig {
  std::uint8_t bus = 0;
  std::uint8_t can_id = 1;
  drivers::MitRanges ranges = drivers::kAk80_9;
};

// Default layout: bus 0 = motors 1-3, bus 1 = motors 4-5 and the sensor (DESIGN.md section 2).
struct LoopConfig {
  int buses = 2;
  std::array<MotorConfig, kJoints> motors = {{{0, 1, drivers::kAk80_9},
                                              {0, 2, drivers::kAk80_9},
                                              {0, 3, drivers::kAk80_9},
                                              {1, 4, drivers::kAk80_9},
                                              {1, 5, drivers::kAk60_6}}};
  std::uint8_t sensor_bus = 1;
  std::uint32_t period_us = 1000;          // control period
  std::uint32_t reply_timeout_us = 300;    // per poll round
  SupervisorLimits limits{};
};

struct TickReport {
  std::uint32_t tick = 0;
  bool replies_complete = false;  // every actuator answered
  bool sensor_fresh = false;      // a complete sample arrived this tick
  std::uint32_t malformed = 0;    // frames dropped this tick
  std::uint32_t unexpected_replies = 0;  // late, duplicate or unsolicited replies dropped
  SupervisorState state = SupervisorState::kBoot;  // after this tick
  FaultCause cause = FaultCause::kNone;
  int fault_joint = -1;
  bool safe_stop_sent = false;    // zero torque and the exit frame went to every actuator
  int sensor_repeats = 0;         // consecutive bit-identical sensor samples
  control::ControlOutput<double, kJoints> control{};  // as double for logs, whatever the Scalar
};

template <typename Scalar>
class ControlLoop {
 public:
  using Joint = Eigen::Matrix<Scalar, kJoints, 1>;

  ControlLoop(std::array<hal::CanBus*, kMaxBuses> buses, hal::Clock* clock)
      : buses_(buses), clock_(clock) {}

  Status Configure(const LoopConfig& config, control::ControllerKind kind,
                   const model::Chain<Scalar, kJoints>& nominal,
                   const control::ControllerParams<Scalar, kJoints>& params) {
    if (config.buses < 1 || config.buses > kMaxBuses || config.sensor_bus >= config.buses ||
        config.period_us == 0) {
      return Status::kInvalidArgument;
    }
    for (const MotorConfig& m : config.motors) {
      if (m.bus >= config.buses || m.can_id == 0 || m.can_id > 0x7F) {
        return Status::kInvalidArgument;
      }
    }
    for (int b = 0; b < config.buses; ++b) {
      if (buses_[b] == nullptr) {
        return Status::kInvalidArgument;
      }
    }
    config_ = config;
    // Once, in double: 1e-6 alone is about one LSB of a Q11.20 scalar.
    period_s_ = static_cast<Scalar>(static_cast<double>(config.period_us) * 1e-6);
    const Status status = controller_.Configure(kind, nominal, params);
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
    for (int j = 0; j < kJoints; ++j) {
      SendOn(config_.motors[j].bus, EnterFrame(j));
      std::array<bool, kJoints> only_j{};
      only_j[j] = true;
      DrainOneReply(config_.motors[j].bus, only_j);
    }
    SendOn(config_.sensor_bus, drivers::EncodeRftCommand(drivers::kRftSetBias));
    SendOn(config_.sensor_bus, drivers::EncodeRftCommand(drivers::kRftStart));
    controller_.Reset();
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
    return true;
  }

  TickReport Tick() {
    TickReport report;
    report.tick = tick_;
    const std::uint64_t start_us = clock_->NowMicros();
    bus_off_ = false;
    for (int b = 0; b < config_.buses; ++b) {
      SendOn(b, drivers::EncodeSync(static_cast<std::uint8_t>(tick_ & 0xFF)));
    }
    const SupervisorState state = supervisor_.state();
    if (state == SupervisorState::kWaitDevices) {
      Poll(start_us, PollFrame::kEnter, &confirmed_, &report);
      supervisor_.DevicesChecked(AllConfirmed());
    } else {
      std::array<bool, kJoints> answered{};
      Poll(start_us, PollFrame::kCommand, &answered, &report);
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
    report.sensor_fresh = sensor_fresh_;
    report.sensor_repeats = sensor_repeats_;
    sensor_fresh_ = false;
    if (supervisor_.state() != SupervisorState::kRun) {
      command_.setZero();
    }
    if (supervisor_.state() == SupervisorState::kFault) {
      // Already in fault, the poll has just sent zero torque: the exit frames follow. Tripped in
      // this tick, the poll sent the last torques: zero torque goes out first.
      const bool zero_sent = state == SupervisorState::kFault;
      SendSafeStop(!zero_sent);
      report.safe_stop_sent = true;
      std::array<bool, kJoints> all{};
      all.fill(true);
      std::array<bool, kJoints> ignored{};
      DrainReplies(all, &ignored, (zero_sent ? 1 : 2) * kJoints);  // the next tick starts from silence
    }
    report.control.torque = command_.template cast<double>();
    report.state = supervisor_.state();
    report.cause = supervisor_.cause();
    report.fault_joint = supervisor_.fault_joint();
    last_tick_overran_ = clock_->NowMicros() - start_us > config_.period_us;
    ++tick_;
    return report;
  }

  // Zero torque to every actuator, then the exit frame: the safe stop.
  void Stop() {
    SendSafeStop(true);
    std::array<bool, kJoints> all{};
    all.fill(true);
    std::array<bool, kJoints> ignored{};
    DrainReplies(all, &ignored, 2 * kJoints);
  }

  const Supervisor& supervisor() const { return supervisor_; }
  const Joint& position() const { return position_; }
  const Joint& velocity() const { return velocity_; }
  const Joint& command() const { return command_; }
  std::uint32_t tick() const { return tick_; }
  const LoopConfig& config() const { return config_; }

  // Waits for replies per tick: the motors of a bus share the reply ID, so they are polled one at
  // a time, while the buses overlap; the bus with the most motors sets the count.
  int RoundTripsPerTick() const {
    int most = 0;
    for (int b = 0; b < config_.buses; ++b) {
      int on_bus = 0;
      for (int n = 0; n < kJoints && NthMotorOnBus(b, n) >= 0; ++n) on_bus = n + 1;
      most = on_bus > most ? on_bus : most;
    }
    return most;
  }

 private:
  int NthMotorOnBus(int bus, int n) const {
    int seen = 0;
    for (int j = 0; j < kJoints; ++j) {
      if (config_.motors[j].bus == bus) {
        if (seen == n) {
          return j;
        }
        ++seen;
      }
    }
    return -1;
  }

  enum class PollFrame : std::uint8_t { kCommand, kEnter };

  hal::CanFrame Command(int j) const {
    drivers::MitCommand c;
    const float limit = config_.motors[j].ranges.torque_nm;
    const float t = static_cast<float>(command_[j]);
    c.torque_nm = t == t ? (t > limit ? limit : (t < -limit ? -limit : t)) : 0.0F;
    return drivers::EncodeMitCommand(config_.motors[j].can_id, c, config_.motors[j].ranges);
  }

  hal::CanFrame EnterFrame(int j) const {
    return drivers::EncodeMitSpecial(config_.motors[j].can_id, drivers::MitSpecial::kEnterMotorMode);
  }

  void SendOn(int bus, const hal::CanFrame& frame) {
    if (buses_[bus]->Send(frame) == Status::kBusOff) {
      bus_off_ = true;
    }
  }

  // Every actuator gets a zero-torque command (unless the tick's poll just sent one), then the exit
  // frame (out of motor mode it holds no torque whatever arrives later); the sensor keeps running
  // for the log.
  void SendSafeStop(bool zero_torque_first) {
    command_.setZero();
    for (int j = 0; j < kJoints; ++j) {
      if (zero_torque_first) {
        SendOn(config_.motors[j].bus, Command(j));
      }
      SendOn(config_.motors[j].bus,
             drivers::EncodeMitSpecial(config_.motors[j].can_id, drivers::MitSpecial::kExitMotorMode));
    }
  }

  bool AllConfirmed() const {
    bool all = true;
    for (const bool c : confirmed_) all = all && c;
    return all;
  }

  // Poll: each round sends the next frame on every bus (a command, or the enter frame to an actuator
  // not yet confirmed), then collects that round's replies; the sensor's frames for this tick come
  // right after SYNC, so the first round expects them too.
  void Poll(std::uint64_t start_us, PollFrame kind, std::array<bool, kJoints>* answered, TickReport* report) {
    std::array<bool, kJoints> polled{};
    std::array<int, kMaxBuses> next{};  // index into the bus's motor list
    for (int round = 0; round < kJoints; ++round) {
      bool sent_any = false;
      std::array<int, kMaxBuses> expected{-1, -1};
      for (int b = 0; b < config_.buses; ++b) {
        int j = NthMotorOnBus(b, next[b]);
        while (kind == PollFrame::kEnter && j >= 0 && (*answered)[j]) {  // skip the confirmed
          j = NthMotorOnBus(b, ++next[b]);
        }
        if (j >= 0) {
          SendOn(b, kind == PollFrame::kEnter ? EnterFrame(j) : Command(j));
          polled[j] = true;
          ++next[b];
          expected[b] = j;
          sent_any = true;
        }
      }
      if (!sent_any && round > 0) {
        break;
      }
      Collect(start_us + config_.reply_timeout_us * static_cast<std::uint32_t>(round + 1), expected,
              round == 0, polled, answered, report);
      if (!sent_any) {
        break;
      }
    }
  }

  TickHealth Health(const std::array<bool, kJoints>& answered) const {
    TickHealth h;
    for (int j = 0; j < kJoints; ++j) {
      h.replied[j] = answered[j];
      h.position_rad[j] = static_cast<float>(position_[j]);
      h.velocity_rad_s[j] = static_cast<float>(velocity_[j]);
    }
    h.sensor_fresh = sensor_fresh_;
    h.sensor_overload = sensor_overload_;
    h.sensor_repeats = sensor_repeats_;
    h.force_finite = force_.allFinite();
    h.bus_off = bus_off_;
    h.overrun = last_tick_overran_;
    return h;
  }

  // Supervised control: inputs checked, the controller stepped only on a complete tick, its result
  // checked; a missing reply (not yet a fault) commands zero torque for the tick.
  void RunController(const std::array<bool, kJoints>& answered, TickReport* report) {
    if (!supervisor_.CheckInputs(Health(answered))) {
      return;
    }
    if (!report->replies_complete) {
      command_.setZero();
      report->control.status = Status::kTimeout;
      return;
    }
    control::Measurements<Scalar, kJoints> m;
    m.q = position_;
    m.qd = velocity_;
    m.cuff_force = force_;
    const Scalar dt = period_s_;
    const auto out = controller_.Step(m, dt);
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

  // Reads each bus until it has delivered what this round expects (the reply of motor
  // expected[b], and on the sensor's bus the sensor sample if `want_sensor`) or the deadline
  // passed. Frames that arrive meanwhile are dispatched too.
  void Collect(std::uint64_t deadline_us, const std::array<int, kMaxBuses>& expected, bool want_sensor,
               const std::array<bool, kJoints>& polled, std::array<bool, kJoints>* answered,
               TickReport* report) {
    for (int b = 0; b < config_.buses; ++b) {
      hal::CanFrame frame;
      // Bounded: a bus cannot deliver more frames than its queue holds before the deadline.
      for (int guard = 0; guard < 64; ++guard) {
        const bool reply_done = expected[b] < 0 || (*answered)[expected[b]];
        const bool sensor_done = !want_sensor || b != config_.sensor_bus || sensor_fresh_;
        if (reply_done && sensor_done) {
          break;
        }
        const Status status = buses_[b]->Receive(&frame, deadline_us);
        if (status != Status::kOk) {
          bus_off_ = bus_off_ || status == Status::kBusOff;
          break;
        }
        Dispatch(b, frame, polled, answered, report);
      }
    }
  }

  // Start, stop and the safe stop: read answers until `replies` motor replies have arrived or the
  // deadline passed (a dead peer costs one reply timeout, a live one a round trip).
  void DrainReplies(const std::array<bool, kJoints>& polled, std::array<bool, kJoints>* answered, int replies) {
    TickReport unused;
    const std::uint64_t deadline = clock_->NowMicros() + config_.reply_timeout_us;
    for (int b = 0; b < config_.buses; ++b) {
      hal::CanFrame frame;
      int seen = 0;
      const int wanted = replies * MotorsOnBus(b) / kJoints;
      for (int guard = 0; guard < 64 && seen < wanted && buses_[b]->Receive(&frame, deadline) == Status::kOk;
           ++guard) {
        seen += frame.id == drivers::kMitReplyId ? 1 : 0;
        Dispatch(b, frame, polled, answered, &unused);
      }
    }
  }

  // Start: the answer of the one actuator just sent its enter frame (it confirms motor mode).
  void DrainOneReply(int bus, const std::array<bool, kJoints>& polled) {
    TickReport unused;
    const std::uint64_t deadline = clock_->NowMicros() + config_.reply_timeout_us;
    hal::CanFrame frame;
    for (int guard = 0; guard < 64 && buses_[bus]->Receive(&frame, deadline) == Status::kOk; ++guard) {
      const bool was_confirmed = AllConfirmedOf(polled);
      Dispatch(bus, frame, polled, &confirmed_, &unused);
      if (!was_confirmed && AllConfirmedOf(polled)) {
        return;
      }
    }
  }

  bool AllConfirmedOf(const std::array<bool, kJoints>& polled) const {
    for (int j = 0; j < kJoints; ++j) {
      if (polled[j] && !confirmed_[j]) return false;
    }
    return true;
  }

  int MotorsOnBus(int bus) const {
    int count = 0;
    for (const MotorConfig& m : config_.motors) count += m.bus == bus ? 1 : 0;
    return count;
  }

  void Dispatch(int bus, const hal::CanFrame& frame, const std::array<bool, kJoints>& polled,
                std::array<bool, kJoints>* answered, TickReport* report) {
    if (frame.id == drivers::kMitReplyId) {
      for (int j = 0; j < kJoints; ++j) {
        if (config_.motors[j].bus != bus || frame.dlc < 1 || frame.data[0] != config_.motors[j].can_id) {
          continue;
        }
        if (!polled[j] || (*answered)[j]) {
          ++report->unexpected_replies;
          return;
        }
        drivers::MitReply reply;
        if (drivers::DecodeMitReply(frame, config_.motors[j].ranges, &reply) == Status::kOk) {
          position_[j] = static_cast<Scalar>(reply.position_rad);
          velocity_[j] = static_cast<Scalar>(reply.velocity_rad_s);
          (*answered)[j] = true;
          return;
        }
      }
      ++report->malformed;
      return;
    }
    if (bus == config_.sensor_bus &&
        (frame.id == drivers::kRftFirstId || frame.id == drivers::kRftSecondId)) {
      drivers::RftCounts counts;
      const Status status = assembler_.Feed(frame, &counts);
      if (status == Status::kOk) {
        for (int i = 0; i < 3; ++i) {
          force_[i] = static_cast<Scalar>(counts.force[i]) / Scalar(drivers::kRftForceCountsPerNewton);
        }
        sensor_overload_ = counts.overload != 0;
        // A live sensor's noise moves its counts: a bit-identical sample is counted as a repeat.
        const bool same = counts.force == last_counts_.force && counts.torque == last_counts_.torque;
        sensor_repeats_ = same ? sensor_repeats_ + 1 : 0;
        last_counts_ = counts;
        sensor_fresh_ = true;
      } else if (status == Status::kMalformed) {
        ++report->malformed;
      }
      return;
    }
    ++report->malformed;  // nothing the firmware expects
  }

  std::array<hal::CanBus*, kMaxBuses> buses_;
  hal::Clock* clock_;
  LoopConfig config_{};
  control::Controller<Scalar, kJoints> controller_;
  drivers::RftAssembler assembler_;
  Joint position_ = Joint::Zero();
  Joint velocity_ = Joint::Zero();
  Joint command_ = Joint::Zero();
  Eigen::Matrix<Scalar, 3, 1> force_ = Eigen::Matrix<Scalar, 3, 1>::Zero();
  bool sensor_fresh_ = false;
  bool sensor_overload_ = false;
  int sensor_repeats_ = 0;  // consecutive samples identical to the one before
  drivers::RftCounts last_counts_{};
  bool bus_off_ = false;
  bool last_tick_overran_ = false;
  std::array<bool, kJoints> confirmed_{};  // answered the enter frame
  Supervisor supervisor_;
  Scalar period_s_ = Scalar(0);  // control period [s]
  std::uint32_t tick_ = 0;
};

}  // namespace exo::app
