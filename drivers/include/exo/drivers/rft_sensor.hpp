// SPDX-License-Identifier: MIT
// Robotous RFT-style 6-axis force/torque sensor over CAN, pure codec (firmware and plant).
//   command  host -> sensor, ID 0x64, DLC 8: byte 0 = 0x0B start output, 0x0C stop, 0x11 set bias
//   data     sensor -> host, two frames per sample, int16 big-endian:
//            0x01 [0x0B, Fx_H, Fx_L, Fy_H, Fy_L, Fz_H, Fz_L, Tx_H]
//            0x02 [Tx_L, Ty_H, Ty_L, Tz_H, Tz_L, overload, 0, 0]
//            F = raw / 50 N, T = raw / 2000 N m.
// A sample is complete only when both halves of the same sample arrived: the assembler pairs a
// 0x02 with the 0x01 just before it and drops an unpaired half (counted).
#pragma once

#include <array>
#include <cstdint>

#include "exo/hal/can.hpp"
#include "exo/status.hpp"

namespace exo::drivers {

inline constexpr std::uint32_t kRftCommandId = 0x64;
inline constexpr std::uint32_t kRftFirstId = 0x01;
inline constexpr std::uint32_t kRftSecondId = 0x02;
inline constexpr std::uint8_t kRftStart = 0x0B;
inline constexpr std::uint8_t kRftStop = 0x0C;
inline constexpr std::uint8_t kRftSetBias = 0x11;
inline constexpr float kRftForceCountsPerNewton = 50.0F;
inline constexpr float kRftTorqueCountsPerNm = 2000.0F;

// Raw counts as on the wire.
struct RftCounts {
  std::array<std::int16_t, 3> force{};   // 1/50 N
  std::array<std::int16_t, 3> torque{};  // 1/2000 N m
  std::uint8_t overload = 0;             // non-zero: an axis is over range
};

inline std::int16_t CountsFromValue(float value, float counts_per_unit) {
  const float scaled = value * counts_per_unit;
  const float rounded = scaled >= 0.0F ? scaled + 0.5F : scaled - 0.5F;
  if (!(rounded > -32768.0F)) {  // NaN lands here too
    return rounded == rounded ? static_cast<std::int16_t>(-32768) : 0;
  }
  if (rounded > 32767.0F) {
    return 32767;
  }
  return static_cast<std::int16_t>(rounded);
}

inline hal::CanFrame EncodeRftCommand(std::uint8_t command) {
  hal::CanFrame f;
  f.id = kRftCommandId;
  f.dlc = 8;
  f.data = {command, 0, 0, 0, 0, 0, 0, 0};
  return f;
}

inline Status DecodeRftCommand(const hal::CanFrame& f, std::uint8_t* command) {
  if (f.id != kRftCommandId || f.dlc != 8 || f.extended || f.remote) {
    return Status::kMalformed;
  }
  if (f.data[0] != kRftStart && f.data[0] != kRftStop && f.data[0] != kRftSetBias) {
    return Status::kMalformed;
  }
  *command = f.data[0];
  return Status::kOk;
}

inline std::array<hal::CanFrame, 2> EncodeRftSample(const RftCounts& c) {
  auto hi = [](std::int16_t v) {
    return static_cast<std::uint8_t>(static_cast<std::uint16_t>(v) >> 8);
  };
  auto lo = [](std::int16_t v) {
    return static_cast<std::uint8_t>(static_cast<std::uint16_t>(v) & 0xFF);
  };
  std::array<hal::CanFrame, 2> frames;
  frames[0].id = kRftFirstId;
  frames[0].dlc = 8;
  frames[0].data = {kRftStart,      hi(c.force[0]), lo(c.force[0]), hi(c.force[1]),
                    lo(c.force[1]), hi(c.force[2]), lo(c.force[2]), hi(c.torque[0])};
  frames[1].id = kRftSecondId;
  frames[1].dlc = 8;
  frames[1].data = {lo(c.torque[0]),
                    hi(c.torque[1]),
                    lo(c.torque[1]),
                    hi(c.torque[2]),
                    lo(c.torque[2]),
                    c.overload,
                    0,
                    0};
  return frames;
}

// Pairs the two halves of a sample.
class RftAssembler {
 public:
  // Feeds one frame with ID 0x01 or 0x02. Returns kOk when `sample` now holds a complete sample,
  // kUnavailable when the frame was the first half, kMalformed for anything else (counted).
  Status Feed(const hal::CanFrame& f, RftCounts* sample) {
    if (f.extended || f.remote || f.dlc != 8) {
      ++malformed_;
      return Status::kMalformed;
    }
    if (f.id == kRftFirstId) {
      if (f.data[0] != kRftStart) {
        ++malformed_;
        return Status::kMalformed;
      }
      if (have_first_) {
        ++unpaired_;  // a first half whose second half never came
      }
      first_ = f;
      have_first_ = true;
      return Status::kUnavailable;
    }
    if (f.id != kRftSecondId) {
      ++malformed_;
      return Status::kMalformed;
    }
    if (!have_first_) {
      ++unpaired_;
      return Status::kMalformed;
    }
    have_first_ = false;
    auto word = [](std::uint8_t h, std::uint8_t l) {
      return static_cast<std::int16_t>(static_cast<std::uint16_t>((h << 8) | l));
    };
    const auto& a = first_.data;
    const auto& b = f.data;
    sample->force = {word(a[1], a[2]), word(a[3], a[4]), word(a[5], a[6])};
    sample->torque = {word(a[7], b[0]), word(b[1], b[2]), word(b[3], b[4])};
    sample->overload = b[5];
    return Status::kOk;
  }
  void Reset() { have_first_ = false; }
  std::uint32_t malformed() const { return malformed_; }
  std::uint32_t unpaired() const { return unpaired_; }

 private:
  hal::CanFrame first_{};
  bool have_first_ = false;
  std::uint32_t malformed_ = 0;
  std::uint32_t unpaired_ = 0;
};

}  // namespace exo::drivers
