# SPDX-License-Identifier: MIT
# CAN frame codecs: pure encode/decode, shared by the firmware and the plant simulator.
add_library(exo_drivers INTERFACE)
target_include_directories(exo_drivers INTERFACE include)
target_link_libraries(exo_drivers INTERFACE exo_hal)

add_library(exo_drivers_instances STATIC src/instances.cpp)
target_link_libraries(exo_drivers_instances PRIVATE exo_drivers exo_hal_loopback exo_fw_flags)
