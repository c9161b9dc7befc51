// SPDX-License-Identifier: MIT
// The device description file (boards/host/device_file.hpp): the shipped file is the firmware's
// compiled-in device, and bad files are refused with their file and line.
#include "exo/boards/device_file.hpp"

#include <catch2/catch.hpp>
#include <string>

using exo::app::DeviceDescription;
using exo::boards::DeviceFileError;

namespace {

std::string ErrorOf(const std::string& text) {
  try {
    (void)exo::boards::ParseDevice(text, "bad.toml");
  } catch (const DeviceFileError& e) {
    return e.what();
  }
  return "(accepted)";
}

// One [[joint]] table with the given hard and soft ranges and motor.
std::string Joint(const std::string& hard = "[-1.0, 1.0]", const std::string& soft = "[-0.8, 0.8]",
                  const std::string& motor = "ak80-9", const std::string& extra = "") {
  return "[[joint]]\nmotor = \"" + motor + "\"\nhard_range_rad = " + hard +
         "\nsoft_range_rad = " + soft + "\nvelocity_limit_rad_s = 6.0\n" + extra;
}

// A joint with the default ranges at `bus` and `can_id` (six lines).
std::string JointAt(int bus, int can_id) {
  return Joint("[-1.0, 1.0]", "[-0.8, 0.8]", "ak80-9",
               "bus = " + std::to_string(bus) + "\ncan_id = " + std::to_string(can_id) + "\n");
}

std::string Joints(int n) {
  std::string text;
  for (int j = 0; j < n; ++j) text += Joint();
  return text;
}

}  // namespace

TEST_CASE("the shipped device file is the firmware's compiled-in device", "[unit][app]") {
  const DeviceDescription file = exo::boards::LoadDevice(EXO_DEVICE_FILE);
  const DeviceDescription built_in;
  for (int j = 0; j < exo::app::kSupervisedJoints; ++j) {
    INFO("joint " << j + 1);
    CHECK(file.layout.actuators[j].ranges.torque_nm ==
          built_in.layout.actuators[j].ranges.torque_nm);
    CHECK(file.limits.position_low_rad[j] == built_in.limits.position_low_rad[j]);
    CHECK(file.limits.position_high_rad[j] == built_in.limits.position_high_rad[j]);
    CHECK(file.walls.low_rad[j] == Approx(built_in.walls.low_rad[j]).margin(1e-6));
    CHECK(file.walls.high_rad[j] == Approx(built_in.walls.high_rad[j]).margin(1e-6));
    CHECK(file.limits.velocity_limit_rad_s[j] == built_in.limits.velocity_limit_rad_s[j]);
    CHECK(file.safe_stop.kd_nms_rad[j] == built_in.safe_stop.kd_nms_rad[j]);
  }
  CHECK(file.walls.stiffness_nm_rad == built_in.walls.stiffness_nm_rad);
  CHECK(file.walls.damping_nms_rad == built_in.walls.damping_nms_rad);
  CHECK(file.walls.damping_ramp_rad == built_in.walls.damping_ramp_rad);
  CHECK(file.limits.cuff_force_limit_n == built_in.limits.cuff_force_limit_n);
  CHECK(file.torque_rate_limit_nm_s == built_in.torque_rate_limit_nm_s);
  CHECK(file.limits.temperature_warning_c == built_in.limits.temperature_warning_c);
  CHECK(file.limits.temperature_limit_c == built_in.limits.temperature_limit_c);
  CHECK(file.safe_stop.hold_ticks == built_in.safe_stop.hold_ticks);
  CHECK(file.Validate() == exo::Status::kOk);
}

TEST_CASE("a device file's motors set the torque limits; what it leaves out keeps the default",
          "[unit][app]") {
  const DeviceDescription d =
      exo::boards::ParseDevice(Joints(4) + Joint("[-1.0, 1.0]", "[-0.8, 0.8]", "ak80-9"), "d.toml");
  CHECK(d.layout.TorqueLimitNm(4) == 18.0F);  // joint 5 given an AK80-9
  CHECK(d.limits.position_low_rad[2] == -1.0F);
  CHECK(d.walls.high_rad[2] == 0.8F);
  CHECK(d.torque_rate_limit_nm_s == DeviceDescription{}.torque_rate_limit_nm_s);
}

