// SPDX-License-Identifier: MIT
#include "exo/scenario/scenario.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <set>

#include "exo/boards/toml_reader.hpp"
#include "exo/model/exo_model.hpp"

namespace exo::study {
namespace {

// Defaults of the actuators (docs/model.md, reference actuator data): AK80-9 on joints 1-4,
// AK60-6 on joint 5.
const double kCoulomb[5] = {0.27, 0.27, 0.27, 0.27, 0.2};
const double kViscous[5] = {0.005, 0.005, 0.005, 0.005, 0.002};
const double kArmature[5] = {9.06e-3, 9.06e-3, 9.06e-3, 9.06e-3, 8.8e-4};

// The strict reader with what scenarios add: fixed-size vectors of numbers.
class Reader : public boards::TomlReader<ScenarioError> {
 public:
  using TomlReader::TomlReader;

  template <int N>
  Eigen::Matrix<double, N, 1> Vector(const toml::node& node, const std::string& key) const {
    const toml::array* array = node.as_array();
    if (array == nullptr || array->size() != static_cast<std::size_t>(N)) {
      Fail(node.source(), "'" + key + "' must be an array of " + std::to_string(N) + " numbers");
    }
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) {
      v[i] = Number(*array->get(i), key + "[" + std::to_string(i) + "]");
    }
    return v;
  }
};

ForceTerm ParseForce(const Reader& r, const toml::table& t, int index) {
  const std::string at = "force[" + std::to_string(index) + "].";
  r.OnlyKeys(t, {"axis", "kind", "amplitude_n", "frequency_rad_s", "phase_rad", "start_s", "end_s"},
             at);
  ForceTerm f;
  const std::string axis = r.String(r.Required(t, "axis", at), at + "axis");
  if (axis == "x")
    f.axis = 0;
  else if (axis == "y")
    f.axis = 1;
  else if (axis == "z")
    f.axis = 2;
  else
    r.Fail(t.get("axis")->source(), "'" + at + "axis' must be \"x\", \"y\" or \"z\"");
  const std::string kind = r.String(r.Required(t, "kind", at), at + "kind");
  if (kind == "sin")
    f.kind = ForceTerm::Kind::kSin;
  else if (kind == "step")
    f.kind = ForceTerm::Kind::kStep;
  else if (kind == "constant")
    f.kind = ForceTerm::Kind::kConstant;
  else
    r.Fail(t.get("kind")->source(), "'" + at + "kind' must be \"sin\", \"step\" or \"constant\"");
  f.amplitude_n = r.Number(r.Required(t, "amplitude_n", at), at + "amplitude_n");
  if (const toml::node* n = t.get("frequency_rad_s"))
    f.frequency_rad_s = r.Number(*n, at + "frequency_rad_s");
  if (const toml::node* n = t.get("phase_rad")) f.phase_rad = r.Number(*n, at + "phase_rad");
  if (const toml::node* n = t.get("start_s")) f.start_s = r.NonNegative(*n, at + "start_s");
  if (const toml::node* n = t.get("end_s")) {
    f.end_s = r.Positive(*n, at + "end_s");
    if (f.end_s <= f.start_s) {
      r.Fail(n->source(), "'" + at + "end_s' must be after its start_s");
    }
  }
  return f;
}

const std::set<std::string> kFaultKeys = {"start_s",
                                          "loss_bus0",
                                          "loss_bus1",
                                          "late_motor",
                                          "silent_motor",
                                          "out_of_range_motor",
                                          "sensor_stuck",
                                          "sensor_silent",
                                          "sensor_overload",
                                          "garbage_per_tick",
                                          "seed",
                                          "error_motor",
                                          "hot_motor",
                                          "sensor_offset_x_n",
                                          "sensor_offset_y_n",
                                          "sensor_offset_z_n"};

void ParseFaults(const Reader& r, const toml::table& t, plant::FaultPlan* f) {
  r.OnlyKeys(t, kFaultKeys, "faults.");
  const auto probability = [&](const char* key, double* out) {
    if (const toml::node* v = t.get(key)) {
      *out = r.Number(*v, std::string("faults.") + key);
      if (*out < 0 || *out > 1)
        r.Fail(v->source(), std::string("'faults.") + key + "' must be in [0, 1]");
    }
  };
  const auto joint = [&](const char* key, int* out) {
    if (const toml::node* v = t.get(key)) {
      const auto j = Reader::Integer(*v);
      if (!j || *j < 1 || *j > 5)
        r.Fail(v->source(), std::string("'faults.") + key + "' must be a joint, 1 to 5");
      *out = static_cast<int>(*j) - 1;
    }
  };
  const auto flag = [&](const char* key, bool* out) {
    if (const toml::node* v = t.get(key)) {
      const auto b = v->value<bool>();
      if (!b) r.Fail(v->source(), std::string("'faults.") + key + "' must be true or false");
      *out = *b;
    }
  };
  if (const toml::node* v = t.get("start_s")) f->start_s = r.NonNegative(*v, "faults.start_s");
  probability("loss_bus0", &f->loss_probability[0]);
  probability("loss_bus1", &f->loss_probability[1]);
  joint("late_motor", &f->late_motor);
  joint("silent_motor", &f->silent_motor);
  joint("out_of_range_motor", &f->out_of_range_motor);
  joint("error_motor", &f->error_motor);
  joint("hot_motor", &f->hot_motor);
  flag("sensor_stuck", &f->sensor_stuck);
  flag("sensor_silent", &f->sensor_silent);
  flag("sensor_overload", &f->sensor_overload);
  const char* const offset_keys[] = {"sensor_offset_x_n", "sensor_offset_y_n", "sensor_offset_z_n"};
  for (int axis = 0; axis < 3; ++axis) {
    if (const toml::node* v = t.get(offset_keys[axis])) {
      const double offset_n = r.Number(*v, std::string("faults.") + offset_keys[axis]);
      // Inside what a sample carries: int16 at 50 counts a newton (drivers/rft_sensor.hpp).
      if (offset_n < -500 || offset_n > 500)
        r.Fail(v->source(),
               std::string("'faults.") + offset_keys[axis] + "' must be in [-500, 500] N");
      f->sensor_offset_n[static_cast<std::size_t>(axis)] = offset_n;
    }
  }
  if (const toml::node* v = t.get("garbage_per_tick")) {
    const auto n = Reader::Integer(*v);
    if (!n || *n < 0 || *n > 50)
      r.Fail(v->source(), "'faults.garbage_per_tick' must be an integer, 0 to 50");
    f->garbage_per_tick = static_cast<int>(*n);
  }
  if (const toml::node* v = t.get("seed")) {
    const auto seed = Reader::Integer(*v);
    if (!seed || *seed < 0) r.Fail(v->source(), "'faults.seed' must be a non-negative integer");
    f->seed = static_cast<std::uint64_t>(*seed);
  }
}

}  // namespace

