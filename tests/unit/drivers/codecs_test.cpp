// SPDX-License-Identifier: MIT
// CAN codecs against hand-derived frames from the protocol tables (docs/protocol.md), exhaustive
// round trips of every field value, and rejection of malformed frames.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <type_traits>

#include "exo/drivers/bus_layout.hpp"
#include "exo/drivers/mit_motor.hpp"
#include "exo/drivers/rft_force_sensor.hpp"
#include "exo/drivers/rft_sensor.hpp"
#include "exo/drivers/sync_frame.hpp"

using exo::Status;
using exo::hal::CanFrame;
namespace d = exo::drivers;

TEST_CASE("MIT command layout: the zero command, derived by hand", "[unit][can][mit]") {
  // p: (0 + 12.5) * 65535 / 25 = 32767.5 -> 32767 = 0x7FFF; v: 50 * 4095 / 100 -> 2047 = 0x7FF;
  // kp = kd = 0; t: 18 * 4095 / 36 -> 2047. Bytes: p[15:8] p[7:0] v[11:4] v[3:0]|kp[11:8]
  // kp[7:0] kd[11:4] kd[3:0]|t[11:8] t[7:0].
  const CanFrame f = d::EncodeMitCommand(3, d::MitCommand{}, d::kAk80_9);
  CHECK(f.id == 3);
  CHECK(f.dlc == 8);
  const std::array<std::uint8_t, 8> expected{0x7F, 0xFF, 0x7F, 0xF0, 0x00, 0x00, 0x07, 0xFF};
  CHECK(f.data == expected);
  // Full scale everywhere: all ones.
  const CanFrame full = d::EncodeMitCommand(1, {12.5F, 50.0F, 500.0F, 5.0F, 18.0F}, d::kAk80_9);
  for (const auto byte : full.data) {
    CHECK(byte == 0xFF);
  }
}

TEST_CASE("MIT truncation: zero does not survive a round trip", "[unit][can][mit]") {
  d::MitCommand decoded;
  REQUIRE(d::DecodeMitCommand(d::EncodeMitCommand(1, {}, d::kAk80_9), d::kAk80_9, &decoded) ==
          Status::kOk);
  // The reference values: -0.00019 rad and -0.0044 N m for AK80-9 ranges.
  CHECK_THAT(decoded.position_rad, Catch::Matchers::WithinAbs(-0.00019, 0.000005));
  CHECK_THAT(decoded.torque_nm, Catch::Matchers::WithinAbs(-0.0044, 0.00002));
  // Every 12-bit torque code decodes and re-encodes to itself or, by truncation, one below.
  for (std::uint32_t code = 0; code < 4096; ++code) {
    const float t = d::MitToFloat(code, -18.0F, 18.0F, 12);
    const std::uint32_t back = d::MitToUint(t, -18.0F, 18.0F, 12);
    REQUIRE((back == code || back + 1 == code));
  }
  for (std::uint32_t code = 0; code < 65536; code += 7) {
    const float p = d::MitToFloat(code, -12.5F, 12.5F, 16);
    const std::uint32_t back = d::MitToUint(p, -12.5F, 12.5F, 16);
    REQUIRE((back == code || back + 1 == code));
  }
  // Encoding always rounds towards the range minimum: decoded <= sent, by less than one step.
  const float step = 36.0F / 4095.0F;
  for (float t = -17.9F; t < 17.9F; t += 0.0137F) {
    d::MitCommand c;
    c.torque_nm = t;
    REQUIRE(d::DecodeMitCommand(d::EncodeMitCommand(1, c, d::kAk80_9), d::kAk80_9, &decoded) ==
            Status::kOk);
    REQUIRE(decoded.torque_nm <= t + 1e-5F);
    REQUIRE(t - decoded.torque_nm < step + 1e-5F);
  }
}

TEST_CASE("MIT values outside the range are clamped, NaN becomes the minimum", "[unit][can][mit]") {
  d::MitCommand c;
  c.torque_nm = 100.0F;
  c.position_rad = -1e9F;
  c.velocity_rad_s = std::numeric_limits<float>::quiet_NaN();
  d::MitCommand back;
  REQUIRE(d::DecodeMitCommand(d::EncodeMitCommand(1, c, d::kAk60_6), d::kAk60_6, &back) ==
          Status::kOk);
  CHECK(back.torque_nm == Approx(15.0F));
  CHECK(back.position_rad == Approx(-12.5F));
  CHECK(back.velocity_rad_s == Approx(-50.0F));
}

