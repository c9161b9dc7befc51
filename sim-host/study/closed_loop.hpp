// SPDX-License-Identifier: MIT
// In-process closed loop: the firmware application (exo::app::ControlLoop, the code that runs on
// the MCU) and the plant (PlantPeer) on two in-memory CAN buses, every frame through the real
// codecs. The same run over vcan differs only in the transport.
#pragma once

#include <array>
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

// The plant's truth now, with the torques the actuators held; the controller's diagnostics zero.
Sample PlantSample(const plant::Plant<5>& plant, const Eigen::Matrix<double, 5, 1>& held_torque);

// One window of a run (every 60 s of it).
struct WindowMetrics {
  double t0_s = 0, t1_s = 0;
  double ise = 0;           // [N^2 m^2 s], over the window
  double chatter = 0;       // sum |u(k) - u(k-1)|_1 / window length [N m / s]
  double vibration_nm = 0;  // RMS |u| above 30 Hz [N m]
  double peak_force = 0;    // max |f_c| [N]
  double k1_max = 0;        // largest adapted gain of any joint (gain1, gain2 diagnostics)
  double k2_max = 0;
};

struct Metrics {
  double ise = 0;         // int e^T e dt              [N^2 m^2 s]
  double itse = 0;        // int t e^T e dt            [N^2 m^2 s^2]
  double ce = 0;          // int u^T u dt              [N^2 m^2 s]
  double acm = 0;         // RMS |e|                   [N m]
  double chatter = 0;     // sum_k |u(k) - u(k-1)|_1 / T [N m / s]
  double rms_force = 0;   // RMS |f_c|                 [N]
  double peak_force = 0;  // max |f_c|                 [N]
  // RMS of the torque command's content above 30 Hz, the band the skin feels as vibration: each
  // joint's command through a 2nd-order Butterworth high-pass at 30 Hz (bilinear), RMS of the
  // vector's norm [N m].
  double vibration_nm = 0;
  std::vector<WindowMetrics> windows;  // every 60 s (a shorter last window when the run ends)
  std::vector<WindowMetrics> blocks;   // every force period of a scenario that has one
  // The sliding-mode family (s = e + F): the largest |F_j| of any joint while the user has been
  // at rest (f_h = 0) for 1 to 2 s, i.e. what the law still pushes with 1 s after a push ends,
  // an end-stop lean included [N m]; < 0: not measured (another controller, or no such rest).
  double release_feedback_nm = -1;
};

// The metrics of a run, sample by sample, so that a long run need not keep its samples.
class MetricsAccumulator {
 public:
  static constexpr double kVibrationCutoffHz = 30;
  explicit MetricsAccumulator(double dt_s, double window_s = 60);
  void Add(const Sample& sample);
  Metrics Finish() const;

 private:
  void CloseWindow();
  double dt_s_;
  std::size_t window_ticks_;
  std::size_t n_ = 0;
  double force_squares_ = 0, vibration_squares_ = 0;
  Metrics m_;
  WindowMetrics window_{};
  std::size_t window_n_ = 0;
  double window_vibration_squares_ = 0;
  Eigen::Matrix<double, 5, 1> previous_torque_ = Eigen::Matrix<double, 5, 1>::Zero();
  std::array<double, 5> b_{}, a_{};  // high-pass b0 b1 b2, a1 a2
  Eigen::Matrix<double, 5, 1> x1_, x2_, y1_, y2_;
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
  int sample_every = 1;  // keep every Nth tick's sample (metrics use every tick)
  // The device: its limits, virtual walls, torque-rate limit and damped stop.
  app::DeviceDescription device{};
  // true: `device` with its motion checks off (StudyDevice()), for the paper's gains only; the
  // metrics say which limits a run used.
  bool study_limits = false;
  bool end_at_fault = false;  // a run that trips ends with the tick of the trip
  std::string truth_path;     // if set: the plant's ground-truth log (plant/truth_log.hpp)
  // If set: every frame the plant receives, as candump -L lines on vcan0/vcan1 (plant/candump.hpp)
  std::string candump_path;
  // Called after every tick with the firmware's report and the plant (fault tests observe here).
  std::function<void(const app::TickReport&, const plant::PlantPeer&)> on_tick;
  // If set: the firmware talks to bus b through what this returns for its in-memory node, on the
  // run's clock (a test puts a fake between the firmware and the plant; it outlives the run).
  std::function<hal::CanBus*(int bus, hal::CanBus* node, hal::Clock* clock)> firmware_bus;
  // If set and non-zero (a signal handler's flag): the run ends early, with the safe stop.
  const volatile std::sig_atomic_t* stop_flag = nullptr;
};

struct RunResult {
  Metrics metrics;
  // The adaptive controllers' configured gain limits (K1, K2 of AFITSMC; AFSMC's K); 0: none.
  double k1_limit = 0, k2_limit = 0;
  std::vector<Sample> samples;
  std::uint32_t ticks = 0;
  std::uint32_t incomplete_ticks = 0;  // a reply or the sensor missing
  std::uint32_t ticks_over_budget = 0;
  int max_bus_bits = 0;  // worst tick, worst bus [bits at 1 Mbit/s]
  bool finite = true;
  app::SupervisorState final_state = app::SupervisorState::kBoot;
  app::FaultCause fault_cause = app::FaultCause::kNone;
  int fault_joint = -1;
  long fault_tick = -1;            // first tick that ended in fault (-1: none)
  bool study_limits = false;       // the run used StudyDevice()
  double max_command_step_nm = 0;  // largest tick-to-tick change of a decoded command, in run
  double max_command_nm = 0;       // largest |torque| the actuators decoded from the bus
  bool interrupted = false;        // stop_flag ended the run
  // The passivity layer on the interaction port (firmware/control/port_tank.hpp), when the
  // controller runs behind it: the port tank's lowest level [J], the ticks in which it scaled some
  // joint's active terms below 1 and the first such time [s] (-1: never).
  bool port_layer = false;
  double port_energy_min_j = 0;
  std::uint32_t port_acted_ticks = 0;
  double port_first_acted_s = -1;
};

RunResult RunInProcess(const Scenario& scenario, const RunOptions& options);

// `device` without its motion checks (joint position and velocity limits, torque saturation and
// rate, virtual walls): for reproducing the paper's tables with the paper's gains, including runs
// the device would stop (docs/safety.md lists them). Missing devices, NaN and sensor faults still
// stop a run.
app::DeviceDescription StudyDevice(const app::DeviceDescription& device = {});

// The metrics of DESIGN.md section 4 from ground-truth samples (dt between samples constant).
Metrics ComputeMetrics(const std::vector<Sample>& samples, double dt_s);

}  // namespace exo::study
