# SPDX-License-Identifier: MIT
# Target images, run in QEMU by ctest through the CROSSCOMPILING_EMULATOR property.

# The smoke test's 5 x 5 solve needs a floating scalar: on the fixed-point board (cm3) it runs in
# software float; the fixed-point kernels have their own images (fixed_step, afitsmc_image).
if(EXO_SCALAR STREQUAL "fixed")
  set(EXO_SMOKE_SCALAR float)
else()
  set(EXO_SMOKE_SCALAR ${EXO_SCALAR})
endif()

# The STM32F405 board runs the cheap images only (CI's time; its Cortex-M4F code is the cm4f
# preset's, which runs them all): the smoke test, the CAN contract, and the production step's
# benchmark (bench: afitsmc step ... stm32f405).
if(EXO_BOARD STREQUAL "stm32f405")
  exo_add_image(smoke SOURCES smoke_main.cpp)
  target_include_directories(smoke PRIVATE ${PROJECT_SOURCE_DIR}/tests/support ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(smoke PRIVATE EXO_SMOKE_SCALAR=float EXO_SYSTICK_MHZ=168)
  add_test(NAME target-smoke COMMAND smoke)
  set_tests_properties(target-smoke PROPERTIES LABELS target TIMEOUT 300)
  exo_add_image(can_conformance SOURCES can_conformance_main.cpp LIBRARIES exo_hal_testing)
  target_include_directories(can_conformance PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME target-can-conformance COMMAND can_conformance)
  set_tests_properties(target-can-conformance PROPERTIES LABELS target TIMEOUT 300)
  option(EXO_BUILD_BENCHMARKS "Build the benchmarks" ON)
  if(EXO_BUILD_BENCHMARKS)
    exo_add_image(bench_production SOURCES bench_production_main.cpp
      LIBRARIES exo_control exo_model exo_board_scalar)
    target_include_directories(bench_production PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    add_test(NAME bench-production COMMAND bench_production)
    set_tests_properties(bench-production PROPERTIES LABELS bench TIMEOUT 600)
  endif()
  return()
endif()

exo_add_image(smoke SOURCES smoke_main.cpp)
target_include_directories(smoke PRIVATE ${PROJECT_SOURCE_DIR}/tests/support ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(smoke PRIVATE EXO_SMOKE_SCALAR=${EXO_SMOKE_SCALAR})
add_test(NAME target-smoke COMMAND smoke)
set_tests_properties(target-smoke PROPERTIES LABELS target TIMEOUT 300)

exo_add_image(can_conformance SOURCES can_conformance_main.cpp LIBRARIES exo_hal_testing)
target_include_directories(can_conformance PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME target-can-conformance COMMAND can_conformance)
set_tests_properties(target-can-conformance PROPERTIES LABELS target TIMEOUT 300)

include(reference_header.cmake)
exo_generate_oustaloup_reference(${CMAKE_CURRENT_BINARY_DIR}/generated/oustaloup_reference.hpp)

exo_add_image(kernels SOURCES kernels_main.cpp LIBRARIES exo_control exo_model)
target_include_directories(kernels PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_test(NAME target-kernels COMMAND kernels)
set_tests_properties(target-kernels PROPERTIES LABELS target TIMEOUT 300)

exo_add_image(fixed_step SOURCES fixed_step_main.cpp LIBRARIES exo_control exo_model)
target_include_directories(fixed_step PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_test(NAME target-fixed-step COMMAND fixed_step)
set_tests_properties(target-fixed-step PROPERTIES LABELS target TIMEOUT 600)

exo_add_image(afitsmc_image SOURCES afitsmc_image_main.cpp LIBRARIES exo_control exo_model exo_board_scalar)
target_include_directories(afitsmc_image PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME target-afitsmc-image COMMAND afitsmc_image)
set_tests_properties(target-afitsmc-image PROPERTIES LABELS target TIMEOUT 300)

# Negative tests of the link-time heap trap: these images ask for the heap and must not link.
foreach(probe malloc new)
  exo_add_image(heap_probe_${probe} SOURCES heap_probe_${probe}.cpp)
  set_target_properties(heap_probe_${probe} PROPERTIES EXCLUDE_FROM_ALL ON)
  add_test(NAME target-no-heap-${probe}
    COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target heap_probe_${probe})
  set_tests_properties(target-no-heap-${probe} PROPERTIES
    LABELS target
    RESOURCE_LOCK build-tree
    PASS_REGULAR_EXPRESSION "defined in discarded section `\\.heap_is_forbidden_in_firmware'")
endforeach()

# Benchmarks: figures only (scripts/bench collects the "bench:" lines); they fail only if the
# image itself fails to run. scripts/test builds the boards without them (-DEXO_BUILD_BENCHMARKS=OFF).
option(EXO_BUILD_BENCHMARKS "Build the benchmarks" ON)
if(EXO_BUILD_BENCHMARKS)
  exo_add_image(bench_kernels SOURCES bench_kernels_main.cpp LIBRARIES exo_control exo_model exo_board_scalar)
  add_test(NAME bench-kernels COMMAND bench_kernels)
  set_tests_properties(bench-kernels PROPERTIES LABELS bench TIMEOUT 600)

  exo_add_image(bench_controllers SOURCES bench_controllers_main.cpp
    LIBRARIES exo_control exo_model exo_board_scalar)
  target_include_directories(bench_controllers PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME bench-controllers COMMAND bench_controllers)
  set_tests_properties(bench-controllers PROPERTIES LABELS bench TIMEOUT 600)

  exo_add_image(bench_production SOURCES bench_production_main.cpp
    LIBRARIES exo_control exo_model exo_board_scalar)
  target_include_directories(bench_production PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME bench-production COMMAND bench_production)
  set_tests_properties(bench-production PROPERTIES LABELS bench TIMEOUT 600)
endif()
