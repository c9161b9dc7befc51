// SPDX-License-Identifier: MIT
// Link-time heap trap. Every image links with --wrap for each allocation entry point (see
// toolchain/exo_board.cmake), so any reference to malloc, free, operator new/delete or _sbrk
// resolves to the __wrap_ symbol below. These live in a section the linker script discards,
// and the link fails with:
//   `__wrap_malloc' referenced in section ... defined in discarded section
//   `.heap_is_forbidden_in_firmware'
// naming the object that asked for the heap.
#include <cstddef>

#define EXO_HEAP_TRAP(name) \
  extern "C" __attribute__((section(".heap_is_forbidden_in_firmware"), used)) void name() {}

EXO_HEAP_TRAP(__wrap_malloc)
EXO_HEAP_TRAP(__wrap_free)
EXO_HEAP_TRAP(__wrap_calloc)
EXO_HEAP_TRAP(__wrap_realloc)
EXO_HEAP_TRAP(__wrap_memalign)
EXO_HEAP_TRAP(__wrap_aligned_alloc)
EXO_HEAP_TRAP(__wrap_posix_memalign)
EXO_HEAP_TRAP(__wrap__malloc_r)
EXO_HEAP_TRAP(__wrap__free_r)
EXO_HEAP_TRAP(__wrap__calloc_r)
EXO_HEAP_TRAP(__wrap__realloc_r)
EXO_HEAP_TRAP(__wrap__sbrk)
EXO_HEAP_TRAP(__wrap__sbrk_r)
EXO_HEAP_TRAP(__wrap__Znwj)
EXO_HEAP_TRAP(__wrap__Znaj)
EXO_HEAP_TRAP(__wrap__ZnwjRKSt9nothrow_t)
EXO_HEAP_TRAP(__wrap__ZnajRKSt9nothrow_t)
EXO_HEAP_TRAP(__wrap__ZnwjSt11align_val_t)
EXO_HEAP_TRAP(__wrap__ZnajSt11align_val_t)
EXO_HEAP_TRAP(__wrap__ZdlPv)
EXO_HEAP_TRAP(__wrap__ZdaPv)
EXO_HEAP_TRAP(__wrap__ZdlPvj)
EXO_HEAP_TRAP(__wrap__ZdaPvj)
EXO_HEAP_TRAP(__wrap__ZdlPvSt11align_val_t)
EXO_HEAP_TRAP(__wrap__ZdaPvSt11align_val_t)
EXO_HEAP_TRAP(__wrap__ZdlPvjSt11align_val_t)
EXO_HEAP_TRAP(__wrap__ZdaPvjSt11align_val_t)
