// SPDX-License-Identifier: MIT
// The firmware application: one control tick over the CAN buses (DESIGN.md section 2).
//   1. SYNC (tick counter mod 256) on every bus;
//   2. the force sensor's two frames for this tick (the latest complete sample is used);
//   3. one MIT command per actuator (the torque computed in the previous tick), each answered at
//      once with its state: the commands on different buses are sent together and their replies
//      collected together, since the buses are independent;
//   4. the controller computes the torques for the next tick.
// Heap-free; the buses and the clock come from the board's composition root. Commands leaving
// here are always finite and inside the motor's torque range: a missing or non-finite input
// makes the loop command zero torque (the supervisor of docs/safety.md builds on this).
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
};

struct TickReport {
  std::uint32_t tick = 0;
  bool replies_complete = false;  // every actuator answered
  bool sensor_fresh = false;      // a complete sample arrived this tick
  std::uint32_t malformed = 0;    // frames dropped this tick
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
    const Status status = controller_.Configure(kind, nominal, params);
    if (status != Status::kOk) {
      return status;
    }
    command_.setZero();
    tick_ = 0;
    return Status::kOk;
  }

  // Puts every actuator in motor mode and starts and biases the sensor.
  void Start() {
    for (int j = 0; j < kJoints; ++j) {
      SendOn(config_.motors[j].bus,
             drivers::EncodeMitSpecial(config_.motors[j].can_id, drivers::MitSpecial::kEnterMotorMode));
      DrainReplies();
    }
    SendOn(config_.sensor_bus, drivers::EncodeRftCommand(drivers::kRftSetBias));
    SendOn(config_.sensor_bus, drivers::EncodeRftCommand(drivers::kRftStart));
    controller_.Reset();
  }

  // Zero torque to every actuator, then the exit frame: the safe stop.
  void Stop() {
    command_.setZero();
    for (int j = 0; j < kJoints; ++j) {
      SendOn(config_.motors[j].bus, Command(j));
      SendOn(config_.motors[j].bus,
             drivers::EncodeMitSpecial(config_.motors[j].can_id, drivers::MitSpecial::kExitMotorMode));
    }
    DrainReplies();
  }

  TickReport Tick() {
    TickReport report;
    report.tick = tick_;
    const std::uint64_t start_us = clock_->NowMicros();
    for (int b = 0; b < config_.buses; ++b) {
      SendOn(b, drivers::EncodeSync(static_cast<std::uint8_t>(tick_ & 0xFF)));
    }
    // Poll: each round sends the next command on every bus, then collects the replies.
    std::array<bool, kJoints> answered{};
    std::array<int, kMaxBuses> next{};  // index into the bus's motor list
    for (int round = 0; round < kJoints; ++round) {
      bool sent_any = false;
      std::array<int, kMaxBuses> expected{-1, -1};
      for (int b = 0; b < config_.buses; ++b) {
        const int j = NthMotorOnBus(b, next[b]);
        if (j >= 0) {
          SendOn(b, Command(j));
          ++next[b];
          expected[b] = j;
          sent_any = true;
        }
      }
      if (!sent_any) {
        break;
      }
      // The sensor's frames for this tick come right after SYNC: expect them in the first round.
      Collect(start_us + config_.reply_timeout_us * static_cast<std::uint32_t>(round + 1), expected,
              round == 0, &answered, &report);
    }
    report.replies_complete = true;
    for (const bool a : answered) {
      report.replies_complete = report.replies_complete && a;
    }
    report.sensor_fresh = sensor_fresh_;
    sensor_fresh_ = false;

    control::Measurements<Scalar, kJoints> m;
    m.q = position_;
    m.qd = velocity_;
    m.cuff_force = force_;
    const Scalar dt = static_cast<Scalar>(config_.period_us) * Scalar(1e-6);
    const auto out = report.replies_complete ? controller_.Step(m, dt)
                                             : control::ControlOutput<Scalar, kJoints>{};
    // Only a finite, complete result becomes the next command; anything else commands zero.
    command_ = (out.status == Status::kOk && report.replies_complete && out.torque.allFinite())
                   ? out.torque
                   : Joint(Joint::Zero());
    report.control.torque = command_.template cast<double>();
    report.control.error = out.error.template cast<double>();
    report.control.surface = out.surface.template cast<double>();
    report.control.gain1 = out.gain1.template cast<double>();
    report.control.gain2 = out.gain2.template cast<double>();
    report.control.status = report.replies_complete ? out.status : Status::kTimeout;
    report.control.saturated = out.saturated;
    ++tick_;
    return report;
  }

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

  hal::CanFrame Command(int j) const {
    drivers::MitCommand c;
    const float limit = config_.motors[j].ranges.torque_nm;
    const float t = static_cast<float>(command_[j]);
    c.torque_nm = t == t ? (t > limit ? limit : (t < -limit ? -limit : t)) : 0.0F;
    return drivers::EncodeMitCommand(config_.motors[j].can_id, c, config_.motors[j].ranges);
  }

  void SendOn(int bus, const hal::CanFrame& frame) { (void)buses_[bus]->Send(frame); }

  // Reads each bus until it has delivered what this round expects (the reply of motor
  // expected[b], and on the sensor's bus the sensor sample if `want_sensor`) or the deadline
  // passed. Frames that arrive meanwhile are dispatched too.
  void Collect(std::uint64_t deadline_us, const std::array<int, kMaxBuses>& expected, bool want_sensor,
               std::array<bool, kJoints>* answered, TickReport* report) {
    for (int b = 0; b < config_.buses; ++b) {
      hal::CanFrame frame;
      // Bounded: a bus cannot deliver more frames than its queue holds before the deadline.
      for (int guard = 0; guard < 64; ++guard) {
        const bool reply_done = expected[b] < 0 || (*answered)[expected[b]];
        const bool sensor_done = !want_sensor || b != config_.sensor_bus || sensor_fresh_;
        if (reply_done && sensor_done) {
          break;
        }
        if (buses_[b]->Receive(&frame, deadline_us) != Status::kOk) {
          break;
        }
        Dispatch(b, frame, answered, report);
      }
    }
  }

  // Start and stop: read whatever answers arrive until the deadline.
  void DrainReplies() {
    std::array<bool, kJoints> ignored{};
    TickReport unused;
    const std::uint64_t deadline = clock_->NowMicros() + config_.reply_timeout_us;
    for (int b = 0; b < config_.buses; ++b) {
      hal::CanFrame frame;
      for (int guard = 0; guard < 64 && buses_[b]->Receive(&frame, deadline) == Status::kOk; ++guard) {
        Dispatch(b, frame, &ignored, &unused);
      }
    }
  }

  void Dispatch(int bus, const hal::CanFrame& frame, std::array<bool, kJoints>* answered,
                TickReport* report) {
    if (frame.id == drivers::kMitReplyId) {
      for (int j = 0; j < kJoints; ++j) {
        if (config_.motors[j].bus != bus || frame.dlc < 1 || frame.data[0] != config_.motors[j].can_id) {
          continue;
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
  std::uint32_t tick_ = 0;
};

}  // namespace exo::app
