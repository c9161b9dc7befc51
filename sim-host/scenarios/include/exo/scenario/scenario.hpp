// SPDX-License-Identifier: MIT
// Scenarios as TOML files (sim-host/scenarios/*.toml; docs/results.md has the format). The parser
// is strict: a missing required key, a value of the wrong type or range, and any unknown key are
// errors naming the file, the line and the key.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "exo/plant/plant.hpp"
#include "exo/plant/plant_peer.hpp"

namespace exo::study {

struct ScenarioError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// One term of the human's voluntary force f_h(t), base frame [N]:
//   sin:      amplitude sin(frequency t + phase)   for t >= start
//   step:     amplitude                            for t >= start
//   constant: amplitude                            always
struct ForceTerm {
  enum class Kind { kSin, kStep, kConstant } kind = Kind::kSin;
  int axis = 0;  // 0 x, 1 y, 2 z
  double amplitude_n = 0;
  double frequency_rad_s = 1;
  double phase_rad = 0;
  double start_s = 0;
  double end_s = 1e300;  // the term is zero from here on [s]
};

struct Scenario {
  std::string name;
  std::string description;
  std::string file;
  double duration_s = 10;
  // If > 0, f_h repeats with this period: f_h(t) = f_h(t mod period) (identical blocks) [s].
  double force_period_s = 0;
  Eigen::Matrix<double, 5, 1> q0 = Eigen::Matrix<double, 5, 1>::Zero();
  Eigen::Matrix<double, 5, 1> qd0 = Eigen::Matrix<double, 5, 1>::Zero();
  std::vector<ForceTerm> force;
  // Plant perturbations relative to the controller's nominal model.
  double length_scale = 1.0;
  double mass_scale = 1.0;
  Eigen::Matrix<double, 5, 1> coulomb_nm;     // gearbox Coulomb friction per joint
  Eigen::Matrix<double, 5, 1> viscous_nms;    // viscous friction per joint
  Eigen::Matrix<double, 5, 1> armature_kgm2;  // reflected rotor inertia per joint
  double hand_mass_kg = 1.5;
  double hand_damping_nsm = 10;
  double hand_stiffness_nm = 100;
  double cuff_stiffness_nm = 2000;
  double cuff_damping_nsm = 20;
  // The linkage's end stops (plant.hpp); the defaults are the plant's.
  Eigen::Matrix<double, 5, 1> stop_low_rad = plant::PlantParams<5>{}.stop_low_rad;
  Eigen::Matrix<double, 5, 1> stop_high_rad = plant::PlantParams<5>{}.stop_high_rad;
  double stop_stiffness_nm_rad = plant::PlantParams<5>{}.stop_stiffness_nm_rad;
  double stop_damping_nms_rad = plant::PlantParams<5>{}.stop_damping_nms_rad;
  Eigen::Vector3d sensor_bias_n = Eigen::Vector3d::Zero();
  double sensor_noise_n = 0.02;
  std::uint64_t seed = 1;
  // [faults]: what the plant injects (plant_peer.hpp, docs/safety.md). Joints are 1-5 in the file.
  plant::FaultPlan faults{};

  Scenario();
  Eigen::Vector3d VoluntaryForce(double t_s) const;
};

// Throws ScenarioError("FILE:LINE: message") on any problem.
Scenario LoadScenario(const std::string& path);
Scenario ParseScenario(const std::string& text, const std::string& source_name);
// One [faults] key from the command line ("silent_motor=4"), checked as in a file; throws
// ScenarioError("--fault: message").
void ApplyFaultSetting(const std::string& assignment, plant::FaultPlan* faults);

// The plant of a scenario: the nominal chain scaled as the scenario says, its friction, armature,
// hand and cuff; and its force sensor's bias, noise and seed.
plant::PlantParams<5> MakePlantParams(const Scenario& scenario);
plant::SensorParams MakeSensorParams(const Scenario& scenario);

}  // namespace exo::study