void ApplyFaultSetting(const std::string& assignment, plant::FaultPlan* faults) {
  const std::size_t equals = assignment.find('=');
  if (equals == std::string::npos || equals == 0) {
    throw ScenarioError("--fault: expected KEY=VALUE, got '" + assignment + "'");
  }
  const std::string key = assignment.substr(0, equals);
  if (kFaultKeys.count(key) == 0) {
    throw ScenarioError("--fault: unknown key '" + key + "'");
  }
  toml::table table;
  try {
    const std::string text = key + " = " + assignment.substr(equals + 1);
    table = toml::parse(std::string_view(text), std::string_view("--fault"));
  } catch (const toml::parse_error& error) {
    throw ScenarioError("--fault: " + assignment + ": " + std::string(error.description()));
  }
  try {
    ParseFaults(Reader("--fault"), table, faults);
  } catch (const ScenarioError& error) {
    // "--fault:1: message" reads better without the line of a one-line text.
    std::string message = error.what();
    const std::string prefix = "--fault:1: ";
    throw ScenarioError("--fault: " +
                        (message.rfind(prefix, 0) == 0 ? message.substr(prefix.size()) : message));
  }
}

Scenario::Scenario() {
  coulomb_nm = Eigen::Map<const Eigen::Matrix<double, 5, 1>>(kCoulomb);
  viscous_nms = Eigen::Map<const Eigen::Matrix<double, 5, 1>>(kViscous);
  armature_kgm2 = Eigen::Map<const Eigen::Matrix<double, 5, 1>>(kArmature);
}

