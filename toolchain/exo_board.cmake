# SPDX-License-Identifier: MIT
# Board selection. EXO_BOARD (set by the presets) picks the CPU flags, the scalar and the QEMU
# machine that runs the images; the board's own code (startup, linker script, composition root)
# is firmware/boards/<board>.
#   host        x86-64 Linux, natively
#   mps2-an386  Cortex-M4F, single-precision FPU   (qemu-system-arm -M mps2-an386)
#   mps2-an500  Cortex-M7, double-precision FPU    (qemu-system-arm -M mps2-an500)
#   mps2-an385  Cortex-M3, no FPU                  (qemu-system-arm -M mps2-an385)
#   stm32f405   Cortex-M4F at 168 MHz, two bxCAN   (qemu-system-arm -M netduinoplus2)
set(EXO_BOARD host CACHE STRING "Board to build for")
set_property(CACHE EXO_BOARD PROPERTY STRINGS host mps2-an386 mps2-an500 mps2-an385 stm32f405)

if(EXO_BOARD STREQUAL "host")
  set(EXO_TARGET_IS_MCU OFF)
  set(EXO_SCALAR double)
elseif(EXO_BOARD MATCHES "^mps2-an38[56]$|^mps2-an500$|^stm32f405$")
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
elseif(EXO_BOARD STREQUAL "stm32f405")
  set(EXO_CORE_NAME stm32f405)
  set(EXO_CPU_FLAGS -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard)
  set(EXO_SCALAR float)
  set(EXO_QEMU_MACHINE netduinoplus2)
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

  # Every heap entry point newlib and libstdc++ offer, wrapped at link time so that a reference
  # fails the link (firmware/boards/cortex-m/src/no_heap.cpp).
  set(EXO_HEAP_SYMBOLS
    malloc free calloc realloc memalign aligned_alloc posix_memalign
    _malloc_r _free_r _calloc_r _realloc_r _sbrk _sbrk_r
    _Znwj _Znaj _ZnwjRKSt9nothrow_t _ZnajRKSt9nothrow_t _ZnwjSt11align_val_t _ZnajSt11align_val_t
    _ZdlPv _ZdaPv _ZdlPvj _ZdaPvj _ZdlPvSt11align_val_t _ZdaPvSt11align_val_t
    _ZdlPvjSt11align_val_t _ZdaPvjSt11align_val_t)
  list(TRANSFORM EXO_HEAP_SYMBOLS PREPEND "LINKER:--wrap=")

  if(NOT EXO_QEMU_MACHINE)
    set(EXO_QEMU_MACHINE ${EXO_BOARD})
  endif()
  set(EXO_QEMU_RUN ${CMAKE_CURRENT_LIST_DIR}/qemu-run ${EXO_QEMU_MACHINE})
endif()

# exo_add_image(NAME SOURCES ... [LIBRARIES ...]): a target image that runs under QEMU through
# CMAKE_CROSSCOMPILING_EMULATOR semantics (the CROSSCOMPILING_EMULATOR property).
function(exo_add_image name)
  cmake_parse_arguments(ARG "" "STACK_BYTES" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE exo_target_runtime exo_fw_flags ${ARG_LIBRARIES})
  if(ARG_STACK_BYTES)
    # The main stack's size (the linker script's default: mps2.ld 64 KiB, stm32f405.ld 32 KiB).
    target_link_options(${name} PRIVATE LINKER:--defsym=__exo_stack_size=${ARG_STACK_BYTES})
  endif()
  target_link_options(${name} PRIVATE LINKER:-Map=$<TARGET_FILE:${name}>.map)
  set_target_properties(${name} PROPERTIES SUFFIX ".elf" CROSSCOMPILING_EMULATOR "${EXO_QEMU_RUN}")
endfunction()
