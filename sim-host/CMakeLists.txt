# SPDX-License-Identifier: MIT
# Host-only programs: the plant simulator, the study and the command-line tools. These may use the
# heap, exceptions and the standard library; nothing in firmware/, drivers/ or hal/include depends
# on them.
find_package(CLI11 REQUIRED)

add_executable(exo-tool
  tools/exo_tool.cpp
  tools/oustaloup_command.cpp
  tools/it2_command.cpp
  tools/model_command.cpp)
target_include_directories(exo-tool PRIVATE tools)
target_link_libraries(exo-tool PRIVATE exo_host_flags exo_control exo_model CLI11::CLI11)

# The truth model: exoskeleton, hand, cuff (header-only templates on the joint count).
add_library(exo_plant INTERFACE)
target_include_directories(exo_plant INTERFACE plant/include)
target_link_libraries(exo_plant INTERFACE exo_model)

find_package(tomlplusplus REQUIRED)

add_library(exo_study STATIC study/scenario.cpp study/closed_loop.cpp study/report.cpp study/tuner.cpp
  study/paper.cpp)
target_include_directories(exo_study PUBLIC study)
find_package(Threads REQUIRED)
target_link_libraries(exo_study PUBLIC exo_host_flags exo_app exo_plant exo_hal_loopback tomlplusplus::tomlplusplus
  Threads::Threads)

add_executable(exo-study study/exo_study.cpp)
target_link_libraries(exo-study PRIVATE exo_study CLI11::CLI11)

add_executable(exo-plant plant/src/exo_plant.cpp)
target_link_libraries(exo-plant PRIVATE exo_study exo_hal_socketcan CLI11::CLI11)

add_executable(exo-canping tools/exo_canping.cpp)
target_link_libraries(exo-canping PRIVATE exo_host_flags exo_hal_socketcan CLI11::CLI11)
