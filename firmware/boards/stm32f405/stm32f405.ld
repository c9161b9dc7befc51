/* SPDX-License-Identifier: MIT
 * STM32F405 (RM0090 section 2.3, datasheet DS8626 memory map): 1 MiB of flash at 0x08000000
 * (aliased at 0 when booting from flash), SRAM1 112 KiB + SRAM2 16 KiB from 0x20000000, CCM RAM
 * 64 KiB at 0x10000000 (data only, no DMA). QEMU 7.2's netduinoplus2 has 192 KiB of SRAM and no
 * CCM (a read there is a BusFault), so nothing is placed in CCM and the SRAM used stays in the
 * real part's 128 KiB. The image's budget: 256 KiB of flash and 64 KiB of RAM (asserted below).
 *
 * The main stack has a region of its own at the top of SRAM, with its guard below it (the
 * firmware image's MPU region 0, no access; an MPU region is aligned to its size) and the fault
 * handlers' stack above it. The last 32 bytes of SRAM are outside every region: the backstops'
 * reset cause, which startup does not clear. .data is copied from flash by startup. */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 64K
  STACK (rw)  : ORIGIN = 0x20010000, LENGTH = 64K - 32
  CCM   (rw)  : ORIGIN = 0x10000000, LENGTH = 64K
}
__exo_reset_cause = 0x20020000 - 32;

PROVIDE(__exo_stack_size = 32K);
/* The budgets: the firmware image sets 256 KiB and 64 KiB (CMakeLists.txt); test images may use
 * the part's whole SRAM. */
PROVIDE(__exo_flash_budget = 1M);
PROVIDE(__exo_ram_budget = 128K - 32);

SECTIONS
{
  /* The Cortex-M table (system exceptions, interrupts 0-31), then the part's interrupts 32-81. */
  .isr_vector : { KEEP(*(.isr_vector)) KEEP(*(.isr_vector.*)) } > FLASH

  .text :
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > FLASH

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx : { __exidx_start = .; *(.ARM.exidx* .gnu.linkonce.armexidx.*) __exidx_end = .; } > FLASH

  .init_array :
  {
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  .data :
  {
    . = ALIGN(4);
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) :
  {
    . = ALIGN(4);
    __bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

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
  } > STACK

  __exo_flash_used = LOADADDR(.data) + SIZEOF(.data) - ORIGIN(FLASH);
  ASSERT(__exo_flash_used <= __exo_flash_budget, "image over its flash budget")
  ASSERT(__bss_end - ORIGIN(RAM) + __fault_stack_top - ORIGIN(STACK) <= __exo_ram_budget,
         "image over its RAM budget")

  /DISCARD/ : { *(.fini_array*) *(.dtors*) *(.heap_is_forbidden_in_firmware) }
}
