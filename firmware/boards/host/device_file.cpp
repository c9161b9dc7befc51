// SPDX-License-Identifier: MIT
#include "exo/boards/device_file.hpp"

#include <cstdint>
#include <optional>

#include "exo/boards/toml_reader.hpp"

namespace exo::boards {
namespace {

using Reader = TomlReader<DeviceFileError>;

// A [low, high] pair of numbers, low < high [rad].
void ReadRange(const Reader& r, const toml::node& node, const std::string& key, float* low,
               float* high) {
  const toml::array& pair = r.Array(node, key);
  if (pair.size() != 2) {
    r.Fail(node.source(), "'" + key + "' must be [low, high]");
  }
  const double a = r.Number(*pair.get(0), key + "[0]");
  const double b = r.Number(*pair.get(1), key + "[1]");
  if (!(a < b)) {
    r.Fail(node.source(), "'" + key + "' must have low < high");
  }
  *low = static_cast<float>(a);
  *high = static_cast<float>(b);
}

drivers::MitRanges Motor(const Reader& r, const toml::node& node, const std::string& key) {
  const std::string name = r.String(node, key);
  if (name == "ak80-9") return drivers::kAk80_9;
  if (name == "ak60-6") return drivers::kAk60_6;
  r.Fail(node.source(), "'" + key + "' must be \"ak80-9\" or \"ak60-6\"");
}

// An integer in [low, high].
int IntegerIn(const Reader& r, const toml::node& node, const std::string& key, int low, int high,
              const std::string& range) {
  const std::optional<std::int64_t> v = Reader::Integer(node);
  if (!v || *v < low || *v > high) {
    r.Fail(node.source(), "'" + key + "' must be " + range);
  }
  return static_cast<int>(*v);
}

void ParseJoint(const Reader& r, const toml::table& t, int j, app::DeviceDescription* d) {
  const std::string at = "joint[" + std::to_string(j) + "].";
  r.OnlyKeys(t,
             {"motion", "motor", "hard_range_rad", "soft_range_rad", "velocity_limit_rad_s",
              "stop_kd_nms_rad", "bus", "can_id"},
             at);
  drivers::MitActuator& actuator = d->layout.actuators[j];
  if (const toml::node* v = t.get("bus")) {
    actuator.bus = static_cast<std::uint8_t>(IntegerIn(r, *v, at + "bus", 0, 1, "0 or 1"));
  }
  if (const toml::node* v = t.get("can_id")) {
    actuator.can_id =
        static_cast<std::uint8_t>(IntegerIn(r, *v, at + "can_id", 1, 0x7F, "an integer in 1-127"));
  }
  if (const toml::node* v = t.get("motion")) (void)r.String(*v, at + "motion");
  d->layout.actuators[j].ranges = Motor(r, r.Required(t, "motor", at), at + "motor");
  ReadRange(r, r.Required(t, "hard_range_rad", at), at + "hard_range_rad",
            &d->limits.position_low_rad[j], &d->limits.position_high_rad[j]);
  const toml::node& soft = r.Required(t, "soft_range_rad", at);
  ReadRange(r, soft, at + "soft_range_rad", &d->walls.low_rad[j], &d->walls.high_rad[j]);
  if (d->walls.low_rad[j] < d->limits.position_low_rad[j] ||
      d->walls.high_rad[j] > d->limits.position_high_rad[j]) {
    r.Fail(soft.source(), "'" + at + "soft_range_rad' must lie inside hard_range_rad");
  }
  d->limits.velocity_limit_rad_s[j] = static_cast<float>(
      r.Positive(r.Required(t, "velocity_limit_rad_s", at), at + "velocity_limit_rad_s"));
  if (const toml::node* v = t.get("stop_kd_nms_rad")) {
    d->safe_stop.kd_nms_rad[j] = static_cast<float>(r.NonNegative(*v, at + "stop_kd_nms_rad"));
  }
}

}  // namespace

app::DeviceDescription ParseDevice(const std::string& text, const std::string& source) {
  const Reader r(source);
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    r.Fail(e.source(), std::string(e.description()));
  }
  r.OnlyKeys(root, {"name", "description", "sensor_bus", "joint", "walls", "limits", "safe_stop"},
             "");
  app::DeviceDescription d;
  if (const toml::node* v = root.get("name")) (void)r.String(*v, "name");
  if (const toml::node* v = root.get("description")) (void)r.String(*v, "description");
  if (const toml::node* v = root.get("sensor_bus")) {
    d.layout.sensor_bus = static_cast<std::uint8_t>(IntegerIn(r, *v, "sensor_bus", 0, 1, "0 or 1"));
  }
  const toml::node& joints_node = r.Required(root, "joint", "");
  const toml::array& joints = r.Array(joints_node, "joint");
  if (joints.size() != static_cast<std::size_t>(app::kSupervisedJoints)) {
    r.Fail(joints_node.source(),
           "'joint' must list the 5 joints, in the chain's order ([[joint]])");
  }
  for (int j = 0; j < app::kSupervisedJoints; ++j) {
    ParseJoint(r, r.Table(*joints.get(static_cast<std::size_t>(j)), "joint"), j, &d);
  }
  const drivers::LayoutCheck layout = d.layout.Check();
  if (layout.status != Status::kOk) {
    const std::string joint =
        layout.joint >= 0 ? "'joint[" + std::to_string(layout.joint) + "]' " : "the layout ";
    const std::string other =
        layout.other >= 0 ? " joint[" + std::to_string(layout.other) + "]" : "";
    const toml::node& at =
        layout.joint >= 0 ? *joints.get(static_cast<std::size_t>(layout.joint)) : joints_node;
    r.Fail(at.source(), joint + layout.reason + other);
  }
  if (const toml::node* n = root.get("walls")) {
    const toml::table& t = r.Table(*n, "walls");
    r.OnlyKeys(t, {"stiffness_nm_rad", "damping_nms_rad", "damping_ramp_rad"}, "walls.");
    if (const toml::node* v = t.get("stiffness_nm_rad"))
      d.walls.stiffness_nm_rad = static_cast<float>(r.NonNegative(*v, "walls.stiffness_nm_rad"));
    if (const toml::node* v = t.get("damping_nms_rad"))
      d.walls.damping_nms_rad = static_cast<float>(r.NonNegative(*v, "walls.damping_nms_rad"));
    if (const toml::node* v = t.get("damping_ramp_rad"))
      d.walls.damping_ramp_rad = static_cast<float>(r.Positive(*v, "walls.damping_ramp_rad"));
  }
  if (const toml::node* n = root.get("limits")) {
    const toml::table& t = r.Table(*n, "limits");
    r.OnlyKeys(t,
               {"cuff_force_n", "torque_rate_nm_s", "temperature_warning_c", "temperature_limit_c"},
               "limits.");
    if (const toml::node* v = t.get("cuff_force_n"))
      d.limits.cuff_force_limit_n = static_cast<float>(r.Positive(*v, "limits.cuff_force_n"));
    if (const toml::node* v = t.get("torque_rate_nm_s"))
      d.torque_rate_limit_nm_s = static_cast<float>(r.Positive(*v, "limits.torque_rate_nm_s"));
    if (const toml::node* v = t.get("temperature_warning_c"))
      d.limits.temperature_warning_c =
          static_cast<float>(r.Number(*v, "limits.temperature_warning_c"));
    if (const toml::node* v = t.get("temperature_limit_c")) {
      d.limits.temperature_limit_c = static_cast<float>(r.Number(*v, "limits.temperature_limit_c"));
      if (!(d.limits.temperature_warning_c < d.limits.temperature_limit_c)) {
        r.Fail(v->source(), "'limits.temperature_limit_c' must be above the warning temperature");
      }
    }
  }
  if (const toml::node* n = root.get("safe_stop")) {
    const toml::table& t = r.Table(*n, "safe_stop");
    r.OnlyKeys(t, {"hold_s"}, "safe_stop.");
    if (const toml::node* v = t.get("hold_s")) {
      // Bounded before the conversion to ticks: a huge value would overflow int (found by
      // fuzz_device).
      const double hold_s = r.NonNegative(*v, "safe_stop.hold_s");
      if (hold_s > 60.0) r.Fail(v->source(), "'safe_stop.hold_s' must be at most 60 s");
      d.safe_stop.hold_ticks = static_cast<int>(hold_s * 1000.0 + 0.5);
    }
  }
  if (d.Validate() != Status::kOk) {
    r.Fail(root.source(),
           "the device does not fit its motors (a range beyond the encoder's or a damping gain "
           "above its kd range)");
  }
  return d;
}

app::DeviceDescription LoadDevice(const std::string& path) {
  return ParseDevice(ReadTextFile<DeviceFileError>(path, "device file"), path);
}

}  // namespace exo::boards
