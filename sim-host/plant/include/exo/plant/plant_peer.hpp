// SPDX-License-Identifier: MIT
// The plant as CAN peers: five MIT-mode actuators and the cuff force sensor, on the firmware's
// bus layout, with every frame through the same codecs the firmware uses.
//   SYNC k (first bus to see a new counter): advance the physics from t(k-1) to t(k) with the
//     torques held, then the sensor emits its two frames for t(k);
//   MIT command to a motor: decode (the frame's quantisation and truncation are the actuator's),
//     hold the torque kp (p - q) + kd (v - q') + t_ff from now on, reply at once with q, q', tau;
//   special frames: enter/exit motor mode (out of motor mode the torque is zero), set zero;
//   RFT command: start, stop, bias (the sensor zeroes its current reading).
// Every frame is charged its worst-case bit time per bus and tick (can-utils' canframelen).
// A FaultPlan injects faults from a given time on (docs/safety.md has the matrix): frame loss,
// late replies, a silent actuator, a stuck, silent or overloaded sensor, garbage frames, and
// out-of-range values in replies. The bus going down and the process dying are the test's to do.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <random>

#include "exo/drivers/bus_layout.hpp"
#include "exo/drivers/mit_motor.hpp"
#include "exo/drivers/rft_sensor.hpp"
#include "exo/drivers/sync_frame.hpp"
#include "exo/hal/loopback_can.hpp"
#include "exo/plant/plant.hpp"

namespace exo::plant {

struct SensorParams {
  Vec3 bias_n = Vec3::Zero();  // constant offset in the sensor frame [N]
  double noise_n = 0.0;        // standard deviation of white noise per axis [N]
  std::uint64_t seed = 1;
};

// Faults the plant injects, from start_s [s, plant time] on. Motor indices are 0-based joints;
// -1 means none.
struct FaultPlan {
  double start_s = 0.0;
  std::array<double, 2> loss_probability{};  // per bus: each frame the plant sends is lost
  int late_motor = -1;           // its replies are held back and sent after the next SYNC
  int silent_motor = -1;         // stops answering
  int out_of_range_motor = -1;   // its replies report a position at the end of the motor's range
  int error_motor = -1;          // its replies carry error code 1 (over-temperature)
  int hot_motor = -1;            // its replies report kHotMotorC
  bool sensor_stuck = false;     // repeats the last sample it sent, whatever the force
  bool sensor_silent = false;    // stops sending samples
  bool sensor_overload = false;  // sets the overload flag in its samples
  // Added to every sample it sends, in the sensor's frame [N]: a knocked or drifting sensor,
  // below its overload range, which no check of the sensor itself can tell from a push.
  std::array<double, 3> sensor_offset_n{};
  int garbage_per_tick = 0;  // random frames (ID, DLC, payload) per tick on each bus
  std::uint64_t seed = 7;

  bool any() const {
    return loss_probability[0] > 0 || loss_probability[1] > 0 || late_motor >= 0 ||
           silent_motor >= 0 || out_of_range_motor >= 0 || sensor_stuck || sensor_silent ||
           sensor_overload || garbage_per_tick > 0 || error_motor >= 0 || hot_motor >= 0 ||
           sensor_offset_n[0] != 0 || sensor_offset_n[1] != 0 || sensor_offset_n[2] != 0;
  }
};

// Worst-case bits of a classic standard-ID frame incl. interframe space: 55 + 10 n.
constexpr int WorstCaseFrameBits(int dlc) {
  return 55 + 10 * dlc;
}

class PlantPeer {
 public:
  static constexpr int N = drivers::kJoints;
  // The motors' reported temperature (MIT reply byte 6, CubeMars) [deg C]: healthy and hot.
  static constexpr std::uint8_t kMotorC = 35;
  static constexpr std::uint8_t kHotMotorC = 85;

  // The plant steps `period_us` per SYNC; the devices sit where `layout` says.
  PlantPeer(Plant<N>* plant, const drivers::BusLayout& layout, std::uint32_t period_us,
            const SensorParams& sensor, Plant<N>::VoluntaryForce human, int substeps,
            const FaultPlan& faults = {})
      : plant_(plant),
        layout_(layout),
        period_us_(period_us),
        sensor_(sensor),
        human_(std::move(human)),
        substeps_(substeps),
        faults_(faults),
        random_(sensor.seed),
        fault_random_(faults.seed),
        ports_{{{this, 0}, {this, 1}}} {}

