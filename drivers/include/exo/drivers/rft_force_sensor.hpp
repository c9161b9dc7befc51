// SPDX-License-Identifier: MIT
// The cuff force sensor as the firmware sees it: its two frames per sample assembled, counts
// turned into newtons, the overload flag, and how many consecutive samples came bit-identical (a
// live sensor's noise moves its counts; a frozen one repeats them). The codec is rft_sensor.hpp.
// The repeat count saturates at its type's limit: a sensor frozen for longer than the count can
// hold stays frozen instead of wrapping to a small or negative count that passes the supervisor.
// `Counter` is the firmware's int; a test instantiates a narrow one to reach the limit quickly.
#pragma once

#include <array>
#include <cstdint>
#include <limits>

#include "exo/drivers/rft_sensor.hpp"
#include "exo/hal/can.hpp"
#include "exo/status.hpp"

namespace exo::drivers {

template <typename Counter>
class BasicRftForceSensor {
 public:
  static bool IsDataFrame(const hal::CanFrame& f) {
    return f.id == kRftFirstId || f.id == kRftSecondId;
  }
  static hal::CanFrame SetBiasFrame() { return EncodeRftCommand(kRftSetBias); }
  static hal::CanFrame StartFrame() { return EncodeRftCommand(kRftStart); }

  // One data frame: kOk when it completed a sample (fresh() is then true until ClearFresh()),
  // kUnavailable for a first half, kMalformed for anything else.
  Status Feed(const hal::CanFrame& f) {
    RftCounts counts;
    const Status status = assembler_.Feed(f, &counts);
    if (status != Status::kOk) {
      return status;
    }
    const bool same = counts.force == counts_.force && counts.torque == counts_.torque;
    if (!same) {
      repeats_ = 0;
    } else if (repeats_ < std::numeric_limits<Counter>::max()) {
      ++repeats_;
    }
    counts_ = counts;
    fresh_ = true;
    return Status::kOk;
  }
  void ClearFresh() { fresh_ = false; }

  bool fresh() const { return fresh_; }
  bool overload() const { return counts_.overload != 0; }
  int repeats() const { return repeats_; }  // consecutive samples identical to the one before
  // Force of the latest sample along axis 0..2 of the sensor frame [N], computed in the caller's
  // scalar so that every build rounds it once.
  template <typename Scalar>
  Scalar ForceN(int axis) const {
    return static_cast<Scalar>(counts_.force[axis]) / Scalar(kRftForceCountsPerNewton);
  }

 private:
  RftAssembler assembler_;
  RftCounts counts_{};
  Counter repeats_ = 0;
  bool fresh_ = false;
};

using RftForceSensor = BasicRftForceSensor<int>;

}  // namespace exo::drivers
