# SPDX-License-Identifier: MIT
# The bottom floor. status: the status codes every layer returns (exo/status.hpp). include/: the
# CAN bus and clock interfaces. backends/: their implementations. testing/: the test doubles that
# ship with the HAL (the CAN conformance suite and a simulated CAN peripheral), linked by the host
# tests and the target images alike.
add_library(exo_status INTERFACE)
target_include_directories(exo_status INTERFACE status/include)
target_link_libraries(exo_status INTERFACE exo_cxx)

add_library(exo_hal INTERFACE)
target_include_directories(exo_hal INTERFACE include)
target_link_libraries(exo_hal INTERFACE exo_cxx exo_status)

add_library(exo_hal_loopback INTERFACE)
target_include_directories(exo_hal_loopback INTERFACE backends/loopback/include)
target_link_libraries(exo_hal_loopback INTERFACE exo_hal)

# The MCU backend: the contract over a chip's peripheral driver (CanController).
add_library(exo_hal_mcu INTERFACE)
target_include_directories(exo_hal_mcu INTERFACE backends/mcu/include)
target_link_libraries(exo_hal_mcu INTERFACE exo_hal)

# The serial CAN transport's line format (SLCAN): header-only, host and target.
add_library(exo_hal_slcan INTERFACE)
target_include_directories(exo_hal_slcan INTERFACE backends/slcan/include)
target_link_libraries(exo_hal_slcan INTERFACE exo_hal)

# Test doubles: the conformance suite (any backend), FakeCanController (a CanController),
# FakeUart (a CMSDK UART and its interrupt controller, for SlcanController), and the bxCAN
# register model with its wire and harness (the bxCAN driver on a model of the cell).
add_library(exo_hal_testing INTERFACE)
target_include_directories(exo_hal_testing INTERFACE testing/include)
target_link_libraries(exo_hal_testing INTERFACE exo_hal exo_hal_mcu)

# Compiled under the firmware flags on every preset, so the interfaces and the embedded backends
# never need the heap, exceptions or RTTI.
add_library(exo_hal_instances STATIC src/instances.cpp)
target_link_libraries(exo_hal_instances PRIVATE exo_hal_loopback exo_hal_mcu exo_fw_flags)

if(NOT EXO_TARGET_IS_MCU)
  add_library(exo_hal_host INTERFACE)
  target_include_directories(exo_hal_host INTERFACE backends/host/include)
  target_link_libraries(exo_hal_host INTERFACE exo_hal)

  # The host end of the serial CAN transport (exo-plant against a board image in QEMU).
  add_library(exo_hal_slcan_socket STATIC backends/slcan/src/slcan_socket_bus.cpp)
  target_link_libraries(exo_hal_slcan_socket PUBLIC exo_hal_slcan PRIVATE exo_fw_flags)

  add_library(exo_hal_socketcan STATIC backends/socketcan/src/socketcan_bus.cpp)
  target_include_directories(exo_hal_socketcan PUBLIC backends/socketcan/include)
  target_link_libraries(exo_hal_socketcan PUBLIC exo_hal exo_hal_host PRIVATE exo_fw_flags)
endif()