Eigen::Vector3d Scenario::VoluntaryForce(double time_s) const {
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  const double t_s = force_period_s > 0 ? std::fmod(time_s, force_period_s) : time_s;
  for (const ForceTerm& term : force) {
    double value = 0;
    if (t_s >= term.end_s) {
      continue;
    }
    switch (term.kind) {
      case ForceTerm::Kind::kSin:
        value = t_s >= term.start_s
                    ? term.amplitude_n * std::sin(term.frequency_rad_s * t_s + term.phase_rad)
                    : 0;
        break;
      case ForceTerm::Kind::kStep:
        value = t_s >= term.start_s ? term.amplitude_n : 0;
        break;
      case ForceTerm::Kind::kConstant:
        value = term.amplitude_n;
        break;
    }
    f[term.axis] += value;
  }
  return f;
}

Scenario ParseScenario(const std::string& text, const std::string& source_name) {
  toml::table root;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& error) {
    throw ScenarioError(source_name + ":" + std::to_string(error.source().begin.line) + ": " +
                        std::string(error.description()));
  }
  const Reader r(source_name);
  r.OnlyKeys(root,
             {"name", "description", "duration_s", "force_period_s", "initial", "force", "plant",
              "human", "cuff", "sensor", "faults"},
             "");
  Scenario s;
  s.file = source_name;
  s.name = r.String(r.Required(root, "name", ""), "name");
  if (const toml::node* n = root.get("description")) s.description = r.String(*n, "description");
  if (const toml::node* n = root.get("duration_s")) s.duration_s = r.Positive(*n, "duration_s");
  if (const toml::node* n = root.get("force_period_s"))
    s.force_period_s = r.Positive(*n, "force_period_s");

  const toml::table& initial = r.Table(r.Required(root, "initial", ""), "initial");
  r.OnlyKeys(initial, {"q", "qd"}, "initial.");
  s.q0 = r.Vector<5>(r.Required(initial, "q", "initial."), "initial.q");
  s.qd0 = r.Vector<5>(r.Required(initial, "qd", "initial."), "initial.qd");

  const toml::node& force = r.Required(root, "force", "");
  const toml::array* terms = force.as_array();
  if (terms == nullptr || (!terms->empty() && !terms->is_array_of_tables())) {
    r.Fail(force.source(), "'force' must be an array of tables ([[force]])");
  }
  for (std::size_t i = 0; i < terms->size(); ++i) {
    s.force.push_back(ParseForce(r, *terms->get(i)->as_table(), static_cast<int>(i)));
  }

  if (const toml::node* n = root.get("plant")) {
    const toml::table& plant = r.Table(*n, "plant");
    r.OnlyKeys(plant,
               {"length_scale", "mass_scale", "coulomb_nm", "viscous_nms", "armature_kgm2",
                "stop_low_rad", "stop_high_rad", "stop_stiffness_nm_rad", "stop_damping_nms_rad"},
               "plant.");
    if (const toml::node* v = plant.get("stop_low_rad"))
      s.stop_low_rad = r.Vector<5>(*v, "plant.stop_low_rad");
    if (const toml::node* v = plant.get("stop_high_rad"))
      s.stop_high_rad = r.Vector<5>(*v, "plant.stop_high_rad");
    if (const toml::node* v = plant.get("stop_stiffness_nm_rad"))
      s.stop_stiffness_nm_rad = r.Positive(*v, "plant.stop_stiffness_nm_rad");
    if (const toml::node* v = plant.get("stop_damping_nms_rad"))
      s.stop_damping_nms_rad = r.NonNegative(*v, "plant.stop_damping_nms_rad");
    if ((s.stop_low_rad.array() >= s.stop_high_rad.array()).any()) {
      r.Fail(plant.source(), "every plant.stop_low_rad must be below its plant.stop_high_rad");
    }
    if (const toml::node* v = plant.get("length_scale"))
      s.length_scale = r.Positive(*v, "plant.length_scale");
    if (const toml::node* v = plant.get("mass_scale"))
      s.mass_scale = r.Positive(*v, "plant.mass_scale");
    if (const toml::node* v = plant.get("coulomb_nm"))
      s.coulomb_nm = r.Vector<5>(*v, "plant.coulomb_nm");
    if (const toml::node* v = plant.get("viscous_nms"))
      s.viscous_nms = r.Vector<5>(*v, "plant.viscous_nms");
    if (const toml::node* v = plant.get("armature_kgm2"))
      s.armature_kgm2 = r.Vector<5>(*v, "plant.armature_kgm2");
    if ((s.coulomb_nm.array() < 0).any() || (s.viscous_nms.array() < 0).any() ||
        (s.armature_kgm2.array() < 0).any()) {
      r.Fail(plant.source(), "plant friction and armature must not be negative");
    }
  }
  if (const toml::node* n = root.get("human")) {
    const toml::table& human = r.Table(*n, "human");
    r.OnlyKeys(human, {"mass_kg", "damping_nsm", "stiffness_nm"}, "human.");
    if (const toml::node* v = human.get("mass_kg"))
      s.hand_mass_kg = r.Positive(*v, "human.mass_kg");
    if (const toml::node* v = human.get("damping_nsm"))
      s.hand_damping_nsm = r.NonNegative(*v, "human.damping_nsm");
    if (const toml::node* v = human.get("stiffness_nm"))
      s.hand_stiffness_nm = r.NonNegative(*v, "human.stiffness_nm");
  }
  if (const toml::node* n = root.get("cuff")) {
    const toml::table& cuff = r.Table(*n, "cuff");
    r.OnlyKeys(cuff, {"stiffness_nm", "damping_nsm"}, "cuff.");
    if (const toml::node* v = cuff.get("stiffness_nm"))
      s.cuff_stiffness_nm = r.Positive(*v, "cuff.stiffness_nm");
    if (const toml::node* v = cuff.get("damping_nsm"))
      s.cuff_damping_nsm = r.NonNegative(*v, "cuff.damping_nsm");
  }
  if (const toml::node* n = root.get("sensor")) {
    const toml::table& sensor = r.Table(*n, "sensor");
    r.OnlyKeys(sensor, {"bias_n", "noise_n", "seed"}, "sensor.");
    if (const toml::node* v = sensor.get("bias_n"))
      s.sensor_bias_n = r.Vector<3>(*v, "sensor.bias_n");
    if (const toml::node* v = sensor.get("noise_n"))
      s.sensor_noise_n = r.NonNegative(*v, "sensor.noise_n");
    if (const toml::node* v = sensor.get("seed")) {
      const auto seed = Reader::Integer(*v);
      if (!seed || *seed < 0) r.Fail(v->source(), "'sensor.seed' must be a non-negative integer");
      s.seed = static_cast<std::uint64_t>(*seed);
    }
  }
  if (const toml::node* n = root.get("faults")) {
    ParseFaults(r, r.Table(*n, "faults"), &s.faults);
  }
  return s;
}