TEST_CASE("a device file may place the actuators and the sensor on the buses", "[unit][app]") {
  const DeviceDescription d =
      exo::boards::ParseDevice("sensor_bus = 0\n" + JointAt(1, 1) + JointAt(1, 2) + JointAt(1, 3) +
                                   JointAt(0, 4) + JointAt(0, 5),
                               "d.toml");
  CHECK(d.layout.sensor_bus == 0);
  CHECK(d.layout.actuators[0].bus == 1);
  CHECK(d.layout.actuators[4].can_id == 5);
  CHECK(d.layout.Valid());
}

TEST_CASE("bad device files are rejected with file, line and key", "[unit][app]") {
  struct Case {
    std::string text;
    std::string expected;
  };
  const Case cases[] = {
      {"name = \"d\"\n", "bad.toml:1: missing required key 'joint'"},
      {"colour = 3\n" + Joints(5), "bad.toml:1: unknown key 'colour'"},
      {Joints(4), "bad.toml:1: 'joint' must list the 5 joints"},
      {Joint() + Joint("[1.0, -1.0]") + Joints(3),
       "bad.toml:8: 'joint[1].hard_range_rad' must have"},
      {Joint() + Joint("[-1.0, 1.0]", "[-1.2, 0.8]") + Joints(3),
       "bad.toml:9: 'joint[1].soft_range_rad' must lie inside"},
      {Joint("[-1.0, 1.0]", "[-0.8, 0.8]", "ak10-1") + Joints(4),
       "bad.toml:2: 'joint[0].motor' must be"},
      {Joint("[-13.0, 1.0]", "[-0.8, 0.8]") + Joints(4), "bad.toml:1: the device does not fit"},
      {Joints(5) + "[limits]\ntorque_rate_nm_s = -1\n",
       "bad.toml:27: 'limits.torque_rate_nm_s' must be positive"},
      {Joints(5) + "[safe_stop]\nhold_ticks = 5\n",
       "bad.toml:27: unknown key 'safe_stop.hold_ticks'"},
      {"[[joint]\n", "bad.toml:1:"},
      // The bus layout: a (bus, ID) pair twice, an ID the sensor's frames use on its bus.
      {JointAt(0, 1) + JointAt(0, 1) + JointAt(0, 3) + JointAt(1, 4) + JointAt(1, 5),
       "bad.toml:8: 'joint[1]' has the same bus and CAN ID as joint[0]"},
      {JointAt(0, 1) + JointAt(0, 2) + JointAt(0, 3) + JointAt(1, 1) + JointAt(1, 5),
       "bad.toml:22: 'joint[3]' has a CAN ID that the force sensor's frames use on its bus"},
      {JointAt(0, 1) + JointAt(0, 2) + JointAt(0, 3) + JointAt(1, 4) + JointAt(1, 0x64),
       "bad.toml:29: 'joint[4]' has a CAN ID that the force sensor's frames use on its bus"},
      {"sensor_bus = 0\n" + Joints(5),
       "bad.toml:2: 'joint[0]' has a CAN ID that the force sensor's frames use on its bus"},
      {Joint() + JointAt(2, 9) + Joints(3), "bad.toml:11: 'joint[1].bus' must be 0 or 1"},
      {Joint() + JointAt(0, 128) + Joints(3), "bad.toml:12: 'joint[1].can_id' must be"},
  };
  for (const Case& c : cases) {
    const std::string error = ErrorOf(c.text);
    INFO("input:\n" << c.text << "\nerror: " << error);
    CHECK(error.rfind(c.expected, 0) == 0);
  }
  CHECK_THROWS_AS(exo::boards::LoadDevice("/nonexistent/device.toml"), DeviceFileError);
}
