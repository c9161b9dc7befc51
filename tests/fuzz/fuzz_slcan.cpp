// SPDX-License-Identifier: MIT
// The SLCAN line decoder on any byte stream: it never reads out of bounds, every frame it returns
// is valid and re-encodes to a line that decodes to the same frame, and every line it refuses is
// counted.
#include "exo/hal/slcan_codec.hpp"
#include "fuzz_frame.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  exo::hal::SlcanDecoder decoder;
  std::uint32_t refused = 0;
  for (std::size_t i = 0; i < size; ++i) {
    exo::hal::CanFrame frame;
    const exo::Status status = decoder.Feed(static_cast<char>(data[i]), &frame);
    if (status == exo::Status::kMalformed) ++refused;
    if (status != exo::Status::kOk) continue;
    exo::fuzz::Expect(frame.dlc <= 8);
    char line[exo::hal::kSlcanMaxLine];
    const int n = exo::hal::EncodeSlcan(frame, line, sizeof line);
    exo::fuzz::Expect(n > 0);
    exo::hal::SlcanDecoder again;
    exo::hal::CanFrame copy;
    exo::Status last = exo::Status::kUnavailable;
    for (int k = 0; k < n; ++k) last = again.Feed(line[k], &copy);
    exo::fuzz::Expect(last == exo::Status::kOk && copy.id == frame.id && copy.dlc == frame.dlc &&
                      copy.extended == frame.extended && copy.remote == frame.remote &&
                      copy.data == frame.data);
  }
  exo::fuzz::Expect(decoder.malformed() == refused);
  return 0;
}