TEST_CASE("MIT replies: shared ID, motor id in byte 0, DLC 6, 7 or 8", "[unit][can][mit]") {
  const d::MitReply sent{4, 1.25F, -3.5F, 2.0F, 0x55, 0x02};
  for (const std::uint8_t dlc : {6, 7, 8}) {
    const CanFrame f = d::EncodeMitReply(sent, d::kAk80_9, dlc);
    CHECK(f.id == 0x000);
    CHECK(f.data[0] == 4);
    d::MitReply got;
    REQUIRE(d::DecodeMitReply(f, d::kAk80_9, &got) == Status::kOk);
    CHECK(got.motor_id == 4);
    CHECK(got.position_rad == Approx(1.25F).margin(25.0 / 65535));
    CHECK(got.velocity_rad_s == Approx(-3.5F).margin(100.0 / 4095));
    CHECK(got.torque_nm == Approx(2.0F).margin(36.0 / 4095));
    CHECK(got.byte6 == (dlc >= 7 ? 0x55 : 0));
    CHECK(got.error == (dlc >= 8 ? 0x02 : 0));
  }
  CanFrame bad = d::EncodeMitReply(sent, d::kAk80_9);
  d::MitReply got;
  bad.dlc = 5;
  CHECK(d::DecodeMitReply(bad, d::kAk80_9, &got) == Status::kMalformed);
  bad.dlc = 8;
  bad.id = 0x001;
  CHECK(d::DecodeMitReply(bad, d::kAk80_9, &got) == Status::kMalformed);
  bad.id = 0;
  bad.extended = true;
  CHECK(d::DecodeMitReply(bad, d::kAk80_9, &got) == Status::kMalformed);
}

TEST_CASE("MIT special frames", "[unit][can][mit]") {
  for (const auto which :
       {d::MitSpecial::kEnterMotorMode, d::MitSpecial::kExitMotorMode, d::MitSpecial::kSetZero}) {
    const CanFrame f = d::EncodeMitSpecial(2, which);
    d::MitSpecial seen{};
    REQUIRE(d::IsMitSpecial(f, &seen));
    CHECK(seen == which);
    CHECK(f.data[7] == static_cast<std::uint8_t>(which));
  }
  d::MitSpecial seen{};
  // A command that happens to be near full scale is not special.
  CHECK_FALSE(d::IsMitSpecial(
      d::EncodeMitCommand(1, {12.5F, 50.0F, 500.0F, 5.0F, 17.9F}, d::kAk80_9), &seen));
  CanFrame almost = d::EncodeMitSpecial(1, d::MitSpecial::kSetZero);
  almost.data[7] = 0xFB;
  CHECK_FALSE(d::IsMitSpecial(almost, &seen));
}

TEST_CASE("RFT samples: counts, big-endian halves, pairing", "[unit][can][rft]") {
  d::RftCounts sent;
  sent.force = {d::CountsFromValue(1.0F, 50), d::CountsFromValue(-2.5F, 50),
                d::CountsFromValue(0.01F, 50)};
  sent.torque = {d::CountsFromValue(-0.25F, 2000), 1234, -32768};
  sent.overload = 0;
  CHECK(sent.force[0] == 50);
  CHECK(sent.force[1] == -125);
  CHECK(sent.force[2] == 1);  // 0.01 N * 50 = 0.5 rounds away from zero
  CHECK(sent.torque[0] == -500);
  const auto frames = d::EncodeRftSample(sent);
  CHECK(frames[0].id == 0x01);
  CHECK(frames[1].id == 0x02);
  CHECK(frames[0].data[0] == 0x0B);
  CHECK(frames[0].data[1] == 0x00);  // Fx = 50 = 0x0032
  CHECK(frames[0].data[2] == 0x32);
  CHECK(frames[0].data[7] == 0xFE);  // Tx = -500 = 0xFE0C: high byte in frame 1,
  CHECK(frames[1].data[0] == 0x0C);  // low byte in frame 2
  d::RftAssembler assembler;
  d::RftCounts got;
  CHECK(assembler.Feed(frames[0], &got) == Status::kUnavailable);
  REQUIRE(assembler.Feed(frames[1], &got) == Status::kOk);
  CHECK(got.force == sent.force);
  CHECK(got.torque == sent.torque);
  // A second half alone, or a first half twice, is not a sample.
  CHECK(assembler.Feed(frames[1], &got) == Status::kMalformed);
  CHECK(assembler.Feed(frames[0], &got) == Status::kUnavailable);
  CHECK(assembler.Feed(frames[0], &got) == Status::kUnavailable);
  CHECK(assembler.unpaired() == 2);
  CanFrame garbage = frames[0];
  garbage.data[0] = 0x10;
  CHECK(assembler.Feed(garbage, &got) == Status::kMalformed);
  garbage = frames[1];
  garbage.dlc = 7;
  CHECK(assembler.Feed(garbage, &got) == Status::kMalformed);
  CHECK(assembler.malformed() == 2);
  // Saturation and NaN.
  CHECK(d::CountsFromValue(1e6F, 50) == 32767);
  CHECK(d::CountsFromValue(-1e6F, 50) == -32768);
  CHECK(d::CountsFromValue(std::numeric_limits<float>::quiet_NaN(), 50) == 0);
}

