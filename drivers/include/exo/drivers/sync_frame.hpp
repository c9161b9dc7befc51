// SPDX-License-Identifier: MIT
// SYNC, the CANopen convention: standard ID 0x080, one data byte = tick counter mod 256.
#pragma once

#include <cstdint>

#include "exo/hal/can.hpp"
#include "exo/status.hpp"

namespace exo::drivers {

inline constexpr std::uint32_t kSyncId = 0x080;

inline hal::CanFrame EncodeSync(std::uint8_t counter) {
  hal::CanFrame f;
  f.id = kSyncId;
  f.dlc = 1;
  f.data[0] = counter;
  return f;
}

inline Status DecodeSync(const hal::CanFrame& f, std::uint8_t* counter) {
  if (f.id != kSyncId || f.dlc != 1 || f.extended || f.remote) {
    return Status::kMalformed;
  }
  *counter = f.data[0];
  return Status::kOk;
}

}  // namespace exo::drivers
