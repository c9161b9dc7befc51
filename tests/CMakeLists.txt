# SPDX-License-Identifier: MIT
# Tests. Labels: unit (host kernel tests), target (images in QEMU), hil (two processes over vcan),
# fuzz (libFuzzer, bounded time), bench (benchmarks; never pass/fail on a timing).

if(EXO_TARGET_IS_MCU)
  add_subdirectory(target)
  return()
endif()
option(EXO_FUZZ "Build the libFuzzer targets only (preset host-fuzz)" OFF)
if(EXO_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()

find_package(Catch2 2.13 REQUIRED)
include(Catch)

# An object library: its __wrap_malloc is linked into every test whatever the order of the static
# libraries after it (a library that calls malloc, such as exo_study's dynamic Eigen, comes later).
add_library(exo_test_support OBJECT support/alloc_counter.cpp)
target_include_directories(exo_test_support PUBLIC support)
target_link_libraries(exo_test_support PUBLIC exo_host_flags)
# Count every malloc-family call of the test executable's objects (support/alloc_counter.cpp).
target_link_options(exo_test_support INTERFACE
  LINKER:--wrap=malloc LINKER:--wrap=calloc LINKER:--wrap=realloc)

# Catch2's single header, precompiled once and reused by every unit test: parsing it took about
# 0.8 s of CPU in each of the hundred test files of each host build (docs/performance.md, "The test
# run"). The PCH is forced in first (-include): a test's own first include no longer shows that
# header compiles alone (firmware headers are compiled alone by every board's build). A test with
# flags the PCH depends on (another -O, NDEBUG, CATCH_CONFIG_*) fails to build: CMake adds
# -Winvalid-pch and the warnings are errors.
add_library(exo_test_pch OBJECT support/catch_pch.cpp)
target_link_libraries(exo_test_pch PRIVATE Catch2::Catch2 exo_host_flags)
target_precompile_headers(exo_test_pch PRIVATE <catch2/catch.hpp>)

# exo_add_unit_test(NAME SOURCES ... [LIBRARIES ...] [LABELS ...]): a Catch2 executable whose
# test cases ctest discovers one by one; label unit plus the given labels.
# Every unit test executable: the sanitizer build builds this target alone (CMakePresets.json).
add_custom_target(exo_unit_tests)
function(exo_add_unit_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  add_dependencies(exo_unit_tests ${name})
  target_link_libraries(${name} PRIVATE Catch2::Catch2WithMain exo_test_support ${ARG_LIBRARIES})
  target_precompile_headers(${name} REUSE_FROM exo_test_pch)
  # Test cases tagged [long] (seconds to minutes of closed loop or integration) run in host-debug
  # only: under the sanitizers they take 10 s to 6 minutes each, and the code they run is covered
  # there by the shorter cases (CI's time budget, docs/performance.md).
  if(EXO_SANITIZE)
    set(spec TEST_SPEC "~[.]~[long]")
  else()
    set(spec)
  endif()
  catch_discover_tests(${name} TEST_PREFIX "${name}: " ${spec} PROPERTIES LABELS "unit;${ARG_LABELS}")
endfunction()

exo_add_unit_test(smoke_test SOURCES unit/smoke_test.cpp LIBRARIES exo_eigen)

add_library(exo_reference_data STATIC support/reference_data.cpp)
target_include_directories(exo_reference_data PUBLIC support)
target_compile_definitions(exo_reference_data PRIVATE EXO_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
target_link_libraries(exo_reference_data PUBLIC exo_host_flags)

exo_add_unit_test(oustaloup_test SOURCES unit/control/oustaloup_test.cpp
  LIBRARIES exo_control exo_reference_data)

# exo_add_bench(NAME SOURCES ... [LIBRARIES ...]): a host benchmark that prints "bench:" lines.
# Built where timings mean something (host-release); the debug and sanitizer presets skip them.
option(EXO_BUILD_BENCHMARKS "Build the host benchmarks" ON)
function(exo_add_bench name)
  if(NOT EXO_BUILD_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE bench unit/control unit/model)
  target_link_libraries(${name} PRIVATE exo_host_flags ${ARG_LIBRARIES})
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS bench TIMEOUT 600)
endfunction()

exo_add_bench(bench_oustaloup SOURCES bench/bench_oustaloup.cpp LIBRARIES exo_control)
add_subdirectory(cli)
exo_add_unit_test(it2_test SOURCES unit/control/it2_test.cpp LIBRARIES exo_control exo_reference_data)
exo_add_bench(bench_it2 SOURCES bench/bench_it2.cpp LIBRARIES exo_control)
exo_add_unit_test(scalar_test SOURCES unit/core/scalar_test.cpp LIBRARIES exo_core)
exo_add_unit_test(fixed_test SOURCES unit/core/fixed_test.cpp LIBRARIES exo_core exo_eigen)
exo_add_unit_test(oustaloup_fixed_test SOURCES unit/control/oustaloup_fixed_test.cpp LIBRARIES exo_control)
exo_add_unit_test(oustaloup_parallel_test SOURCES unit/control/oustaloup_parallel_test.cpp
  LIBRARIES exo_control exo_reference_data)

find_library(EXO_KDL_LIBRARY orocos-kdl REQUIRED)
exo_add_unit_test(model_test SOURCES unit/model/model_test.cpp LIBRARIES exo_model ${EXO_KDL_LIBRARY})
target_include_directories(model_test PRIVATE unit/model)
exo_add_unit_test(chain_structure_test SOURCES unit/model/chain_structure_test.cpp
  LIBRARIES exo_model exo_core ${EXO_KDL_LIBRARY})
target_include_directories(chain_structure_test PRIVATE unit/model)
exo_add_unit_test(force_weighting_test SOURCES unit/model/force_weighting_test.cpp LIBRARIES exo_model exo_core)
exo_add_bench(bench_model SOURCES bench/bench_model.cpp LIBRARIES exo_model ${EXO_KDL_LIBRARY})
exo_add_unit_test(port_tank_test SOURCES unit/control/port_tank_test.cpp LIBRARIES exo_control)
exo_add_unit_test(measurement_filters_test SOURCES unit/control/measurement_filters_test.cpp
  LIBRARIES exo_control)
exo_add_unit_test(oscillation_monitor_test SOURCES unit/control/oscillation_monitor_test.cpp
  LIBRARIES exo_control)
exo_add_unit_test(reaching_law_test SOURCES unit/control/reaching_law_test.cpp
  LIBRARIES exo_control)
exo_add_unit_test(controllers_test SOURCES unit/control/controllers_test.cpp
  LIBRARIES exo_control exo_control_instances exo_plant)
exo_add_bench(bench_controllers SOURCES bench/bench_controllers.cpp LIBRARIES exo_control)
exo_add_unit_test(codecs_test SOURCES unit/drivers/codecs_test.cpp LIBRARIES exo_drivers)
exo_add_unit_test(can_conformance_test SOURCES unit/hal/can_conformance_test.cpp
  LIBRARIES exo_hal_loopback exo_hal_testing)
# SocketCAN's stamps on the loop clock's timeline: no socket needed.
exo_add_unit_test(socketcan_stamp_test SOURCES unit/hal/socketcan_stamp_test.cpp
  LIBRARIES exo_hal_socketcan)
# The same suite on SocketCAN: needs vcan, so the hil suite runs it (scripts/hil).
add_executable(can_conformance_socketcan unit/hal/can_conformance_socketcan.cpp)
target_link_libraries(can_conformance_socketcan PRIVATE Catch2::Catch2WithMain exo_hal_socketcan exo_hal_testing
  exo_host_flags)
exo_add_unit_test(plant_test SOURCES unit/plant/plant_test.cpp LIBRARIES exo_plant)
exo_add_unit_test(scenario_test SOURCES unit/study/scenario_test.cpp LIBRARIES exo_closed_loop)
exo_add_unit_test(closed_loop_fixed_test SOURCES unit/study/closed_loop_fixed_test.cpp LIBRARIES exo_closed_loop)
target_compile_definitions(closed_loop_fixed_test PRIVATE EXO_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim-host/scenarios")
exo_add_unit_test(wearable_afitsmc_test SOURCES unit/study/wearable_afitsmc_test.cpp LIBRARIES exo_closed_loop)
target_compile_definitions(wearable_afitsmc_test PRIVATE EXO_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim-host/scenarios")
exo_add_unit_test(port_layer_test SOURCES unit/study/port_layer_test.cpp LIBRARIES exo_closed_loop)
target_compile_definitions(port_layer_test PRIVATE EXO_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim-host/scenarios")
exo_add_unit_test(device_limits_test SOURCES unit/study/device_limits_test.cpp LIBRARIES exo_closed_loop)
target_compile_definitions(device_limits_test PRIVATE EXO_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim-host/scenarios")
target_compile_definitions(scenario_test PRIVATE EXO_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim-host/scenarios")

# Host-in-the-loop: exo-fw and exo-plant over vcan, on the runner scripts/vcan-run chooses
# (native vcan, a KVM or TCG virtual machine, user-mode Linux; docs/protocol.md). One guest (or the
# host's vcan0/vcan1) at a time: the lock. A lockstep pair keeps one core busy (the two processes
# take turns), so the other core runs the unit tests meanwhile; the high cost starts these first.
# lockstep-tcg keeps the second core busy on purpose and takes both.
add_test(NAME vcan-run COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vcan/vcan_run_test)
set_tests_properties(vcan-run PROPERTIES LABELS hil TIMEOUT 600 RESOURCE_LOCK vcan COST 1000
  PASS_REGULAR_EXPRESSION "vcan-run-test: 10 passed, 0 failed")
add_test(NAME lockstep-tcg COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vcan/lockstep_tcg_test ${CMAKE_BINARY_DIR})
set_tests_properties(lockstep-tcg PROPERTIES LABELS hil TIMEOUT 900 RESOURCE_LOCK vcan PROCESSORS 2
  COST 3000 PASS_REGULAR_EXPRESSION "lockstep-tcg: 4 passed, 0 failed")
add_test(NAME fault-vcan COMMAND ${PROJECT_SOURCE_DIR}/scripts/fault-vcan ${CMAKE_BINARY_DIR})
set_tests_properties(fault-vcan PROPERTIES LABELS "fault;hil" TIMEOUT 600 RESOURCE_LOCK vcan COST 2000
  PASS_REGULAR_EXPRESSION "fault-vcan: 7 passed, 0 failed")
add_test(NAME hil-vcan COMMAND ${PROJECT_SOURCE_DIR}/scripts/hil ${CMAKE_BINARY_DIR})
set_tests_properties(hil-vcan PROPERTIES LABELS hil TIMEOUT 1500 RESOURCE_LOCK vcan COST 4000
  ENVIRONMENT "EXO_HIL_DURATION=3;EXO_HIL_REALTIME_S=3"
  PASS_REGULAR_EXPRESSION "hil: 6 passed, 0 failed")
# Population sweeps (docs/results.md): the engines (one process, GNU parallel, a Slurm array on a
# one-node cluster of scripts/slurm-up) give the same bytes; a killed shard is found and resumed;
# the law's options reach every shard, and a resume over another law's shards is refused.
add_test(NAME sweep-engines COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep/sweep_engines_test ${CMAKE_BINARY_DIR})
# Two shards on two cores.
set_tests_properties(sweep-engines PROPERTIES LABELS sweep TIMEOUT 600 COST 500 PROCESSORS 2
  PASS_REGULAR_EXPRESSION "sweep: 25 passed, 0 failed")
exo_add_unit_test(dbc_test SOURCES unit/drivers/dbc_test.cpp LIBRARIES exo_drivers)
target_compile_definitions(dbc_test PRIVATE EXO_DBC_DIR="${PROJECT_SOURCE_DIR}/drivers/dbc")

exo_add_unit_test(slcan_test SOURCES unit/hal/slcan_test.cpp LIBRARIES exo_hal_slcan)
exo_add_unit_test(slcan_socket_bus_test SOURCES unit/hal/slcan_socket_bus_test.cpp
  LIBRARIES exo_hal_slcan_socket)
exo_add_unit_test(slcan_controller_test SOURCES unit/hal/slcan_controller_test.cpp
  LIBRARIES exo_hal_slcan exo_hal_mcu exo_hal_testing)
exo_add_unit_test(bxcan_model_test SOURCES unit/hal/bxcan_model_test.cpp LIBRARIES exo_hal_testing)
exo_add_unit_test(bxcan_controller_test SOURCES unit/hal/bxcan_controller_test.cpp
  LIBRARIES exo_hal_testing)
exo_add_unit_test(mcu_bus_test SOURCES unit/app/mcu_bus_test.cpp
  LIBRARIES exo_app exo_hal_testing exo_model)
exo_add_unit_test(bxcan_bus_test SOURCES unit/app/bxcan_bus_test.cpp
  LIBRARIES exo_app exo_hal_testing exo_model)
exo_add_unit_test(stm32_clock_test SOURCES unit/boards/stm32_clock_test.cpp)
target_include_directories(stm32_clock_test PRIVATE
  ${PROJECT_SOURCE_DIR}/firmware/boards/stm32f405/include)
exo_add_unit_test(supervisor_test SOURCES unit/app/supervisor_test.cpp LIBRARIES exo_app)
exo_add_unit_test(bus_schedule_test SOURCES unit/app/bus_schedule_test.cpp LIBRARIES exo_closed_loop)
exo_add_unit_test(device_file_test SOURCES unit/app/device_file_test.cpp LIBRARIES exo_device_file)
target_compile_definitions(device_file_test PRIVATE
  EXO_DEVICE_FILE="${PROJECT_SOURCE_DIR}/firmware/boards/host/device.toml")

# The fault matrix (docs/safety.md): in process here; the cases that need the kernel (a bus taken
# down, the plant killed) run over vcan in scripts/fault-vcan.
exo_add_unit_test(fault_matrix_test SOURCES unit/app/fault_matrix_test.cpp LIBRARIES exo_closed_loop LABELS fault)
target_compile_definitions(fault_matrix_test PRIVATE EXO_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim-host/scenarios")

# The floors of the house (docs/architecture.md): no include runs upward, and the check itself can
# fail (on a tree with an upward include).
add_test(NAME layering COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-layering ${PROJECT_SOURCE_DIR})
add_test(NAME layering-check-fails-on-upward-include
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layering/layering_check_test ${PROJECT_SOURCE_DIR}/scripts/check-layering)
set_tests_properties(layering layering-check-fails-on-upward-include PROPERTIES LABELS unit)

# The host's analyses (stability, transparency, the walls, sweeps, comparisons): dynamic Eigen,
# and nothing of them runs on the device. The sanitizer build leaves them out and so does not compile
# exo_study (CI's time budget, docs/performance.md); host-debug runs them with the standard
# library's and Eigen's own checks (_GLIBCXX_ASSERTIONS, eigen_assert).
if(NOT EXO_SANITIZE)
  exo_add_unit_test(transparency_test SOURCES unit/study/transparency_test.cpp LIBRARIES exo_study)
  target_compile_definitions(transparency_test PRIVATE EXO_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim-host/scenarios")
  exo_add_unit_test(sweep_test SOURCES unit/study/sweep_test.cpp LIBRARIES exo_study)
  target_compile_definitions(sweep_test PRIVATE EXO_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim-host/scenarios"
    EXO_SWEEP_DIR="${PROJECT_SOURCE_DIR}/sim-host/sweeps")
  exo_add_unit_test(population_tail_test SOURCES unit/study/population_tail_test.cpp LIBRARIES exo_study)
  target_compile_definitions(population_tail_test PRIVATE EXO_SWEEP_DIR="${PROJECT_SOURCE_DIR}/sim-host/sweeps")
  exo_add_unit_test(stability_test SOURCES unit/study/stability_test.cpp LIBRARIES exo_study)
  target_compile_definitions(stability_test PRIVATE EXO_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim-host/scenarios")
  # Dynamic matrices, as the analysis itself (sim-host/CMakeLists.txt).
  set_source_files_properties(unit/study/stability_test.cpp PROPERTIES
    COMPILE_OPTIONS "-UEIGEN_NO_MALLOC;-DEIGEN_RUNTIME_NO_MALLOC")
  exo_add_unit_test(compare_test SOURCES unit/study/compare_test.cpp LIBRARIES exo_study)
  exo_add_unit_test(walls_test SOURCES unit/study/walls_test.cpp LIBRARIES exo_study)
  target_compile_definitions(walls_test PRIVATE EXO_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim-host/scenarios")
  # feel_test reads apparent_mass.json back (exo_study links the parser privately).
  find_package(nlohmann_json 3 REQUIRED)
  exo_add_unit_test(feel_test SOURCES unit/study/feel_test.cpp LIBRARIES exo_study nlohmann_json::nlohmann_json)
  target_compile_definitions(feel_test PRIVATE EXO_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim-host/scenarios")
endif()
