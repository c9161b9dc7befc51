# SPDX-License-Identifier: MIT
# Target images cannot read files, so the reference samples they check are turned into a header
# at configure time, from the same raw file the host tests parse (tests/data/reference).

# Discrete step samples of D^-0.5 and D^-0.8 (oustaloup_tables.out): kStepSamples[order][i].
function(exo_generate_oustaloup_reference output)
  set(source ${PROJECT_SOURCE_DIR}/tests/data/reference/oustaloup_tables.out)
  file(READ ${source} content)
  string(REGEX MATCHALL "y\\[[0-9]+\\]=[0-9.]+" samples "${content}")
  list(LENGTH samples count)
  if(NOT count EQUAL 14)
    message(FATAL_ERROR "expected 14 step samples in ${source}, found ${count}")
  endif()
  set(rows "")
  foreach(sample IN LISTS samples)
    string(REGEX REPLACE "y\\[([0-9]+)\\]=([0-9.]+)" "    {\\1, \\2}," row "${sample}")
    string(APPEND rows "${row}\n")
  endforeach()
  file(CONFIGURE OUTPUT ${output} CONTENT
"// Generated from tests/data/reference/oustaloup_tables.out by reference_header.cmake.
#pragma once
namespace exo::test {
struct StepSample { int n; double y; };
// Unit step from n = 1 into D^-0.5 (first 7) and D^-0.8 (last 7); M = 21, band [1e-3, 1e3] rad/s,
// Tustin per section at Ts = 1 ms.
inline constexpr StepSample kOustaloupStepSamples[14] = {
${rows}};
}  // namespace exo::test
")
endfunction()
