// SPDX-License-Identifier: MIT
#include "closed_loop.hpp"

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "exo/core/fixed.hpp"
#include "exo/hal/clock.hpp"
#include "exo/hal/loopback_can.hpp"
#include "exo/model/exo_model.hpp"
#include "exo/plant/plant_peer.hpp"
#include "exo/plant/truth_log.hpp"

namespace exo::study {

Metrics ComputeMetrics(const std::vector<Sample>& samples, double dt_s) {
  Metrics m;
  if (samples.empty()) {
    return m;
  }
  double force_squares = 0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const Sample& s = samples[k];
    const double e2 = s.error.squaredNorm();
    m.ise += e2 * dt_s;
    m.itse += s.t_s * e2 * dt_s;
    m.ce += s.torque.squaredNorm() * dt_s;
    m.acm += e2;
    force_squares += s.cuff_force.squaredNorm();
    m.peak_force = std::max(m.peak_force, s.cuff_force.norm());
    if (k > 0) {
      m.chatter += (s.torque - samples[k - 1].torque).cwiseAbs().sum();
    }
  }
  const double n = static_cast<double>(samples.size());
  m.acm = std::sqrt(m.acm / n);
  m.rms_force = std::sqrt(force_squares / n);
  m.chatter /= n * dt_s;
  return m;
}

app::SupervisorLimits StudyLimits() {
  app::SupervisorLimits limits;
  limits.position_limit_rad.fill(std::numeric_limits<float>::infinity());
  limits.velocity_limit_rad_s.fill(std::numeric_limits<float>::infinity());
  limits.saturation_ticks = std::numeric_limits<int>::max();
  return limits;
}

namespace {

template <typename Loop>
void RunTicks(const Scenario& scenario, const RunOptions& options, const app::LoopConfig& layout,
              plant::Plant<5>& plant, plant::PlantPeer& peer, hal::VirtualClock& clock, Loop* loop,
              RunResult* out) {
  RunResult& result = *out;
  loop->Start();
  const double dt = layout.period_us * 1e-6;
  const auto ticks = static_cast<std::uint32_t>(std::llround(scenario.duration_s / dt));
  std::vector<Sample> samples;
  samples.reserve(ticks);
  std::uint32_t k = 0;
  for (; k < ticks; ++k) {
    if (options.stop_flag != nullptr && *options.stop_flag != 0) {
      result.interrupted = true;
      break;
    }
    const app::TickReport report = loop->Tick();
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
    Sample s;
    s.t_s = plant.time_s();
    s.q = plant.state().q;
    s.qd = plant.state().qd;
    s.torque = peer.held_torque();
    s.error = plant.InteractionTorque();
    s.cuff_force = plant.CuffForce();
    s.surface = report.control.surface;
    s.gain1 = report.control.gain1;
    s.gain2 = report.control.gain2;
    result.finite = result.finite && s.q.allFinite() && s.error.allFinite();
    samples.push_back(s);
  }
  loop->Stop();
  result.final_state = loop->supervisor().state();
  result.max_command_nm = peer.max_command_nm();
  result.ticks = k;
  result.ticks_over_budget = peer.ticks_over_budget();
  result.metrics = ComputeMetrics(samples, dt);
  if (options.keep_samples) {
    result.samples = std::move(samples);
  }
}

}  // namespace

RunResult RunInProcess(const Scenario& scenario, const RunOptions& options) {
  app::LoopConfig layout;
  layout.limits = options.limits;
  plant::Plant<5> plant(MakePlantParams(scenario));
  plant.Reset(scenario.q0, scenario.qd0);
  plant::PlantPeer peer(
      &plant, layout.layout, layout.period_us, MakeSensorParams(scenario),
      [&scenario](double t) { return scenario.VoluntaryForce(t); }, options.substeps,
      scenario.faults);

  std::array<hal::LoopbackMedium, app::kMaxBuses> media;
  hal::LoopbackNode fw0(&media[0]), fw1(&media[1]);
  hal::LoopbackNode plant0(&media[0], peer.port(0)), plant1(&media[1], peer.port(1));
  (void)media[0].Attach(&fw0);
  (void)media[0].Attach(&plant0);
  (void)media[1].Attach(&fw1);
  (void)media[1].Attach(&plant1);
  peer.AttachBus(0, &plant0);
  peer.AttachBus(1, &plant1);
  plant::TruthLog truth;
  if (!options.truth_path.empty()) {
    if (!truth.Open(options.truth_path)) {
      throw std::runtime_error("cannot write " + options.truth_path);
    }
    peer.OnAdvance([&] { truth.Write(plant, peer.held_torque()); });
  }

  hal::VirtualClock clock;
  RunResult result;
  // One firmware, three scalars; the nominal model is built in double and rounded once, as a
  // configuration tool would. float and fixed take the default parameters.
  const auto run = [&](auto scalar_tag, const auto& params) {
    using Scalar = decltype(scalar_tag);
    // The controller state is large; keep it off the stack.
    auto loop =
        std::make_unique<app::ControlLoop<Scalar>>(std::array<hal::CanBus*, 2>{&fw0, &fw1}, &clock);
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
