# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.25)
project(exo-zf VERSION 0.1.0 DESCRIPTION "Zero-force control firmware for a 5-DOF upper-limb exoskeleton"
  LANGUAGES C CXX)

include(toolchain/exo_board.cmake)
include(toolchain/exo_targets.cmake)
include(CTest)

add_subdirectory(hal)
add_subdirectory(drivers)
add_subdirectory(firmware)
if(NOT EXO_TARGET_IS_MCU)
  add_subdirectory(sim-host)
endif()
add_subdirectory(tests)
