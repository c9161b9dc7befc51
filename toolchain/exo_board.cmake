# SPDX-License-Identifier: MIT
# Board selection. EXO_BOARD (set by the presets) picks the CPU flags, the startup code, the
# linker script and the QEMU machine that runs the images.
#   host        x86-64 Linux, natively
#   mps2-an386  Cortex-M4F, single-precision FPU   (qemu-system-arm -M mps2-an386)
#   mps2-an500  Cortex-M7, double-precision FPU    (qemu-system-arm -M mps2-an500)
#   mps2-an385  Cortex-M3, no FPU                  (qemu-system-arm -M mps2-an385)
set(EXO_BOARD host CACHE STRING "Board to build for")
set_property(CACHE EXO_BOARD PROPERTY STRINGS host mps2-an386 mps2-an500 mps2-an385)

if(EXO_BOARD STREQUAL "host")
  set(EXO_TARGET_IS_MCU OFF)
  set(EXO_SCALAR double)
elseif(EXO_BOARD MATCHES "^mps2-an38[56]$|^mps2-an500$")
  set(EXO_TARGET_IS_MCU ON)
  if(NOT CMAKE_CROSSCOMPILING)
    message(FATAL_ERROR "EXO_BOARD=${EXO_BOARD} needs the Arm toolchain: use a cm4f, cm7 or cm3 preset")
  endif()
else()
  message(FATAL_ERROR "unknown EXO_BOARD '${EXO_BOARD}'")
endif()

# The scalar type the firmware is instantiated with on this board (DESIGN.md section 5).
if(EXO_BOARD STREQUAL "mps2-an386")
  set(EXO_CORE_NAME cm4f)
  set(EXO_CPU_FLAGS -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard)
  set(EXO_SCALAR float)
elseif(EXO_BOARD STREQUAL "mps2-an500")
  set(EXO_CORE_NAME cm7)
  set(EXO_CPU_FLAGS -mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard)
  set(EXO_SCALAR double)
elseif(EXO_BOARD STREQUAL "mps2-an385")
  set(EXO_CORE_NAME cm3)
  set(EXO_CPU_FLAGS -mcpu=cortex-m3 -mthumb -mfloat-abi=soft)
  set(EXO_SCALAR fixed)
endif()

if(EXO_TARGET_IS_MCU)
  # CPU flags for compiling and linking (so the right multilib is picked).
  add_library(exo_cpu INTERFACE)
  target_compile_options(exo_cpu INTERFACE ${EXO_CPU_FLAGS})
  target_link_options(exo_cpu INTERFACE ${EXO_CPU_FLAGS})

  # Every heap entry point newlib and libstdc++ offer; see boards/mps2/no_heap.cpp.
  set(EXO_HEAP_SYMBOLS
    malloc free calloc realloc memalign aligned_alloc posix_memalign
    _malloc_r _free_r _calloc_r _realloc_r _sbrk _sbrk_r
    _Znwj _Znaj _ZnwjRKSt9nothrow_t _ZnajRKSt9nothrow_t _ZnwjSt11align_val_t _ZnajSt11align_val_t
    _ZdlPv _ZdaPv _ZdlPvj _ZdaPvj _ZdlPvSt11align_val_t _ZdaPvSt11align_val_t
    _ZdlPvjSt11align_val_t _ZdaPvjSt11align_val_t)
  list(TRANSFORM EXO_HEAP_SYMBOLS PREPEND "LINKER:--wrap=")

  set(EXO_BOARD_DIR ${CMAKE_CURRENT_LIST_DIR}/boards/mps2)
  # An OBJECT library, not an archive: the vector table and the heap traps are always linked.
  add_library(exo_target_runtime OBJECT
    ${EXO_BOARD_DIR}/startup.cpp
    ${EXO_BOARD_DIR}/semihost.cpp
    ${EXO_BOARD_DIR}/cycle_counter.cpp
    ${EXO_BOARD_DIR}/no_heap.cpp)
  target_include_directories(exo_target_runtime PUBLIC ${EXO_BOARD_DIR}/include)
  target_link_libraries(exo_target_runtime PUBLIC exo_cpu exo_cxx exo_warnings exo_embedded)
  # The short core name benchmarks print (cm4f, cm7, cm3).
  target_compile_definitions(exo_target_runtime PUBLIC EXO_CORE_NAME="${EXO_CORE_NAME}")
  target_link_options(exo_target_runtime INTERFACE
    -T${EXO_BOARD_DIR}/mps2.ld
    --specs=nano.specs -nostartfiles
    LINKER:--gc-sections
    ${EXO_HEAP_SYMBOLS})

  set(EXO_QEMU_RUN ${CMAKE_CURRENT_LIST_DIR}/qemu-run ${EXO_BOARD})
endif()

# exo_add_image(NAME SOURCES ... [LIBRARIES ...]): a target image that runs under QEMU through
# CMAKE_CROSSCOMPILING_EMULATOR semantics (the CROSSCOMPILING_EMULATOR property).
function(exo_add_image name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE exo_target_runtime exo_fw_flags ${ARG_LIBRARIES})
  target_link_options(${name} PRIVATE LINKER:-Map=$<TARGET_FILE:${name}>.map)
  set_target_properties(${name} PROPERTIES SUFFIX ".elf" CROSSCOMPILING_EMULATOR "${EXO_QEMU_RUN}")
endfunction()
