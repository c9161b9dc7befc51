// SPDX-License-Identifier: MIT
// The scenario parser on arbitrary text: it returns a scenario or throws ScenarioError naming the
// source and a line; any other exception, a crash or a sanitizer report is a finding.
#include <cstring>
#include <string>

#include "exo/scenario/scenario.hpp"
#include "fuzz_frame.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const exo::study::Scenario s = exo::study::ParseScenario(text, "fuzz.toml");
    exo::fuzz::Expect(s.duration_s > 0 && s.q0.allFinite() && s.qd0.allFinite());
  } catch (const exo::study::ScenarioError& error) {
    exo::fuzz::Expect(std::strncmp(error.what(), "fuzz.toml:", 10) == 0);
  }
  return 0;
}
