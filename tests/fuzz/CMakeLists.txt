# SPDX-License-Identifier: MIT
# libFuzzer targets (clang, ASan + UBSan): preset host-fuzz. ctest runs each for EXO_FUZZ_SECONDS
# on its corpus (tests/fuzz/corpus/NAME, seeds; new inputs go to the build tree) and fails on any
# crash; `scripts/fuzz SECONDS` is the longer run.
set(EXO_FUZZ_SECONDS 15 CACHE STRING "Seconds per fuzz target under ctest")
find_package(tomlplusplus REQUIRED)
add_custom_target(fuzzers)

function(exo_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE exo_host_flags ${ARG_LIBRARIES})
  add_dependencies(fuzzers ${name})
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  file(MAKE_DIRECTORY ${work})
  add_test(NAME fuzz-${name}
    COMMAND ${name} -max_total_time=${EXO_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
            ${work} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(fuzz-${name} PROPERTIES LABELS fuzz TIMEOUT 600)
endfunction()

exo_add_fuzzer(fuzz_mit_reply SOURCES fuzz_mit_reply.cpp LIBRARIES exo_drivers)
exo_add_fuzzer(fuzz_mit_command SOURCES fuzz_mit_command.cpp LIBRARIES exo_drivers)
exo_add_fuzzer(fuzz_rft SOURCES fuzz_rft.cpp LIBRARIES exo_drivers)
exo_add_fuzzer(fuzz_sync SOURCES fuzz_sync.cpp LIBRARIES exo_drivers)
exo_add_fuzzer(fuzz_slcan SOURCES fuzz_slcan.cpp LIBRARIES exo_hal_slcan)
# The parser's source is compiled into the fuzzer so that it is instrumented with it.
get_target_property(exo_scenario_sources exo_scenario SOURCES)
get_target_property(exo_scenario_dir exo_scenario SOURCE_DIR)
list(TRANSFORM exo_scenario_sources PREPEND ${exo_scenario_dir}/)
exo_add_fuzzer(fuzz_scenario SOURCES fuzz_scenario.cpp ${exo_scenario_sources}
  LIBRARIES exo_plant exo_toml_reader)
get_target_property(exo_scenario_includes exo_scenario INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(fuzz_scenario PRIVATE ${exo_scenario_includes})
# The device description's parser, likewise compiled in.
get_target_property(exo_device_sources exo_device_file SOURCES)
get_target_property(exo_device_dir exo_device_file SOURCE_DIR)
list(TRANSFORM exo_device_sources PREPEND ${exo_device_dir}/)
exo_add_fuzzer(fuzz_device SOURCES fuzz_device.cpp ${exo_device_sources}
  LIBRARIES exo_app exo_toml_reader)
