// SPDX-License-Identifier: MIT
// The device description as a TOML file, for the host programs (exo-fw, exo-plant, exo-study
// --device FILE; docs/safety.md has the format). Strict like the scenario parser: an unknown key,
// a missing joint or a range out of order is an error naming the file and line. What the file
// leaves out keeps the compiled-in default (app/device.hpp), and the result is Validate()d.
#pragma once

#include <stdexcept>
#include <string>

#include "exo/app/device.hpp"

namespace exo::boards {

class DeviceFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

app::DeviceDescription ParseDevice(const std::string& text, const std::string& source);
app::DeviceDescription LoadDevice(const std::string& path);

}  // namespace exo::boards