  hal::FrameHandler* port(int bus) { return &ports_[bus]; }
  // The bus the plant answers on (an in-memory node or a SocketCAN bus).
  void AttachBus(int bus, hal::CanBus* node) { nodes_[bus] = node; }
  // Called after every physics advance (t(k-1) -> t(k)), e.g. to log the ground truth.
  void OnAdvance(std::function<void()> callback) { after_advance_ = std::move(callback); }
  // Called at every new SYNC, after the advance (if any): the state at the start of tick k,
  // t = k dt, which is what the in-process loop samples after its tick k.
  void OnTickStart(std::function<void()> callback) { on_tick_start_ = std::move(callback); }
  // For transports that deliver frames themselves (SocketCAN): feed one received frame.
  void Feed(int bus, const hal::CanFrame& frame) { OnFrame(bus, frame); }

  // Bus-time accounting of the last completed tick, per bus [bits], and ticks over budget.
  int bits_last_tick(int bus) const { return bits_last_[bus]; }
  std::uint32_t ticks_over_budget() const { return over_budget_; }
  std::uint32_t unknown_frames() const { return unknown_frames_; }
  std::uint32_t syncs() const { return syncs_; }
  std::uint32_t injected_frames() const { return injected_frames_; }  // garbage frames sent
  double max_command_nm() const { return max_command_nm_; }  // largest |t_ff| decoded [N m]
  // Replaces the fault plan from now on (a test clears a fault to watch the recovery).
  void SetFaults(const FaultPlan& faults) { faults_ = faults; }
  bool faults_active() const { return FaultsActive(); }
  bool motor_mode(int j) const { return motor_mode_[j]; }
  std::uint32_t dropped_frames() const { return dropped_frames_; }  // lost by the loss fault
  // True once every actuator has entered motor mode and then left it again (the firmware's stop).
  bool all_motors_released() const {
    for (int j = 0; j < N; ++j) {
      if (!ever_enabled_[j] || motor_mode_[j]) return false;
    }
    return true;
  }
  const Vec<N>& held_torque() const { return held_torque_; }
  const Plant<N>& plant() const { return *plant_; }

 private:
  struct Port final : hal::FrameHandler {
    Port(PlantPeer* p, int b) : peer(p), bus(b) {}
    void OnFrame(const hal::CanFrame& frame) override { peer->OnFrame(bus, frame); }
    PlantPeer* peer;
    int bus;
  };

  void Charge(int bus, const hal::CanFrame& frame) { bits_[bus] += WorstCaseFrameBits(frame.dlc); }

  bool FaultsActive() const {
    return faults_.any() && syncs_ * period_us_ * 1e-6 >= faults_.start_s + 1e-9;
  }

  void Send(int bus, const hal::CanFrame& frame) {
    if (FaultsActive() && faults_.loss_probability[bus] > 0 &&
        std::uniform_real_distribution<double>(0.0, 1.0)(fault_random_) <
            faults_.loss_probability[bus]) {
      ++dropped_frames_;
      return;
    }
    Charge(bus, frame);
    if (nodes_[bus] != nullptr) {
      (void)nodes_[bus]->Send(frame);
    }
  }

  void SendGarbage() {
    for (int b = 0; b < drivers::kMaxBuses; ++b) {
      for (int k = 0; k < faults_.garbage_per_tick; ++k) {
        hal::CanFrame f;
        f.id = static_cast<std::uint32_t>(fault_random_() & hal::kStandardIdMask);
        f.dlc = static_cast<std::uint8_t>(fault_random_() % 9U);
        for (auto& byte : f.data) byte = static_cast<std::uint8_t>(fault_random_());
        ++injected_frames_;
        Send(b, f);
      }
    }
  }

