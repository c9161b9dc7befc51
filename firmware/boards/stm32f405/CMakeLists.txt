# SPDX-License-Identifier: MIT
# The STM32F405 board (QEMU netduinoplus2; Olimex STM32-H405, Netduino Plus 2, ODrive v3's MCU):
# the linker script (.data in flash), the vectors past the first 32 interrupts, the clock tree,
# the backstops' stop frames and IWDG, the buses and the composition root. The runtime and what
# the firmware image shares with every Cortex-M board are firmware/boards/cortex-m's.
set(EXO_STM32F405_CAN slcan CACHE STRING
  "The image's CAN buses: slcan (USART1/USART2, what QEMU can carry) or bxcan (CAN1/CAN2)")
set_property(CACHE EXO_STM32F405_CAN PROPERTY STRINGS slcan bxcan)

exo_cortex_m_runtime(LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/stm32f405.ld COPY_DATA
  SOURCES vectors.cpp)
target_include_directories(exo_target_runtime PUBLIC include)

# The image, in its budget: 256 KiB of flash, 64 KiB of RAM (stm32f405.ld asserts them). Its
# stack as on the MPS2 Cortex-M4F image (5.9 KiB high water there, fil-case keeps a third free).
exo_add_image(exo-fw-stm32f405 SOURCES firmware_main.cpp backstops.cpp transport.cpp
  LIBRARIES exo_cortex_m_firmware exo_app exo_hal_mcu exo_hal_slcan exo_board_scalar
  STACK_BYTES 12288)
target_compile_definitions(exo-fw-stm32f405 PRIVATE
  EXO_STM32F405_BXCAN=$<STREQUAL:${EXO_STM32F405_CAN},bxcan>)
target_link_options(exo-fw-stm32f405 PRIVATE LINKER:--defsym=__exo_flash_budget=256K
  LINKER:--defsym=__exo_ram_budget=64K)
# The SLCAN build: no actuator answers, the supervisor's safe state within its wait. The bxCAN
# build under QEMU (no CAN cell there): the start's bounded handshake fails, the image stays safe.
add_test(NAME board-stm32f405-safe-state COMMAND exo-fw-stm32f405)
if(EXO_STM32F405_CAN STREQUAL "bxcan")
  set(safe_state_line "firmware: safe state: a CAN cell never left init mode")
else()
  set(safe_state_line "firmware: safe state reached")
endif()
set_tests_properties(board-stm32f405-safe-state PROPERTIES LABELS target TIMEOUT 300
  PASS_REGULAR_EXPRESSION "${safe_state_line}")

# The backstops (docs/safety.md) in the SLCAN build: a stack overflow into the MPU guard and an
# undefined instruction, each caught with the stop frames on both USARTs.
if(EXO_STM32F405_CAN STREQUAL "slcan")
  foreach(injection stack fault)
    add_test(NAME board-stm32f405-backstop-${injection}
      COMMAND ${PROJECT_SOURCE_DIR}/tests/target/backstop-case ${injection} netduinoplus2
              $<TARGET_FILE:exo-fw-stm32f405> ${CMAKE_CURRENT_BINARY_DIR}/backstop/${injection})
    set_tests_properties(board-stm32f405-backstop-${injection} PROPERTIES LABELS target
      TIMEOUT 120 PASS_REGULAR_EXPRESSION "backstop-case: passed")
  endforeach()
endif()

# Firmware in the loop: s1 for 2 s against exo-plant, compared with the in-process float loop.
set(EXO_HOST_BUILD "${PROJECT_SOURCE_DIR}/build/host-debug" CACHE PATH
  "Host build with exo-plant and exo-study, for the fil tests")
if(EXO_STM32F405_CAN STREQUAL "slcan")
  add_test(NAME fil-s1-stm32f405
    COMMAND ${PROJECT_SOURCE_DIR}/tests/fil/fil-case compare stm32f405
            ${PROJECT_SOURCE_DIR}/sim-host/scenarios/s1.toml 2 ${CMAKE_BINARY_DIR}/fil/s1)
  # Past scripts/fil's own hang guard for 2 s (200 ms a tick + 120 s), as on the MPS2 boards.
  set_tests_properties(fil-s1-stm32f405 PROPERTIES LABELS fil TIMEOUT 700
    ENVIRONMENT EXO_HOST_BUILD=${EXO_HOST_BUILD} PASS_REGULAR_EXPRESSION "fil-case: passed")
endif()
