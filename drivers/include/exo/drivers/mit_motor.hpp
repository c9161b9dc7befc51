// SPDX-License-Identifier: MIT
// MIT mini-cheetah motor mode (Ben Katz's firmware; T-Motor/CubeMars AK series), pure codec, both
// directions (the firmware encodes commands and decodes replies; the plant does the reverse).
// docs/protocol.md has the bit layouts; the scaling reproduces the reference firmware exactly,
// including the truncating encode: x_int = (int)((x - min) (2^bits - 1) / (max - min)), so 0.0
// comes back as -0.00019 rad or -0.0044 N m (AK80-9).
//   command  host -> motor, ID = motor id, DLC 8: p16 v12 kp12 kd12 t12, big-endian, nibble-shared
//   reply    motor -> host, ID 0x000, byte 0 = motor id, p16 v12 t12; DLC 6, 7 or 8 accepted
//   special  FF..FC enter motor mode, FF..FD exit, FF..FE set zero (to the motor's ID)
#pragma once

#include <array>
#include <cstdint>

#include "exo/hal/can.hpp"
#include "exo/status.hpp"

namespace exo::drivers {

// Field ranges of one motor model (as configured in its flash).
struct MitRanges {
  float position_rad = 12.5F;    // +/-
  float velocity_rad_s = 50.0F;  // +/-
  float kp_max = 500.0F;         // [0, kp_max] N m/rad
  float kd_max = 5.0F;           // [0, kd_max] N m s/rad
  float torque_nm = 18.0F;       // +/-
};
inline constexpr MitRanges kAk80_9{12.5F, 50.0F, 500.0F, 5.0F, 18.0F};
inline constexpr MitRanges kAk60_6{12.5F, 50.0F, 500.0F, 5.0F, 15.0F};

inline constexpr std::uint32_t kMitReplyId = 0x000;

struct MitCommand {
  float position_rad = 0;
  float velocity_rad_s = 0;
  float kp = 0;
  float kd = 0;
  float torque_nm = 0;
};

struct MitReply {
  std::uint8_t motor_id = 0;
  float position_rad = 0;
  float velocity_rad_s = 0;
  float torque_nm = 0;
  std::uint8_t byte6 = 0;  // Katz: bus voltage; CubeMars: temperature (DLC >= 7)
  std::uint8_t error = 0;  // CubeMars error code (DLC 8)
  bool extended = false;   // DLC 8: byte 6 is the temperature [deg C] and byte 7 the error code
};

enum class MitSpecial : std::uint8_t {
  kEnterMotorMode = 0xFC,
  kExitMotorMode = 0xFD,
  kSetZero = 0xFE
};

// The reference firmware's float_to_uint / uint_to_float.
constexpr std::uint32_t MitToUint(float x, float min, float max, int bits) {
  const float clamped = x < min ? min : (x > max ? max : x);
  // NaN fails both comparisons above and would reach the cast: send the field's minimum instead.
  const float safe = clamped == clamped ? clamped : min;
  return static_cast<std::uint32_t>((safe - min) * static_cast<float>((1U << bits) - 1U) /
                                    (max - min));
}
constexpr float MitToFloat(std::uint32_t x, float min, float max, int bits) {
  return static_cast<float>(x) * (max - min) / static_cast<float>((1U << bits) - 1U) + min;
}

inline hal::CanFrame EncodeMitCommand(std::uint8_t motor_id, const MitCommand& c,
                                      const MitRanges& r) {
  const std::uint32_t p = MitToUint(c.position_rad, -r.position_rad, r.position_rad, 16);
  const std::uint32_t v = MitToUint(c.velocity_rad_s, -r.velocity_rad_s, r.velocity_rad_s, 12);
  const std::uint32_t kp = MitToUint(c.kp, 0.0F, r.kp_max, 12);
  const std::uint32_t kd = MitToUint(c.kd, 0.0F, r.kd_max, 12);
  const std::uint32_t t = MitToUint(c.torque_nm, -r.torque_nm, r.torque_nm, 12);
  hal::CanFrame f;
  f.id = motor_id;
  f.dlc = 8;
  f.data = {static_cast<std::uint8_t>(p >> 8),
            static_cast<std::uint8_t>(p & 0xFF),
            static_cast<std::uint8_t>(v >> 4),
            static_cast<std::uint8_t>(((v & 0xF) << 4) | (kp >> 8)),
            static_cast<std::uint8_t>(kp & 0xFF),
            static_cast<std::uint8_t>(kd >> 4),
            static_cast<std::uint8_t>(((kd & 0xF) << 4) | (t >> 8)),
            static_cast<std::uint8_t>(t & 0xFF)};
  return f;
}

inline bool IsMitSpecial(const hal::CanFrame& f, MitSpecial* which) {
  if (f.dlc != 8) {
    return false;
  }
  for (int i = 0; i < 7; ++i) {
    if (f.data[i] != 0xFF) {
      return false;
    }
  }
  if (f.data[7] < 0xFC || f.data[7] > 0xFE) {
    return false;
  }
  *which = static_cast<MitSpecial>(f.data[7]);
  return true;
}

inline hal::CanFrame EncodeMitSpecial(std::uint8_t motor_id, MitSpecial which) {
  hal::CanFrame f;
  f.id = motor_id;
  f.dlc = 8;
  f.data = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, static_cast<std::uint8_t>(which)};
  return f;
}

