# SPDX-License-Identifier: MIT
# Interfaces (include/) and backends. The interfaces depend on firmware/core only.
add_library(exo_hal INTERFACE)
target_include_directories(exo_hal INTERFACE include)
target_link_libraries(exo_hal INTERFACE exo_cxx)
target_include_directories(exo_hal INTERFACE ${PROJECT_SOURCE_DIR}/firmware/core/include)

add_library(exo_hal_loopback INTERFACE)
target_include_directories(exo_hal_loopback INTERFACE backends/loopback/include)
target_link_libraries(exo_hal_loopback INTERFACE exo_hal)

# The MCU backend: the contract over a chip's peripheral driver (CanController).
add_library(exo_hal_mcu INTERFACE)
target_include_directories(exo_hal_mcu INTERFACE backends/mcu/include)
target_link_libraries(exo_hal_mcu INTERFACE exo_hal)

if(NOT EXO_TARGET_IS_MCU)
  add_library(exo_hal_host INTERFACE)
  target_include_directories(exo_hal_host INTERFACE backends/host/include)
  target_link_libraries(exo_hal_host INTERFACE exo_hal)

  add_library(exo_hal_socketcan STATIC backends/socketcan/src/socketcan_bus.cpp)
  target_include_directories(exo_hal_socketcan PUBLIC backends/socketcan/include)
  target_link_libraries(exo_hal_socketcan PUBLIC exo_hal exo_hal_host PRIVATE exo_fw_flags)
endif()
