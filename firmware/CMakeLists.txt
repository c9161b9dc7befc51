# SPDX-License-Identifier: MIT
# Firmware layers. core: status codes and small math; control and model: pure kernels (header-only
# templates on the scalar type); app: control loop and supervisor; boards: one composition root
# per board.
#
# Header-only kernels carry include paths and the Eigen macros to their users, not the embedded
# dialect: host tests compile them with exceptions on (Catch2 needs them). The *_instances
# libraries compile every kernel explicitly instantiated under the firmware flags
# (-fno-exceptions -fno-rtti ...), so a kernel that needs the heap, exceptions or RTTI fails the
# host builds. On the host, code that includes exo/app/control_loop_instances.hpp or
# exo/control/controller_instances.hpp links these instances instead of compiling its own copies.
# On a board nothing links them: its images compile what they ship (the control loop in the
# board's scalar, the controller banks of the target tests in float, double and Q11.20) under the
# same flags and link it with the heap trapped, so the instances are built there only on request
# (they took 3 minutes of CI per board for no check the images do not make).

add_library(exo_core INTERFACE)
target_include_directories(exo_core INTERFACE core/include)
target_link_libraries(exo_core INTERFACE exo_cxx exo_eigen exo_status)

add_library(exo_model INTERFACE)
target_include_directories(exo_model INTERFACE model/include)
target_link_libraries(exo_model INTERFACE exo_core)

add_library(exo_control INTERFACE)
target_include_directories(exo_control INTERFACE control/include)
target_link_libraries(exo_control INTERFACE exo_core exo_model exo_drivers)

add_library(exo_control_instances STATIC control/src/instances.cpp)
target_link_libraries(exo_control_instances PRIVATE exo_control exo_fw_flags)

add_library(exo_model_instances STATIC model/src/instances.cpp)
target_link_libraries(exo_model_instances PRIVATE exo_model exo_fw_flags)

add_library(exo_app INTERFACE)
target_include_directories(exo_app INTERFACE app/include)
target_link_libraries(exo_app INTERFACE exo_control exo_drivers)

add_library(exo_app_instances STATIC app/src/instances.cpp)
target_link_libraries(exo_app_instances PRIVATE exo_app exo_fw_flags)

if(EXO_TARGET_IS_MCU)
  set_target_properties(exo_control_instances exo_model_instances exo_app_instances
    PROPERTIES EXCLUDE_FROM_ALL TRUE)
  add_subdirectory(boards/cortex-m)
  if(EXO_BOARD STREQUAL "stm32f405")
    add_subdirectory(boards/stm32f405)
  else()
    add_subdirectory(boards/mps2)
  endif()
else()
  # The host board: the firmware application over SocketCAN (boards/host/main.cpp), and the host's
  # configuration files: the strict TOML reader (scenarios use it too) and the device description.
  find_package(CLI11 REQUIRED)
  find_package(tomlplusplus REQUIRED)
  add_library(exo_toml_reader INTERFACE)
  target_include_directories(exo_toml_reader INTERFACE boards/host/include)
  target_link_libraries(exo_toml_reader INTERFACE tomlplusplus::tomlplusplus)
  add_library(exo_device_file STATIC boards/host/device_file.cpp)
  target_link_libraries(exo_device_file PUBLIC exo_app exo_toml_reader exo_host_flags)
  add_executable(exo-fw boards/host/main.cpp)
  target_link_libraries(exo-fw PRIVATE exo_app exo_app_instances exo_control_instances exo_hal_socketcan
    exo_device_file exo_host_flags CLI11::CLI11)
endif()
