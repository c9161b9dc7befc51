# SPDX-License-Identifier: MIT
# What every Cortex-M board (firmware/boards/mps2, firmware/boards/stm32f405) shares: the runtime
# (startup, the vector table of the system exceptions and interrupts 0-31, semihosting, the
# SysTick cycle counter, the stack watermark, the heap traps), the core's interrupt control and
# SysTick clock, the board's scalar, and the firmware image's shared parts (the backstops'
# handlers, the runs its command line picks, the injected faults). A board's CMakeLists.txt makes
# its runtime with exo_cortex_m_runtime and links exo_cortex_m_firmware into its image; what
# differs (linker script, vectors past 31, buses, clocks, watchdog) stays in the board's folder.

add_library(exo_cortex_m INTERFACE)
target_include_directories(exo_cortex_m INTERFACE include)
target_link_libraries(exo_cortex_m INTERFACE exo_cpu exo_cxx exo_warnings exo_embedded exo_hal)
# The short core name benchmarks print (cm4f, cm7, cm3, stm32f405).
target_compile_definitions(exo_cortex_m INTERFACE EXO_CORE_NAME="${EXO_CORE_NAME}")

# The board's scalar (board_scalar.hpp) for the firmware image and the target tests.
add_library(exo_board_scalar INTERFACE)
target_include_directories(exo_board_scalar INTERFACE include)
target_compile_definitions(exo_board_scalar INTERFACE
  EXO_BOARD_SCALAR_DOUBLE=$<STREQUAL:${EXO_SCALAR},double>
  EXO_BOARD_SCALAR_FIXED=$<STREQUAL:${EXO_SCALAR},fixed>)
target_link_libraries(exo_board_scalar INTERFACE exo_core)

# exo_cortex_m_runtime(LINKER_SCRIPT FILE [COPY_DATA] [SOURCES ...]): the board's
# exo_target_runtime, which every image links (exo_add_image): the shared runtime with the
# board's SOURCES (its vectors past the first 32 interrupts), linked by its LINKER_SCRIPT.
# COPY_DATA: startup copies .data from its load address in flash (the script's __data_load,
# __data_start, __data_end). An OBJECT library, not an archive: the vector table and the heap
# traps are always linked.
function(exo_cortex_m_runtime)
  cmake_parse_arguments(ARG "COPY_DATA" "LINKER_SCRIPT" "SOURCES" ${ARGN})
  set(src ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/src)
  add_library(exo_target_runtime OBJECT ${ARG_SOURCES} ${src}/startup.cpp ${src}/semihost.cpp
    ${src}/cycle_counter.cpp ${src}/no_heap.cpp)
  target_link_libraries(exo_target_runtime PUBLIC exo_cortex_m)
  target_compile_definitions(exo_target_runtime PRIVATE
    EXO_CORTEX_M_COPY_DATA=$<BOOL:${ARG_COPY_DATA}>)
  target_link_options(exo_target_runtime INTERFACE
    -T${ARG_LINKER_SCRIPT}
    --specs=nano.specs -nostartfiles
    LINKER:--gc-sections
    ${EXO_HEAP_SYMBOLS})
endfunction()

# The firmware image's shared parts, compiled into the image (its flags and scalar): the
# backstops' reset cause, stack guard, watchdog timeout and HardFault handler
# (cortex_m_backstops.hpp), and the injected faults. The runs (firmware_runs.hpp) and the loop's
# configurations (firmware_config.hpp) are headers.
add_library(exo_cortex_m_firmware INTERFACE)
target_sources(exo_cortex_m_firmware INTERFACE src/backstops.cpp src/injected_faults.cpp)
target_link_libraries(exo_cortex_m_firmware INTERFACE exo_cortex_m exo_app exo_board_scalar)
