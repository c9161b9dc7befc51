// SPDX-License-Identifier: MIT
// The firmware's decoder of MIT-mode replies (ID 0x000, DLC 6-8): any frame is refused or decoded
// to finite values inside the motor's ranges.
#include <cmath>

#include "exo/drivers/mit_motor.hpp"
#include "fuzz_frame.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const exo::hal::CanFrame frame = exo::fuzz::FrameFrom(data, size, exo::drivers::kMitReplyId);
  for (const exo::drivers::MitRanges& ranges : {exo::drivers::kAk80_9, exo::drivers::kAk60_6}) {
    exo::drivers::MitReply reply;
    if (exo::drivers::DecodeMitReply(frame, ranges, &reply) == exo::Status::kOk) {
      exo::fuzz::Expect(frame.dlc >= 6);
      exo::fuzz::Expect(std::isfinite(reply.position_rad) &&
                        std::fabs(reply.position_rad) <= ranges.position_rad);
      exo::fuzz::Expect(std::isfinite(reply.velocity_rad_s) &&
                        std::fabs(reply.velocity_rad_s) <= ranges.velocity_rad_s);
      exo::fuzz::Expect(std::isfinite(reply.torque_nm) &&
                        std::fabs(reply.torque_nm) <= ranges.torque_nm);
    }
  }
  return 0;
}