  void OnFrame(int bus, const hal::CanFrame& frame) {
    Charge(bus, frame);
    std::uint8_t counter = 0;
    if (drivers::DecodeSync(frame, &counter) == Status::kOk) {
      OnSync(counter);
      return;
    }
    if (bus == layout_.sensor_bus && frame.id == drivers::kRftCommandId) {
      std::uint8_t command = 0;
      if (drivers::DecodeRftCommand(frame, &command) == Status::kOk) {
        if (command == drivers::kRftStart) sensor_running_ = true;
        if (command == drivers::kRftStop) sensor_running_ = false;
        if (command == drivers::kRftSetBias) tare_ = SensorReading(false);
      } else {
        ++unknown_frames_;
      }
      return;
    }
    for (int j = 0; j < N; ++j) {
      const drivers::MitActuator& motor = layout_.actuators[j];
      if (motor.bus != bus || frame.id != motor.can_id || frame.extended) {
        continue;
      }
      drivers::MitSpecial special{};
      if (drivers::IsMitSpecial(frame, &special)) {
        if (special == drivers::MitSpecial::kEnterMotorMode)
          motor_mode_[j] = ever_enabled_[j] = true;
        if (special == drivers::MitSpecial::kExitMotorMode) {
          motor_mode_[j] = false;
          commands_[j] = drivers::MitCommand{};
        }
        if (special == drivers::MitSpecial::kSetZero) zero_offset_[j] = plant_->state().q[j];
      } else if (drivers::DecodeMitCommand(frame, motor.ranges, &commands_[j]) != Status::kOk) {
        ++unknown_frames_;
        return;
      } else {
        const double t = static_cast<double>(commands_[j].torque_nm);
        max_command_nm_ = std::isfinite(t) ? std::max(max_command_nm_, std::fabs(t)) : HUGE_VAL;
      }
      Reply(bus, j);
      return;
    }
    ++unknown_frames_;
  }

  void OnSync(std::uint8_t counter) {
    if (have_sync_ && counter == last_sync_) {
      return;  // the same tick seen on the other bus
    }
    if (have_sync_) {
      // Close the last tick's bus accounting, then advance t(k-1) -> t(k).
      const double budget_bits = period_us_;  // 1 Mbit/s: one bit per microsecond
      bool over = false;
      for (int b = 0; b < drivers::kMaxBuses; ++b) {
        bits_last_[b] = bits_[b];
        over = over || bits_[b] > budget_bits;
        bits_[b] = 0;
      }
      over_budget_ += over ? 1U : 0U;
      held_torque_ = MotorTorques();
      plant_->Advance(held_torque_, human_, period_us_ * 1e-6, substeps_);
      if (after_advance_) {
        after_advance_();
      }
    } else {
      bits_ = {};  // start-up traffic (motor mode, sensor start) is not a control tick
    }
    have_sync_ = true;
    last_sync_ = counter;
    ++syncs_;
    if (on_tick_start_) {
      on_tick_start_();
    }
    if (sensor_running_ && !(FaultsActive() && faults_.sensor_silent)) {
      EmitSensorSample();
    }
    if (has_late_reply_) {  // the reply held back from the last tick
      has_late_reply_ = false;
      Send(layout_.actuators[faults_.late_motor].bus, late_reply_);
    }
    if (FaultsActive() && faults_.garbage_per_tick > 0) {
      SendGarbage();
    }
  }

  // The MIT law kp (p - q) + kd (v - q') + t_ff for every joint, zero outside motor mode.
  Vec<N> MotorTorques() const {
    Vec<N> tau = Vec<N>::Zero();
    for (int j = 0; j < N; ++j) {
      if (!motor_mode_[j]) {
        continue;
      }
      const auto& c = commands_[j];
      const double q = plant_->state().q[j] - zero_offset_[j];
      const auto d = [](float x) { return static_cast<double>(x); };
      const double kp = d(c.kp), kd = d(c.kd), p = d(c.position_rad), v = d(c.velocity_rad_s),
                   t = d(c.torque_nm);
      tau[j] = kp * (p - q) + kd * (v - plant_->state().qd[j]) + t;
      const double limit = static_cast<double>(layout_.actuators[j].ranges.torque_nm);
      tau[j] = std::max(-limit, std::min(limit, tau[j]));
    }
    return tau;
  }

