// SPDX-License-Identifier: MIT
// The 1-DOF check of DESIGN.md section 3: a 0.3 m lever (0.05 kg m^2 about the joint) with a
// 2 kN/m cuff to a 1.5 kg / 10 N s/m / 100 N/m hand pushed by f_h = sin(t) N, 1 kHz control.
// The plant has 0.3 N m Coulomb friction the controller does not know, and the controller's
// gravity is 10 % low. The sensor is the 5-DOF plant's: 0.02 N white noise per axis, counts of
// 1/50 N, and one tick of delay (the sample of tick k is used in tick k + 1).
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "exo/control/controller.hpp"
#include "exo/model/exo_model.hpp"
#include "exo/plant/plant.hpp"

namespace exo::test {

inline model::Chain<double, 1> OneDofChain(double mass_scale = 1.0) {
  model::Chain<double, 1> chain;
  auto& link = chain.links[0];
  link.translation = Eigen::Vector3d(0.3, 0, 0);
  link.mass = 0.5 * mass_scale;
  link.com = Eigen::Vector3d(-0.15, 0, 0);  // mid-lever, in the tip frame
  const double about_com = 0.05 - 0.5 * 0.15 * 0.15;
  link.inertia = Eigen::Vector3d(1e-4, about_com, about_com).asDiagonal();
  link.inertia *= mass_scale;
  chain.gravity = Eigen::Vector3d(0, -9.80665, 0);  // axis horizontal
  return chain;
}

inline plant::PlantParams<1> OneDofPlant() {
  plant::PlantParams<1> p;
  p.chain = OneDofChain();
  p.coulomb_nm << 0.3;
  p.viscous_nms << 0.01;
  p.hand_mass_kg = 1.5;
  p.hand_damping_nsm = 10;
  p.hand_stiffness_nm = 100;
  p.cuff_stiffness_nm = 2000;
  p.cuff_damping_nsm = 20;
  return p;
}

struct OneDofSensor {
  double noise_n = 0.02;      // standard deviation per axis [N]
  double count_n = 1.0 / 50;  // quantisation step [N] (0: none)
  int delay_ticks = 1;        // 0 or 1
  std::uint64_t seed = 3;
};

// The human's force on the lever's tip, in the base frame [N]; the default is sin(t) N upwards.
using OneDofHuman = std::function<Eigen::Vector3d(double /*t_s*/)>;

struct OneDofRun {
  double ise = 0;              // integral of e^2 over the run [N^2 m^2 s]
  double peak_force_late = 0;  // max |f_c| over the last half [N]
  double mean_surface_late = 0;
  double gain1_min = 1e300, gain1_max = -1e300, gain2_min = 1e300, gain2_max = -1e300;
  double ise_first60 = 0, ise_last60 = 0;  // the first and the last 60 s [N^2 m^2 s]
  double gain1_peak = 0, gain2_peak = 0;   // over the whole run
  bool finite = true;
  exo::Status status = exo::Status::kOk;
  std::vector<double> feedback_nm;  // s - e per tick: the integral or fractional term [N m]
};

// Closed loop at 1 kHz for `seconds`, plant RK4 at 10 kHz. The sensor frame is the lever's frame.
inline OneDofRun RunOneDof(control::ControllerKind kind,
                           const control::ControllerParams<double, 1>& params,
                           double seconds = 10.0, const OneDofSensor& sensor = {},
                           const OneDofHuman& push = {}, double stop_high_rad = 3.0) {
  plant::PlantParams<1> plant_params = OneDofPlant();
  plant_params.stop_high_rad << stop_high_rad;
  plant::Plant<1> plant(plant_params);
  plant.Reset(Eigen::Matrix<double, 1, 1>::Zero(), Eigen::Matrix<double, 1, 1>::Zero());
  control::Controller<double, 1> controller;
  OneDofRun run;
  run.status = controller.Configure(kind, OneDofChain(0.9), params);
  if (run.status != exo::Status::kOk) {
    return run;
  }
  const double dt = 1e-3;
  const int steps = static_cast<int>(seconds / dt);
  const OneDofHuman human =
      push ? push : [](double t) { return Eigen::Vector3d(0, std::sin(t), 0); };
  std::mt19937_64 random(sensor.seed);
  std::normal_distribution<double> noise(0.0, sensor.noise_n > 0 ? sensor.noise_n : 1.0);
  auto measure = [&] {
    Eigen::Vector3d f = plant.SensorRotation().transpose() * plant.CuffForce();
    for (int a = 0; a < 3; ++a) {
      f[a] += sensor.noise_n > 0 ? noise(random) : 0.0;
      f[a] = sensor.count_n > 0 ? std::round(f[a] / sensor.count_n) * sensor.count_n : f[a];
    }
    return f;
  };
  Eigen::Vector3d held_force = measure();
  int late = 0;
  const int window = static_cast<int>(60.0 / dt);
  for (int k = 0; k < steps; ++k) {
    control::Measurements<double, 1> m;
    m.q = plant.state().q;
    m.qd = plant.state().qd;
    const Eigen::Vector3d now = measure();
    m.cuff_force = sensor.delay_ticks > 0 ? held_force : now;
    held_force = now;
    const auto out = controller.Step(m, dt);
    if (out.status != exo::Status::kOk || !out.torque.allFinite()) {
      run.finite = false;
      run.status = out.status;
      return run;
    }
    run.feedback_nm.push_back(out.surface[0] - out.error[0]);
    plant.Advance(out.torque, human, dt, 10);
    const double e = plant.InteractionTorque()[0];
    run.ise += e * e * dt;
    run.ise_first60 += k < window ? e * e * dt : 0.0;
    run.ise_last60 += k >= steps - window ? e * e * dt : 0.0;
    run.gain1_peak = std::max(run.gain1_peak, out.gain1[0]);
    run.gain2_peak = std::max(run.gain2_peak, out.gain2[0]);
    if (k >= steps / 2) {
      run.peak_force_late = std::max(run.peak_force_late, plant.CuffForce().norm());
      run.mean_surface_late += std::fabs(out.surface[0]);
      ++late;
      run.gain1_min = std::min(run.gain1_min, out.gain1[0]);
      run.gain1_max = std::max(run.gain1_max, out.gain1[0]);
      run.gain2_min = std::min(run.gain2_min, out.gain2[0]);
      run.gain2_max = std::max(run.gain2_max, out.gain2[0]);
    }
    run.finite = run.finite && std::isfinite(e) && plant.state().qd.allFinite();
  }
  run.mean_surface_late /= std::max(late, 1);
  return run;
}

}  // namespace exo::test
