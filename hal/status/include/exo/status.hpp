// SPDX-License-Identifier: MIT
// Status codes shared by every layer (kernels, drivers, HAL). No exceptions anywhere in the
// firmware: a function that can fail returns one of these, and [[nodiscard]] makes ignoring it a
// compile error under -Werror.
#pragma once

#include <cstdint>

namespace exo {

enum class [[nodiscard]] Status : std::uint8_t{
    kOk = 0,
    kInvalidArgument,     // a parameter is outside its documented domain
    kOutOfRange,          // a value is valid in type but outside what the device/kernel accepts
    kCapacityExceeded,    // more elements than the compile-time capacity
    kNotFinite,           // NaN or infinity where a finite number is required
    kTimeout,             // a deadline passed
    kUnavailable,         // the peer or resource does not answer
    kMalformed,           // a frame or record failed to decode
    kFailedPrecondition,  // called in a state that does not allow it
    kBusOff,              // the CAN controller left the bus
};

constexpr const char* StatusName(Status status) {
  switch (status) {
    case Status::kOk:
      return "ok";
    case Status::kInvalidArgument:
      return "invalid argument";
    case Status::kOutOfRange:
      return "out of range";
    case Status::kCapacityExceeded:
      return "capacity exceeded";
    case Status::kNotFinite:
      return "not finite";
    case Status::kTimeout:
      return "timeout";
    case Status::kUnavailable:
      return "unavailable";
    case Status::kMalformed:
      return "malformed";
    case Status::kFailedPrecondition:
      return "failed precondition";
    case Status::kBusOff:
      return "bus off";
  }
  return "unknown";
}

}  // namespace exo
