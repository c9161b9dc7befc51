// SPDX-License-Identifier: MIT
// A scratch folder per test case under the system's temporary folder, removed at its end: tests
// write there, never in the source tree.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace exo::testing {

struct Scratch {
  std::filesystem::path dir;
  // `prefix` names the folder after the test that made it, e.g. "exo-sweep-test-".
  explicit Scratch(const std::string& prefix) {
    dir = std::filesystem::temp_directory_path() /
          (prefix + std::to_string(reinterpret_cast<std::uintptr_t>(this)));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  ~Scratch() { std::filesystem::remove_all(dir); }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
  // Writes `text` to dir/name; returns the path.
  std::string Write(const std::string& name, const std::string& text) const {
    const std::filesystem::path path = dir / name;
    std::ofstream(path) << text;
    return path.string();
  }
};

}  // namespace exo::testing
