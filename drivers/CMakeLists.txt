# SPDX-License-Identifier: MIT
# The devices on the buses: frame codecs (MIT motor mode, RFT sensor, SYNC), the actuator and the
# sensor as objects with their ranges and units, and the bus layout. Pure: shared by the firmware
# and the plant simulator, no OS calls, no heap.
add_library(exo_drivers INTERFACE)
target_include_directories(exo_drivers INTERFACE include)
target_link_libraries(exo_drivers INTERFACE exo_hal)

add_library(exo_drivers_instances STATIC src/instances.cpp)
target_link_libraries(exo_drivers_instances PRIVATE exo_drivers exo_fw_flags)
