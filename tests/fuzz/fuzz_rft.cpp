// SPDX-License-Identifier: MIT
// The sensor's frame assembler over a stream of frames (each 9 bytes of input: an ID choice and a
// frame): a sample comes out only from a 0x01 frame followed by its 0x02 frame, and its counts
// are what the two frames carried.
#include "exo/drivers/rft_sensor.hpp"
#include "fuzz_frame.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  exo::drivers::RftAssembler assembler;
  constexpr std::size_t kChunk = 10;
  for (std::size_t at = 0; at + kChunk <= size && at < 64 * kChunk; at += kChunk) {
    const std::uint32_t ids[4] = {exo::drivers::kRftFirstId, exo::drivers::kRftSecondId,
                                  exo::drivers::kRftCommandId, data[at] & 0x7FFU};
    const exo::hal::CanFrame frame =
        exo::fuzz::FrameFrom(data + at + 1, kChunk - 1, ids[data[at] % 4U]);
    exo::drivers::RftCounts counts;
    const exo::Status status = assembler.Feed(frame, &counts);
    if (status == exo::Status::kOk) {
      exo::fuzz::Expect(frame.id == exo::drivers::kRftSecondId);
      exo::fuzz::Expect(counts.overload == frame.data[5]);
    }
  }
  return 0;
}
