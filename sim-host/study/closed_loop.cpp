// SPDX-License-Identifier: MIT
#include "closed_loop.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>

#include "exo/app/control_loop_instances.hpp"
#include "exo/core/fixed.hpp"
#include "exo/hal/clock.hpp"
#include "exo/hal/loopback_can.hpp"
#include "exo/model/exo_model.hpp"
#include "exo/plant/candump.hpp"
#include "exo/plant/plant_peer.hpp"
#include "exo/plant/truth_log.hpp"

namespace exo::study {

MetricsAccumulator::MetricsAccumulator(double dt_s, double window_s)
    : dt_s_(dt_s), window_ticks_(static_cast<std::size_t>(std::llround(window_s / dt_s))) {
  const double k = std::tan(3.14159265358979323846 * kVibrationCutoffHz * dt_s);
  const double norm = 1.0 / (1.0 + std::sqrt(2.0) * k + k * k);
  b_ = {norm, -2.0 * norm, norm, 0, 0};
  a_ = {2.0 * (k * k - 1.0) * norm, (1.0 - std::sqrt(2.0) * k + k * k) * norm, 0, 0, 0};
  x1_ = x2_ = y1_ = y2_ = Eigen::Matrix<double, 5, 1>::Zero();
}

void MetricsAccumulator::Add(const Sample& s) {
  const double e2 = s.error.squaredNorm();
  m_.ise += e2 * dt_s_;
  m_.itse += s.t_s * e2 * dt_s_;
  m_.ce += s.torque.squaredNorm() * dt_s_;
  m_.acm += e2;
  force_squares_ += s.cuff_force.squaredNorm();
  const double force = s.cuff_force.norm();
  m_.peak_force = std::max(m_.peak_force, force);
  const double step = n_ > 0 ? (s.torque - previous_torque_).cwiseAbs().sum() : 0.0;
  m_.chatter += step;
  previous_torque_ = s.torque;
  // The filter starts at rest on the first command, so that a constant level is no vibration.
  // The first command is tick 0's (zero while the loop engages): the step to the gravity hold at
  // engagement is counted (scripts/vibration-onset splits it out; docs/control.md).
  if (n_ == 0) {
    x1_ = x2_ = s.torque;
  }
  const Eigen::Matrix<double, 5, 1> y =
      b_[0] * s.torque + b_[1] * x1_ + b_[2] * x2_ - a_[0] * y1_ - a_[1] * y2_;
  x2_ = x1_;
  x1_ = s.torque;
  y2_ = y1_;
  y1_ = y;
  vibration_squares_ += y.squaredNorm();
  if (window_n_ == 0) {
    window_ = WindowMetrics{};
    window_.t0_s = s.t_s - dt_s_;
  }
  window_.ise += e2 * dt_s_;
  window_.chatter += step;
  window_vibration_squares_ += y.squaredNorm();
  window_.peak_force = std::max(window_.peak_force, force);
  window_.k1_max = std::max(window_.k1_max, s.gain1.maxCoeff());
  window_.k2_max = std::max(window_.k2_max, s.gain2.maxCoeff());
  window_.t1_s = s.t_s;
  ++window_n_;
  ++n_;
  if (window_n_ == window_ticks_) {
    CloseWindow();
  }
}

void MetricsAccumulator::CloseWindow() {
  const double length = static_cast<double>(window_n_) * dt_s_;
  window_.chatter /= length;
  window_.vibration_nm = std::sqrt(window_vibration_squares_ / static_cast<double>(window_n_));
  m_.windows.push_back(window_);
  window_n_ = 0;
  window_vibration_squares_ = 0;
}

Metrics MetricsAccumulator::Finish() const {
  Metrics m = m_;
  if (n_ == 0) {
    return Metrics{};
  }
  if (window_n_ > 0) {
    MetricsAccumulator last = *this;
    last.CloseWindow();
    m.windows = last.m_.windows;
  }
  const double n = static_cast<double>(n_);
  m.acm = std::sqrt(m.acm / n);
  m.rms_force = std::sqrt(force_squares_ / n);
  m.chatter /= n * dt_s_;
  m.vibration_nm = std::sqrt(vibration_squares_ / n);
  return m;
}

Metrics ComputeMetrics(const std::vector<Sample>& samples, double dt_s) {
  MetricsAccumulator accumulator(dt_s);
  for (const Sample& s : samples) {
    accumulator.Add(s);
  }
  return accumulator.Finish();
}

Sample PlantSample(const plant::Plant<5>& plant, const Eigen::Matrix<double, 5, 1>& held_torque) {
  Sample s;
  s.t_s = plant.time_s();
  s.q = plant.state().q;
  s.qd = plant.state().qd;
  s.torque = held_torque;
  s.error = plant.InteractionTorque();
  s.cuff_force = plant.CuffForce();
  s.surface.setZero();
  s.gain1.setZero();
  s.gain2.setZero();
  return s;
}

app::DeviceDescription StudyDevice(const app::DeviceDescription& device) {
  app::DeviceDescription study = device;
  for (int j = 0; j < app::kSupervisedJoints; ++j) {
    // Just inside what the replies can encode, where the hard range must stay.
    const drivers::MitRanges& motor = device.layout.actuators[j].ranges;
    study.limits.position_low_rad[j] = -0.999F * motor.position_rad;
    study.limits.position_high_rad[j] = 0.999F * motor.position_rad;
    study.limits.velocity_limit_rad_s[j] = std::numeric_limits<float>::infinity();
    study.walls.low_rad[j] = study.limits.position_low_rad[j];
    study.walls.high_rad[j] = study.limits.position_high_rad[j];
  }
  study.limits.saturation_ticks = std::numeric_limits<int>::max();
  study.limits.rate_limited_ticks = std::numeric_limits<int>::max();
  study.torque_rate_limit_nm_s = std::numeric_limits<float>::max();
  return study;
}

namespace {

// What the passivity layer did in a running tick.
void TrackPortLayer(const control::ControlOutput<double, 5>& control, double t_s,
                    RunResult* result) {
  if (!result->port_layer) {
    return;
  }
  result->port_energy_min_j = std::min(result->port_energy_min_j, control.port_energy_j);
  if (control.active_scale < 1.0) {
    ++result->port_acted_ticks;
    if (result->port_first_acted_s < 0) {
      result->port_first_acted_s = t_s;
    }
  }
}

template <typename Loop>
void RunTicks(const Scenario& scenario, const RunOptions& options, const app::LoopConfig& layout,
              plant::Plant<5>& plant, plant::PlantPeer& peer, hal::VirtualClock& clock, Loop* loop,
              RunResult* out) {
  RunResult& result = *out;
  loop->Start();
  const double dt = layout.period_us * 1e-6;
  const auto ticks = static_cast<std::uint32_t>(std::llround(scenario.duration_s / dt));
  std::vector<Sample> samples;
  const int every = options.sample_every > 1 ? options.sample_every : 1;
  if (options.keep_samples) {
    samples.reserve(ticks / static_cast<std::uint32_t>(every) + 1);
  }
  MetricsAccumulator metrics(dt);
  std::unique_ptr<MetricsAccumulator> blocks;
  if (scenario.force_period_s > 0) {
    blocks = std::make_unique<MetricsAccumulator>(dt, scenario.force_period_s);
  }
  const bool has_surface_feedback = options.controller == control::ControllerKind::kSmc ||
                                    options.controller == control::ControllerKind::kFitsmc ||
                                    options.controller == control::ControllerKind::kAfitsmc ||
                                    options.controller == control::ControllerKind::kAfitsmcPaper;
  double release_feedback_nm = -1;
  double last_push_s = -1;  // last tick with f_h != 0 (-1: none yet)
  Eigen::Matrix<double, 5, 1> last_torque = Eigen::Matrix<double, 5, 1>::Zero();
  bool was_running = false;
  std::uint32_t k = 0;
  for (; k < ticks; ++k) {
    if (options.stop_flag != nullptr && *options.stop_flag != 0) {
      result.interrupted = true;
      break;
    }
    const app::TickReport report = loop->Tick();
    const bool running = report.state == app::SupervisorState::kRun;
    if (running && was_running) {
      result.max_command_step_nm = std::max(
          result.max_command_step_nm, (peer.held_torque() - last_torque).cwiseAbs().maxCoeff());
    }
    last_torque = peer.held_torque();
    was_running = running;
    if (report.state == app::SupervisorState::kFault && result.fault_tick < 0) {
      result.fault_tick = static_cast<long>(k);
      result.fault_cause = report.cause;
      result.fault_joint = report.fault_joint;
    }
    if (options.on_tick) {
      options.on_tick(report, peer);
    }
    clock.Advance(layout.period_us);
    result.incomplete_ticks +=
        (report.replies_complete && (report.sensor_fresh || k == 0)) ? 0U : 1U;
    result.max_bus_bits =
        std::max({result.max_bus_bits, peer.bits_last_tick(0), peer.bits_last_tick(1)});
    Sample s = PlantSample(plant, peer.held_torque());
    s.surface = report.control.surface;
    s.gain1 = report.control.gain1;
    s.gain2 = report.control.gain2;
    if (running && report.step_periods > 0) {
      TrackPortLayer(report.control, s.t_s, &result);
    }
    result.finite = result.finite && s.q.allFinite() && s.error.allFinite();
    metrics.Add(s);
    if (blocks) {
      blocks->Add(s);
    }
    if (scenario.VoluntaryForce(s.t_s).squaredNorm() > 0) {
      last_push_s = s.t_s;
    } else if (has_surface_feedback && last_push_s >= 0 && s.t_s - last_push_s >= 1.0 &&
               s.t_s - last_push_s <= 2.0) {
      release_feedback_nm =
          std::max(release_feedback_nm,
                   (report.control.surface - report.control.error).cwiseAbs().maxCoeff());
    }
    if (options.keep_samples && k % static_cast<std::uint32_t>(every) == 0) {
      samples.push_back(s);
    }
    if (options.end_at_fault && report.state == app::SupervisorState::kFault) {
      ++k;  // this tick counts
      break;
    }
  }
  loop->Stop();
  result.final_state = loop->supervisor().state();
  result.max_command_nm = peer.max_command_nm();
  result.ticks = k;
  result.ticks_over_budget = peer.ticks_over_budget();
  result.metrics = metrics.Finish();
  if (blocks) {
    result.metrics.blocks = blocks->Finish().windows;
  }
  result.metrics.release_feedback_nm = release_feedback_nm;
  result.samples = std::move(samples);
}

}  // namespace

RunResult RunInProcess(const Scenario& scenario, const RunOptions& options) {
  app::LoopConfig layout;
  layout.device = options.study_limits ? StudyDevice(options.device) : options.device;
  plant::Plant<5> plant(MakePlantParams(scenario));
  plant.Reset(scenario.q0, scenario.qd0);
  plant::PlantPeer peer(
      &plant, layout.device.layout, layout.period_us, MakeSensorParams(scenario),
      [&scenario](double t) { return scenario.VoluntaryForce(t); }, options.substeps,
      scenario.faults);

  hal::VirtualClock clock;
  // The frames the plant receives, logged on their way in when asked.
  struct LoggingPort final : hal::FrameHandler {
    void OnFrame(const hal::CanFrame& frame) override {
      hal::CanFrame stamped = frame;
      stamped.timestamp_ns = clock->NowMicros() * 1000U;
      plant::WriteCandumpLine(log, interface, stamped);
      next->OnFrame(frame);
    }
    std::FILE* log = nullptr;
    const char* interface = nullptr;
    hal::FrameHandler* next = nullptr;
    hal::VirtualClock* clock = nullptr;
  };
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> candump(nullptr, &std::fclose);
  std::array<LoggingPort, app::kMaxBuses> logging;
  std::array<hal::FrameHandler*, app::kMaxBuses> plant_ports = {peer.port(0), peer.port(1)};
  if (!options.candump_path.empty()) {
    candump.reset(std::fopen(options.candump_path.c_str(), "w"));
    if (!candump) {
      throw std::runtime_error("cannot write " + options.candump_path);
    }
    for (int b = 0; b < app::kMaxBuses; ++b) {
      logging[b].log = candump.get();
      logging[b].interface = b == 0 ? "vcan0" : "vcan1";
      logging[b].next = peer.port(b);
      logging[b].clock = &clock;
      plant_ports[b] = &logging[b];
    }
  }
  std::array<hal::LoopbackMedium, app::kMaxBuses> media;
  hal::LoopbackNode fw0(&media[0]), fw1(&media[1]);
  hal::LoopbackNode plant0(&media[0], plant_ports[0]), plant1(&media[1], plant_ports[1]);
  (void)media[0].Attach(&fw0);
  (void)media[0].Attach(&plant0);
  (void)media[1].Attach(&fw1);
  (void)media[1].Attach(&plant1);
  peer.AttachBus(0, &plant0);
  peer.AttachBus(1, &plant1);
  std::array<hal::CanBus*, app::kMaxBuses> fw_buses = {&fw0, &fw1};
  if (options.firmware_bus) {
    for (int b = 0; b < app::kMaxBuses; ++b)
      fw_buses[b] = options.firmware_bus(b, fw_buses[b], &clock);
  }
  plant::TruthLog truth;
  if (!options.truth_path.empty()) {
    if (!truth.Open(options.truth_path)) {
      throw std::runtime_error("cannot write " + options.truth_path);
    }
    peer.OnAdvance([&] { truth.Write(plant, peer.held_torque()); });
  }

  RunResult result;
  result.study_limits = options.study_limits;
  const auto& port = options.controller == control::ControllerKind::kAfitsmc
                         ? options.params.sliding.port
                         : options.params.feedforward.port;
  result.port_layer = port.enabled;
  result.port_energy_min_j = port.capacity_j;
  switch (options.controller) {
    case control::ControllerKind::kAfitsmc:
    case control::ControllerKind::kAfitsmcPaper:
      result.k1_limit = options.params.sliding.adapt_k1.gain_max;
      result.k2_limit = options.params.sliding.adapt_k2.gain_max;
      break;
    case control::ControllerKind::kAfsmc:
      result.k1_limit = options.params.afsmc.gain_max;
      break;
    default:
      break;
  }
  // One firmware, three scalars; the nominal model is built in double and rounded once, as a
  // configuration tool would. float and fixed take the default parameters.
  const auto run = [&](auto scalar_tag, const auto& params) {
    using Scalar = decltype(scalar_tag);
    // The controller state is large; keep it off the stack.
    auto loop = std::make_unique<app::ControlLoop<Scalar>>(fw_buses, &clock);
    if (loop->Configure(layout, options.controller, model::MakeExoChain<double>().Cast<Scalar>(),
                        params) != Status::kOk) {
      result.finite = false;
      return;
    }
    RunTicks(scenario, options, layout, plant, peer, clock, loop.get(), &result);
  };
  switch (options.scalar) {
    case RunScalar::kFixed:
      run(Q20{}, control::ControllerParams<Q20, 5>{});
      break;
    case RunScalar::kFloat:
      run(float{}, control::ControllerParams<float, 5>{});
      break;
    case RunScalar::kDouble:
      run(double{}, options.params);
      break;
  }
  return result;
}

}  // namespace exo::study
