// SPDX-License-Identifier: MIT
// In-process closed loop: the firmware application (exo::app::ControlLoop, the code that runs on
// the MCU) and the plant (PlantPeer) on two in-memory CAN buses, every frame through the real
// codecs. The same run over vcan differs only in the transport.
#pragma once

#include <csignal>
#include <functional>
#include <string>
#include <vector>

#include "exo/app/control_loop.hpp"
#include "exo/control/controller.hpp"
#include "exo/plant/plant.hpp"
#include "exo/plant/plant_peer.hpp"
#include "exo/scenario/scenario.hpp"

namespace exo::study {

struct Sample {
  double t_s = 0;
  Eigen::Matrix<double, 5, 1> q, qd;                  // plant truth
  Eigen::Matrix<double, 5, 1> torque;                 // applied by the actuators over [t, t + dt)
  Eigen::Matrix<double, 5, 1> error;                  // true interaction torque J^T f_c
  Eigen::Vector3d cuff_force;                         // true f_c, base frame [N]
  Eigen::Matrix<double, 5, 1> surface, gain1, gain2;  // controller diagnostics
};

struct Metrics {
  double ise = 0;         // int e^T e dt              [N^2 m^2 s]
  double itse = 0;        // int t e^T e dt            [N^2 m^2 s^2]
  double ce = 0;          // int u^T u dt              [N^2 m^2 s]
  double acm = 0;         // RMS |e|                   [N m]
  double chatter = 0;     // sum_k |u(k) - u(k-1)|_1 / T [N m / s]
  double rms_force = 0;   // RMS |f_c|                 [N]
  double peak_force = 0;  // max |f_c|                 [N]
};

// The firmware's scalar in a run: the double reference, the float build (Cortex-M4F), or the
// fixed-point build of FPU-less cores (Q11.20). float and fixed take the default controller
// parameters: `params` is for double only.
enum class RunScalar : std::uint8_t { kDouble, kFloat, kFixed };

struct RunOptions {
  control::ControllerKind controller = control::ControllerKind::kAfitsmc;
  RunScalar scalar = RunScalar::kDouble;
  control::ControllerParams<double, 5> params{};
  int substeps = 10;  // plant RK4 steps per control period (10 kHz at 1 kHz control)
  bool keep_samples = true;
  // The supervisor's limits (the device's by default; StudyLimits() for comparing control laws).
  app::SupervisorLimits limits{};
  std::string truth_path;  // if set: the plant's ground-truth log (plant/truth_log.hpp)
  // Called after every tick with the firmware's report and the plant (fault tests observe here).
  std::function<void(const app::TickReport&, const plant::PlantPeer&)> on_tick;
  // If set and non-zero (a signal handler's flag): the run ends early, with the safe stop.
  const volatile std::sig_atomic_t* stop_flag = nullptr;
};

struct RunResult {
  Metrics metrics;
  std::vector<Sample> samples;
  std::uint32_t ticks = 0;
  std::uint32_t incomplete_ticks = 0;  // a reply or the sensor missing
  std::uint32_t ticks_over_budget = 0;
  int max_bus_bits = 0;  // worst tick, worst bus [bits at 1 Mbit/s]
  bool finite = true;
  app::SupervisorState final_state = app::SupervisorState::kBoot;
  app::FaultCause fault_cause = app::FaultCause::kNone;
  int fault_joint = -1;
  long fault_tick = -1;       // first tick that ended in fault (-1: none)
  double max_command_nm = 0;  // largest |torque| the actuators decoded from the bus
  bool interrupted = false;   // stop_flag ended the run
};

RunResult RunInProcess(const Scenario& scenario, const RunOptions& options);

// The device's supervisor without its motion checks (joint position and velocity limits, torque
// saturation): the study compares control laws as the paper does, including runs the device would
// stop (docs/safety.md lists them). Missing devices, NaN and sensor faults still stop a run.
app::SupervisorLimits StudyLimits();

// The metrics of DESIGN.md section 4 from ground-truth samples (dt between samples constant).
Metrics ComputeMetrics(const std::vector<Sample>& samples, double dt_s);

}  // namespace exo::study