  void Reply(int bus, int j) {
    const bool faulty = FaultsActive();
    if (faulty && faults_.silent_motor == j) {
      return;
    }
    drivers::MitReply reply;
    reply.motor_id = layout_.actuators[j].can_id;
    reply.position_rad = static_cast<float>(plant_->state().q[j] - zero_offset_[j]);
    reply.velocity_rad_s = static_cast<float>(plant_->state().qd[j]);
    reply.torque_nm = static_cast<float>(held_torque_[j]);
    if (faulty && faults_.out_of_range_motor == j) {
      reply.position_rad = layout_.actuators[j].ranges.position_rad;  // the encoder's end of range
    }
    reply.byte6 = faulty && faults_.hot_motor == j ? kHotMotorC : kMotorC;
    reply.error = faulty && faults_.error_motor == j ? 1 : 0;
    const hal::CanFrame frame = drivers::EncodeMitReply(reply, layout_.actuators[j].ranges, 8);
    if (faulty && faults_.late_motor == j) {
      late_reply_ = frame;
      has_late_reply_ = true;
      return;
    }
    Send(bus, frame);
  }

  // Cuff force in the sensor frame with bias and (optionally) noise, before the tare.
  Vec3 SensorReading(bool with_noise) {
    Vec3 f = plant_->SensorRotation().transpose() * plant_->CuffForce() + sensor_.bias_n;
    if (with_noise && sensor_.noise_n > 0) {
      std::normal_distribution<double> noise(0.0, sensor_.noise_n);
      for (int i = 0; i < 3; ++i) {
        f[i] += noise(random_);
      }
    }
    return f;
  }

  void EmitSensorSample() {
    Vec3 f = SensorReading(true) - tare_;
    if (FaultsActive()) {
      f += Vec3(faults_.sensor_offset_n[0], faults_.sensor_offset_n[1], faults_.sensor_offset_n[2]);
    }
    drivers::RftCounts counts;
    for (int i = 0; i < 3; ++i) {
      counts.force[i] =
          drivers::CountsFromValue(static_cast<float>(f[i]), drivers::kRftForceCountsPerNewton);
    }
    counts.overload = 0;
    if (FaultsActive() && faults_.sensor_stuck) {
      counts = last_counts_;
    } else if (FaultsActive() && faults_.sensor_overload) {
      counts.overload = 0x01;  // Fx over range
    }
    last_counts_ = counts;
    for (const auto& frame : drivers::EncodeRftSample(counts)) {
      Send(layout_.sensor_bus, frame);
    }
  }

  Plant<N>* plant_;
  drivers::BusLayout layout_;
  std::uint32_t period_us_;
  SensorParams sensor_;
  Plant<N>::VoluntaryForce human_;
  int substeps_;
  FaultPlan faults_;
  std::mt19937_64 random_;
  std::mt19937_64 fault_random_;
  hal::CanFrame late_reply_{};
  bool has_late_reply_ = false;
  drivers::RftCounts last_counts_{};
  std::uint32_t injected_frames_ = 0;
  std::uint32_t dropped_frames_ = 0;
  double max_command_nm_ = 0.0;
  std::array<Port, drivers::kMaxBuses> ports_;
  std::array<hal::CanBus*, drivers::kMaxBuses> nodes_{};
  std::function<void()> after_advance_;
  std::function<void()> on_tick_start_;
  std::array<drivers::MitCommand, N> commands_{};
  std::array<bool, N> motor_mode_{};
  std::array<bool, N> ever_enabled_{};
  std::array<double, N> zero_offset_{};
  Vec<N> held_torque_ = Vec<N>::Zero();
  Vec3 tare_ = Vec3::Zero();
  bool sensor_running_ = false;
  bool have_sync_ = false;
  std::uint8_t last_sync_ = 0;
  std::uint32_t syncs_ = 0;
  std::array<int, drivers::kMaxBuses> bits_{};
  std::array<int, drivers::kMaxBuses> bits_last_{};
  std::uint32_t over_budget_ = 0;
  std::uint32_t unknown_frames_ = 0;
};

}  // namespace exo::plant