// The plant's side: a command frame to this motor. kMalformed: wrong DLC, extended or remote frame
// (a special frame is not a command: check IsMitSpecial first).
inline Status DecodeMitCommand(const hal::CanFrame& f, const MitRanges& r, MitCommand* c) {
  if (f.dlc != 8 || f.extended || f.remote) {
    return Status::kMalformed;
  }
  const auto& d = f.data;
  const std::uint32_t p = (static_cast<std::uint32_t>(d[0]) << 8) | d[1];
  const std::uint32_t v = (static_cast<std::uint32_t>(d[2]) << 4) | (d[3] >> 4);
  const std::uint32_t kp = (static_cast<std::uint32_t>(d[3] & 0xF) << 8) | d[4];
  const std::uint32_t kd = (static_cast<std::uint32_t>(d[5]) << 4) | (d[6] >> 4);
  const std::uint32_t t = (static_cast<std::uint32_t>(d[6] & 0xF) << 8) | d[7];
  c->position_rad = MitToFloat(p, -r.position_rad, r.position_rad, 16);
  c->velocity_rad_s = MitToFloat(v, -r.velocity_rad_s, r.velocity_rad_s, 12);
  c->kp = MitToFloat(kp, 0.0F, r.kp_max, 12);
  c->kd = MitToFloat(kd, 0.0F, r.kd_max, 12);
  c->torque_nm = MitToFloat(t, -r.torque_nm, r.torque_nm, 12);
  return Status::kOk;
}

inline hal::CanFrame EncodeMitReply(const MitReply& reply, const MitRanges& r,
                                    std::uint8_t dlc = 8) {
  const std::uint32_t p = MitToUint(reply.position_rad, -r.position_rad, r.position_rad, 16);
  const std::uint32_t v = MitToUint(reply.velocity_rad_s, -r.velocity_rad_s, r.velocity_rad_s, 12);
  const std::uint32_t t = MitToUint(reply.torque_nm, -r.torque_nm, r.torque_nm, 12);
  hal::CanFrame f;
  f.id = kMitReplyId;
  f.dlc = dlc < 6 ? 6 : (dlc > 8 ? 8 : dlc);
  f.data = {reply.motor_id,
            static_cast<std::uint8_t>(p >> 8),
            static_cast<std::uint8_t>(p & 0xFF),
            static_cast<std::uint8_t>(v >> 4),
            static_cast<std::uint8_t>(((v & 0xF) << 4) | (t >> 8)),
            static_cast<std::uint8_t>(t & 0xFF),
            reply.byte6,
            reply.error};
  return f;
}

// The firmware's side. kMalformed: not ID 0x000, DLC outside 6..8, extended or remote.
inline Status DecodeMitReply(const hal::CanFrame& f, const MitRanges& r, MitReply* reply) {
  if (f.id != kMitReplyId || f.extended || f.remote || f.dlc < 6 || f.dlc > 8) {
    return Status::kMalformed;
  }
  const auto& d = f.data;
  reply->motor_id = d[0];
  const std::uint32_t p = (static_cast<std::uint32_t>(d[1]) << 8) | d[2];
  const std::uint32_t v = (static_cast<std::uint32_t>(d[3]) << 4) | (d[4] >> 4);
  const std::uint32_t t = (static_cast<std::uint32_t>(d[4] & 0xF) << 8) | d[5];
  reply->position_rad = MitToFloat(p, -r.position_rad, r.position_rad, 16);
  reply->velocity_rad_s = MitToFloat(v, -r.velocity_rad_s, r.velocity_rad_s, 12);
  reply->torque_nm = MitToFloat(t, -r.torque_nm, r.torque_nm, 12);
  reply->byte6 = f.dlc >= 7 ? d[6] : 0;
  reply->error = f.dlc >= 8 ? d[7] : 0;
  reply->extended = f.dlc >= 8;
  return Status::kOk;
}

}  // namespace exo::drivers
