// SPDX-License-Identifier: MIT
// The device description's parser on arbitrary text: it returns a description that Validate()
// accepts, or throws DeviceFileError naming the source and a line; any other exception, a crash or
// a sanitizer report is a finding.
#include <cstring>
#include <string>

#include "exo/boards/device_file.hpp"
#include "fuzz_frame.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const exo::app::DeviceDescription d = exo::boards::ParseDevice(text, "fuzz.toml");
    exo::fuzz::Expect(d.Validate() == exo::Status::kOk);
  } catch (const exo::boards::DeviceFileError& error) {
    exo::fuzz::Expect(std::strncmp(error.what(), "fuzz.toml:", 10) == 0);
  }
  return 0;
}
