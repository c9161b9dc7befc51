/* SPDX-License-Identifier: MIT
 * Memory map shared by the QEMU MPS2 boards used here (AN385 Cortex-M3, AN386 Cortex-M4F,
 * AN500 Cortex-M7): 4 MiB of code RAM at 0x00000000 and 4 MiB of data RAM at 0x20000000.
 * QEMU loads every ELF segment at its load address and the code memory is RAM, so .data keeps
 * its load address (VMA = LMA) and startup needs no copy loop. The last 32 bytes of the data RAM
 * are outside MEMORY, so that no segment covers them: QEMU's reload of the image at a reset
 * leaves them as they were (the backstops' reset cause, firmware/boards/mps2/backstops.hpp). */
ENTRY(Reset_Handler)

MEMORY
{
  CODE (rwx) : ORIGIN = 0x00000000, LENGTH = 4M
  RAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 4M - 32
}
__exo_reset_cause = 0x20000000 + 4M - 32;

/* The main stack; -Wstack-usage keeps each function's frame far below it. */
PROVIDE(__exo_stack_size = 64K);

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > CODE

  .text :
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > CODE

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > CODE
  .ARM.exidx : { __exidx_start = .; *(.ARM.exidx* .gnu.linkonce.armexidx.*) __exidx_end = .; } > CODE

  .init_array :
  {
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > CODE

  .data :
  {
    . = ALIGN(4);
    *(.data .data.*)
    . = ALIGN(4);
  } > RAM

  .bss (NOLOAD) :
  {
    . = ALIGN(4);
    __bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  /* Below the main stack its guard, which the firmware image's MPU region 0 forbids (an MPU region
   * is aligned to its size); as large as the largest frame -Wstack-usage allows, so that no frame
   * steps over it. Above the stack the fault handlers' own stack, which an overflow cannot reach. */
  .stack (NOLOAD) :
  {
    . = ALIGN(8K);
    __stack_guard = .;
    . += 8K;
    __stack_bottom = .;
    . += __exo_stack_size;
    __stack_top = .;
    . = ALIGN(8);
    __fault_stack_bottom = .;
    . += 2K;
    __fault_stack_top = .;
  } > RAM

  /* No heap section and no _sbrk: see toolchain/no_heap.cmake. */
  /DISCARD/ : { *(.fini_array*) *(.dtors*) *(.heap_is_forbidden_in_firmware) }
}
