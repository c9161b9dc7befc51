# SPDX-License-Identifier: MIT
# The MPS2 boards (QEMU mps2-an385/an386/an500): the linker script, the CMSDK UART, timer and
# watchdog, the backstops' stop frames and watchdog, and the composition root. The runtime and
# what the firmware image shares with every Cortex-M board are firmware/boards/cortex-m's.
exo_cortex_m_runtime(LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/mps2.ld)
target_include_directories(exo_target_runtime PUBLIC include)

# The firmware image: the composition root with the production controller. Its stack: the
# high-water mark measured in the loop (scripts/fil: 5.9 KiB on cm4f, 6.3 KiB on cm3, 8.0 KiB on
# cm7 with the oscillation monitor, the law's kernels out of line with frames of their own) plus
# at least half again (docs/performance.md); fil-case checks that a third stays unused.
exo_add_image(exo-fw-mps2 SOURCES firmware_main.cpp backstops.cpp fault_injection.cpp
  LIBRARIES exo_cortex_m_firmware exo_app exo_hal_mcu exo_hal_slcan exo_board_scalar
  STACK_BYTES 13312)
add_test(NAME board-firmware-safe-state COMMAND exo-fw-mps2)
set_tests_properties(board-firmware-safe-state PROPERTIES LABELS target TIMEOUT 300
  PASS_REGULAR_EXPRESSION "firmware: safe state reached")
# The backstops (docs/safety.md): an injected hang, stack overflow and undefined instruction, each
# caught with the stop frames on both buses' UARTs.
foreach(injection hang stack fault)
  add_test(NAME board-backstop-${injection}
    COMMAND ${PROJECT_SOURCE_DIR}/tests/target/backstop-case ${injection} ${EXO_BOARD}
            $<TARGET_FILE:exo-fw-mps2> ${CMAKE_CURRENT_BINARY_DIR}/backstop/${injection})
  set_tests_properties(board-backstop-${injection} PROPERTIES LABELS target TIMEOUT 120
    PASS_REGULAR_EXPRESSION "backstop-case: passed")
endforeach()

# Firmware in the loop (label fil): the image in QEMU against exo-plant over SLCAN, compared with
# the in-process loop of the board's scalar. Needs a host build's exo-plant and exo-study.
set(EXO_HOST_BUILD "${PROJECT_SOURCE_DIR}/build/host-debug" CACHE PATH
  "Host build with exo-plant and exo-study, for the fil tests")
# s1 for its full 10 s on the Cortex-M4F (about 14 ms per lockstep tick); 2 s on the others.
if(EXO_CORE_NAME STREQUAL "cm4f")
  set(fil_seconds 10)
else()
  set(fil_seconds 2)
endif()
# CTest's timeout is past scripts/fil's own hang guard (200 ms a lockstep tick + 120 s), with 180 s
# for the host side's runs, so that the guard, not CTest, stops a hung image and says why. The
# silent-actuator case runs 0.306 s (its fault at 0.3 s and the trip's ticks): 1 s is allowed.
math(EXPR fil_timeout "${fil_seconds} * 200 + 300")
math(EXPR fil_fault_timeout "1 * 200 + 300")
set(fil_case ${PROJECT_SOURCE_DIR}/tests/fil/fil-case)
set(fil_scenario ${PROJECT_SOURCE_DIR}/sim-host/scenarios/s1.toml)
add_test(NAME fil-s1-${EXO_CORE_NAME}
  COMMAND ${fil_case} compare ${EXO_CORE_NAME} ${fil_scenario} ${fil_seconds} ${CMAKE_BINARY_DIR}/fil/s1)
set_tests_properties(fil-s1-${EXO_CORE_NAME} PROPERTIES LABELS fil TIMEOUT ${fil_timeout}
  ENVIRONMENT EXO_HOST_BUILD=${EXO_HOST_BUILD} PASS_REGULAR_EXPRESSION "fil-case: passed")
if(EXO_CORE_NAME STREQUAL "cm4f")
  add_test(NAME fil-silent-actuator-${EXO_CORE_NAME}
    COMMAND ${fil_case} fault ${EXO_CORE_NAME} ${fil_scenario} 3 0.3 ${CMAKE_BINARY_DIR}/fil/silent)
  set_tests_properties(fil-silent-actuator-${EXO_CORE_NAME} PROPERTIES LABELS fil
    TIMEOUT ${fil_fault_timeout}
    ENVIRONMENT EXO_HOST_BUILD=${EXO_HOST_BUILD} PASS_REGULAR_EXPRESSION "fil-case: passed")
endif()
