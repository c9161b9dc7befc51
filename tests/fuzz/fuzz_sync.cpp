// SPDX-License-Identifier: MIT
// The SYNC decoder: only ID 0x080 with its counter byte decodes, and to that byte.
#include "exo/drivers/sync_frame.hpp"
#include "fuzz_frame.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::uint32_t id =
      size > 9 ? (data[9] & 1U ? exo::drivers::kSyncId : data[9] & 0x7FFU) : exo::drivers::kSyncId;
  const exo::hal::CanFrame frame = exo::fuzz::FrameFrom(data, size, id);
  std::uint8_t counter = 0;
  if (exo::drivers::DecodeSync(frame, &counter) == exo::Status::kOk) {
    exo::fuzz::Expect(frame.id == exo::drivers::kSyncId && frame.dlc >= 1 &&
                      counter == frame.data[0]);
  }
  return 0;
}
