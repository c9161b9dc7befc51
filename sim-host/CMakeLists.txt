# SPDX-License-Identifier: MIT
# Host-only floors, bottom up: plant (the truth model and the plant as CAN peers), scenarios (the
# scenario files and the plant they give), study (closed loop, metrics, tuner, the paper's tables),
# programs (exo-plant, exo-study, exo-tool, exo-canping). These may use the heap, exceptions and
# the standard library; nothing in firmware/, drivers/ or hal/ depends on them.
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# The truth model: exoskeleton, hand, cuff (header-only templates on the joint count), and the
# devices it stands in for, speaking the drivers' codecs.
add_library(exo_plant INTERFACE)
target_include_directories(exo_plant INTERFACE plant/include)
target_link_libraries(exo_plant INTERFACE exo_model exo_drivers exo_hal_loopback)

add_library(exo_scenario STATIC scenarios/src/scenario.cpp)
target_include_directories(exo_scenario PUBLIC scenarios/include)
target_link_libraries(exo_scenario PUBLIC exo_host_flags exo_plant PRIVATE exo_toml_reader)

# The closed loop alone (firmware and plant in one process): what the fault matrix and the
# closed-loop tests need, so the sanitizer build compiles it without the analyses below.
add_library(exo_closed_loop STATIC study/closed_loop.cpp)
target_include_directories(exo_closed_loop PUBLIC study)
target_link_libraries(exo_closed_loop PUBLIC exo_host_flags exo_app exo_app_instances exo_control_instances
  exo_scenario exo_plant exo_hal_loopback Threads::Threads)

# The studies on top of it: metrics and reports, the tuner, the paper's tables, endurance, sweeps,
# comparisons, transparency, the virtual walls and the stability analysis.
add_library(exo_study STATIC study/report.cpp study/tuner.cpp study/paper.cpp study/endurance.cpp
                             study/sweep.cpp study/sweep_merge.cpp study/compare.cpp
                             study/transparency.cpp study/feel.cpp study/walls.cpp
                             study/stability.cpp study/stability_sweep.cpp)
# The stability analysis works on dynamic matrices (a closed loop of up to a few hundred states,
# Eigen's EigenSolver): its two files take the host flavour of Eigen (toolchain/exo_targets.cmake,
# exo_eigen_host) instead of the firmware's EIGEN_NO_MALLOC that the firmware layers pass on.
set_source_files_properties(study/stability.cpp study/stability_sweep.cpp PROPERTIES
  COMPILE_OPTIONS "-UEIGEN_NO_MALLOC;-DEIGEN_RUNTIME_NO_MALLOC")
target_link_libraries(exo_study PUBLIC exo_closed_loop PRIVATE exo_toml_reader nlohmann_json::nlohmann_json)

add_executable(exo-study programs/exo_study.cpp)
target_link_libraries(exo-study PRIVATE exo_study exo_device_file CLI11::CLI11)

add_executable(exo-plant programs/exo_plant.cpp)
target_link_libraries(exo-plant PRIVATE exo_study exo_scenario exo_plant exo_hal_socketcan
  exo_hal_slcan_socket exo_device_file CLI11::CLI11)

add_executable(exo-tool
  programs/exo_tool.cpp
  programs/oustaloup_command.cpp
  programs/it2_command.cpp
  programs/model_command.cpp)
target_link_libraries(exo-tool PRIVATE exo_host_flags exo_control exo_model CLI11::CLI11)

add_executable(exo-canping programs/exo_canping.cpp)
target_link_libraries(exo-canping PRIVATE exo_host_flags exo_hal_socketcan CLI11::CLI11)
