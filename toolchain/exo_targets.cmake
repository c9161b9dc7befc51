# SPDX-License-Identifier: MIT
# Build flags as INTERFACE targets (no global flags). Every library and executable of the project
# links the targets it needs; flags never leak through add_compile_options.

add_library(exo_cxx INTERFACE)
target_compile_features(exo_cxx INTERFACE cxx_std_17)
set_target_properties(exo_cxx PROPERTIES INTERFACE_CXX_EXTENSIONS OFF)
if(NOT EXO_TARGET_IS_MCU)
  # The debug build checks every std::array, vector and span index (and more): it is where the
  # host's analyses run unsanitized (tests/CMakeLists.txt).
  target_compile_definitions(exo_cxx INTERFACE $<$<CONFIG:Debug>:_GLIBCXX_ASSERTIONS>)
endif()

# Warnings as errors for everything we write.
add_library(exo_warnings INTERFACE)
target_compile_options(exo_warnings INTERFACE
  -Wall -Wextra -Wshadow -Wdouble-promotion -Wformat=2 -Wundef -Wcast-align
  $<$<COMPILE_LANGUAGE:CXX>:-Wnon-virtual-dtor -Woverloaded-virtual>
  -Werror)

# Firmware, drivers and HAL interfaces: the embedded dialect of C++, on every build (host and
# target), so that the code the host tests link is the code that runs on the MCU.
add_library(exo_embedded INTERFACE)
target_compile_options(exo_embedded INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti -fno-threadsafe-statics>
  -ffunction-sections -fdata-sections
  # The compensated (Kahan) sums of the fractional operators must survive optimisation, and a
  # board computes what the host computes: no fused multiply-add the source did not write
  # (firmware in the loop compares the image's frames with the host's bit for bit).
  -fno-fast-math -ffp-contract=off
  # Nothing reads errno after a math function: without this a square root is VSQRT plus a check
  # and a call of the library's sqrtf on the Cortex-M4F (the results are the same bits).
  -fno-math-errno)
if(EXO_TARGET_IS_MCU)
  # No function may take more than 8 KiB of the 64 KiB main stack (firmware/boards/mps2/mps2.ld);
  # a double-precision model evaluation with its kinematics takes about 3 KiB.
  target_compile_options(exo_embedded INTERFACE -Wframe-larger-than=8192 -Wstack-usage=8192)
endif()

# Eigen, header only. One interface target so that the alignment and allocation macros are the
# same in every translation unit of an image.
find_path(EXO_EIGEN_INCLUDE_DIR Eigen/Core PATHS /usr/include/eigen3 NO_CMAKE_FIND_ROOT_PATH REQUIRED)
add_library(exo_eigen_base INTERFACE)
target_include_directories(exo_eigen_base SYSTEM INTERFACE ${EXO_EIGEN_INCLUDE_DIR})

# Firmware flavour: any heap request inside Eigen is an assertion failure.
add_library(exo_eigen INTERFACE)
target_link_libraries(exo_eigen INTERFACE exo_eigen_base)
target_compile_definitions(exo_eigen INTERFACE EIGEN_NO_MALLOC EIGEN_STACK_ALLOCATION_LIMIT=16384)
if(EXO_TARGET_IS_MCU)
  # Cortex-M has no SIMD unit: 16-byte padding buys nothing and would change the ABI between
  # translation units that disagree. No iostream on the target, and Eigen's asserts would pull
  # newlib's fprintf (and so the heap).
  target_compile_definitions(exo_eigen INTERFACE
    EIGEN_MAX_ALIGN_BYTES=0 EIGEN_DONT_VECTORIZE EIGEN_NO_IO EIGEN_NO_DEBUG)
endif()

# Host-only code (plant, study, KDL-based tests) may use dynamic Eigen types; the switch lets a
# test forbid allocation around a region with Eigen::internal::set_is_malloc_allowed(false).
add_library(exo_eigen_host INTERFACE)
target_link_libraries(exo_eigen_host INTERFACE exo_eigen_base)
target_compile_definitions(exo_eigen_host INTERFACE EIGEN_RUNTIME_NO_MALLOC)

# Sanitizers for the host-asan preset.
add_library(exo_sanitizers INTERFACE)
if(EXO_SANITIZE)
  # No vptr check: it needs RTTI, and the firmware layers are built without it.
  target_compile_options(exo_sanitizers INTERFACE
    -fsanitize=address,undefined -fno-sanitize=vptr -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(exo_sanitizers INTERFACE -fsanitize=address,undefined -fno-sanitize=vptr)
endif()

# What firmware-layer libraries link: dialect, warnings, Eigen, sanitizers when asked.
add_library(exo_fw_flags INTERFACE)
target_link_libraries(exo_fw_flags INTERFACE exo_cxx exo_warnings exo_embedded exo_eigen exo_sanitizers)

# What host-only code links: full C++ (exceptions for error paths in tests and tools).
add_library(exo_host_flags INTERFACE)
target_link_libraries(exo_host_flags INTERFACE exo_cxx exo_warnings exo_sanitizers)
