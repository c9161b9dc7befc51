// SPDX-License-Identifier: MIT
// The codecs compiled under the firmware flags (no exceptions, no RTTI, no heap) on every preset.
#include "exo/drivers/mit_motor.hpp"
#include "exo/drivers/rft_sensor.hpp"
#include "exo/drivers/sync_frame.hpp"

namespace exo::drivers {

Status CompileAllCodecs(hal::CanFrame* frame);

// Referenced so that every inline codec is compiled here.
Status CompileAllCodecs(hal::CanFrame* frame) {
  MitReply reply;
  MitCommand command;
  RftCounts counts;
  RftAssembler assembler;
  std::uint8_t byte = 0;
  *frame = EncodeMitCommand(1, command, kAk80_9);
  (void)DecodeMitCommand(*frame, kAk80_9, &command);
  *frame = EncodeMitReply(reply, kAk80_9);
  (void)DecodeMitReply(*frame, kAk80_9, &reply);
  const auto halves = EncodeRftSample(counts);
  (void)assembler.Feed(halves[0], &counts);
  (void)DecodeRftCommand(EncodeRftCommand(kRftStart), &byte);
  *frame = EncodeSync(byte);
  return DecodeSync(*frame, &byte);
}

}  // namespace exo::drivers
