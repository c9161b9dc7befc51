// SPDX-License-Identifier: MIT
// The plant's (an actuator's) decoder of MIT-mode commands: a special frame is recognised as
// such, anything else with DLC 8 decodes to finite values inside the ranges, the rest is refused.
#include <cmath>

#include "exo/drivers/mit_motor.hpp"
#include "fuzz_frame.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::uint32_t id = size > 9 ? data[9] & 0x7FU : 1U;
  const exo::hal::CanFrame frame = exo::fuzz::FrameFrom(data, size, id);
  exo::drivers::MitSpecial special{};
  if (exo::drivers::IsMitSpecial(frame, &special)) {
    return 0;
  }
  const exo::drivers::MitRanges& ranges = exo::drivers::kAk80_9;
  exo::drivers::MitCommand c;
  if (exo::drivers::DecodeMitCommand(frame, ranges, &c) == exo::Status::kOk) {
    exo::fuzz::Expect(std::isfinite(c.position_rad) &&
                      std::fabs(c.position_rad) <= ranges.position_rad);
    exo::fuzz::Expect(std::isfinite(c.velocity_rad_s) &&
                      std::fabs(c.velocity_rad_s) <= ranges.velocity_rad_s);
    exo::fuzz::Expect(std::isfinite(c.torque_nm) && std::fabs(c.torque_nm) <= ranges.torque_nm);
    exo::fuzz::Expect(std::isfinite(c.kp) && c.kp >= 0.0F && c.kd >= 0.0F && std::isfinite(c.kd));
  }
  return 0;
}
