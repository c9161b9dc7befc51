# SPDX-License-Identifier: MIT
# The MPS2 boards (QEMU mps2-an385/an386/an500): startup code, linker script, heap trap,
# semihosting, cycle counter, the board's clock and scalar, and the composition root.

# An OBJECT library, not an archive: the vector table and the heap traps are always linked.
add_library(exo_target_runtime OBJECT startup.cpp semihost.cpp cycle_counter.cpp no_heap.cpp)
target_include_directories(exo_target_runtime PUBLIC include)
target_link_libraries(exo_target_runtime PUBLIC exo_cpu exo_cxx exo_warnings exo_embedded exo_hal)
# The short core name benchmarks print (cm4f, cm7, cm3).
target_compile_definitions(exo_target_runtime PUBLIC EXO_CORE_NAME="${EXO_CORE_NAME}")
target_link_options(exo_target_runtime INTERFACE
  -T${CMAKE_CURRENT_SOURCE_DIR}/mps2.ld
  --specs=nano.specs -nostartfiles
  LINKER:--gc-sections
  ${EXO_HEAP_SYMBOLS})

# The board's scalar (board_scalar.hpp) for the firmware image and the target tests.
add_library(exo_board_scalar INTERFACE)
target_include_directories(exo_board_scalar INTERFACE include)
target_compile_definitions(exo_board_scalar INTERFACE
  EXO_BOARD_SCALAR_DOUBLE=$<STREQUAL:${EXO_SCALAR},double>
  EXO_BOARD_SCALAR_FIXED=$<STREQUAL:${EXO_SCALAR},fixed>)
target_link_libraries(exo_board_scalar INTERFACE exo_core)

# The firmware image: the composition root with the production controller.
exo_add_image(exo-fw-mps2 SOURCES firmware_main.cpp LIBRARIES exo_app exo_hal_mcu exo_hal_slcan exo_board_scalar)
add_test(NAME board-firmware-safe-state COMMAND exo-fw-mps2)
set_tests_properties(board-firmware-safe-state PROPERTIES LABELS target TIMEOUT 300
  PASS_REGULAR_EXPRESSION "firmware: safe state reached")
