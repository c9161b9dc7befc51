// SPDX-License-Identifier: MIT
// Fuzz input -> CAN frame: byte 0 picks the DLC (0-8, as a receiver may see any), byte 1 the
// low bits of the ID where the target lets it vary, the rest is the payload. Deliberately lax:
// the decoders must refuse what is not theirs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "exo/hal/can.hpp"

namespace exo::fuzz {

inline hal::CanFrame FrameFrom(const std::uint8_t* data, std::size_t size, std::uint32_t id) {
  hal::CanFrame f;
  f.id = id;
  f.dlc = size > 0 ? static_cast<std::uint8_t>(data[0] % 9U) : 0;
  const std::size_t payload = size > 1 ? size - 1 : 0;
  std::memcpy(f.data.data(), data + 1, payload < 8 ? payload : 8);
  return f;
}

// A failed expectation is a crash for libFuzzer.
inline void Expect(bool condition) {
  if (!condition) __builtin_trap();
}

}  // namespace exo::fuzz