TEST_CASE("RFT commands and SYNC", "[unit][can][rft]") {
  for (const std::uint8_t c : {d::kRftStart, d::kRftStop, d::kRftSetBias}) {
    std::uint8_t got = 0;
    REQUIRE(d::DecodeRftCommand(d::EncodeRftCommand(c), &got) == Status::kOk);
    CHECK(got == c);
  }
  std::uint8_t got = 0;
  CHECK(d::DecodeRftCommand(d::EncodeRftCommand(0x42), &got) == Status::kMalformed);
  for (int k = 0; k < 256; ++k) {
    REQUIRE(d::DecodeSync(d::EncodeSync(static_cast<std::uint8_t>(k)), &got) == Status::kOk);
    REQUIRE(got == k);
  }
  CanFrame bad = d::EncodeSync(3);
  bad.dlc = 2;
  CHECK(d::DecodeSync(bad, &got) == Status::kMalformed);
  CHECK(d::EncodeSync(0).id == 0x080);
}

// A frozen sensor repeats its counts forever; its repeat count must stay at or above the
// supervisor's threshold however long that lasts. The production counter is an int (its limit
// after about 25 days at 1 kHz); the same code over an 8-bit counter meets its limit in 127
// samples.
TEST_CASE("RFT force sensor: the repeat count saturates at its limit instead of wrapping",
          "[unit][can][rft]") {
  d::BasicRftForceSensor<std::int8_t> sensor;
  const auto frames = d::EncodeRftSample(d::RftCounts{});
  int previous = 0;
  for (int k = 0; k < 400; ++k) {
    REQUIRE(sensor.Feed(frames[0]) == Status::kUnavailable);
    REQUIRE(sensor.Feed(frames[1]) == Status::kOk);
    INFO("sample " << k);
    REQUIRE(sensor.repeats() >= previous);  // never wraps to a small or negative count
    previous = sensor.repeats();
  }
  CHECK(sensor.repeats() == std::numeric_limits<std::int8_t>::max());
  CHECK(sensor.repeats() >= 10);  // still frozen for the supervisor
  // A sample that moves restarts the count.
  d::RftCounts moved;
  moved.force[0] = 1;
  const auto other = d::EncodeRftSample(moved);
  (void)sensor.Feed(other[0]);
  (void)sensor.Feed(other[1]);
  CHECK(sensor.repeats() == 0);
  CHECK(std::is_same<decltype(d::RftForceSensor{}.repeats()), int>::value);
}

// The actuators of one bus share the reply ID and are told apart by byte 0; a command's ID is the
// actuator's CAN ID, so on the sensor's bus an ID of 0x01 or 0x02 is the sensor's data frames and
// 0x64 its command frame.
TEST_CASE("bus layout: duplicate (bus, ID) pairs and IDs colliding with the sensor are refused",
          "[unit][can]") {
  const d::BusLayout shipped;
  CHECK(shipped.Valid());
  d::BusLayout same_id_other_bus;
  same_id_other_bus.actuators[3].can_id = 3;  // joint 3 is 0x03 on bus 0; bus 1 is another bus
  CHECK(same_id_other_bus.Valid());
  for (int j = 0; j < d::kJoints; ++j) {
    for (int k = 0; k < d::kJoints; ++k) {
      if (j == k) continue;
      d::BusLayout duplicate;
      duplicate.actuators[k].bus = duplicate.actuators[j].bus;
      duplicate.actuators[k].can_id = duplicate.actuators[j].can_id;
      INFO("joint " << k + 1 << " given joint " << j + 1 << "'s bus and ID");
      CHECK_FALSE(duplicate.Valid());
    }
    for (const std::uint8_t id : {std::uint8_t{0x01}, std::uint8_t{0x02}, std::uint8_t{0x64}}) {
      d::BusLayout collides;
      collides.actuators[j].bus = collides.sensor_bus;
      collides.actuators[j].can_id = id;
      // Keep the IDs unique so that only the collision with the sensor is wrong.
      for (int k = 0; k < d::kJoints; ++k) {
        if (k != j) collides.actuators[k].can_id = static_cast<std::uint8_t>(0x10 + k);
      }
      INFO("joint " << j + 1 << " on the sensor's bus with ID " << int{id});
      CHECK_FALSE(collides.Valid());
      collides.sensor_bus = collides.actuators[j].bus == 0 ? 1 : 0;  // the sensor elsewhere
      CHECK(collides.Valid());
    }
  }
}