Scenario LoadScenario(const std::string& path) {
  return ParseScenario(boards::ReadTextFile<ScenarioError>(path, "scenario file"), path);
}

plant::PlantParams<5> MakePlantParams(const Scenario& s) {
  plant::PlantParams<5> p;
  p.chain = model::ScaleChain(model::MakeExoChain<double>(),
                              model::ChainScaling{s.length_scale, s.mass_scale});
  p.armature_kgm2 = s.armature_kgm2;
  p.viscous_nms = s.viscous_nms;
  p.coulomb_nm = s.coulomb_nm;
  p.hand_mass_kg = s.hand_mass_kg;
  p.hand_damping_nsm = s.hand_damping_nsm;
  p.hand_stiffness_nm = s.hand_stiffness_nm;
  p.cuff_stiffness_nm = s.cuff_stiffness_nm;
  p.cuff_damping_nsm = s.cuff_damping_nsm;
  p.stop_low_rad = s.stop_low_rad;
  p.stop_high_rad = s.stop_high_rad;
  p.stop_stiffness_nm_rad = s.stop_stiffness_nm_rad;
  p.stop_damping_nms_rad = s.stop_damping_nms_rad;
  return p;
}

plant::SensorParams MakeSensorParams(const Scenario& s) {
  plant::SensorParams sensor;
  sensor.bias_n = s.sensor_bias_n;
  sensor.noise_n = s.sensor_noise_n;
  sensor.seed = s.seed;
  return sensor;
}

}  // namespace exo::study
