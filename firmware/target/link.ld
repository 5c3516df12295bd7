/* Memory layout for the QEMU mps2-an385 machine (Cortex-M3): its ZBT SSRAM1
 * at 0x00000000 stands in for flash (QEMU loads the ELF there and the core
 * fetches the vector table from address 0), SSRAM2/3 at 0x20000000 is the
 * data RAM. Only 1 MiB of each is claimed: the scenario runner needs far less,
 * and a small region makes a runaway image fail at link time. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 1M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 1M
}

ENTRY(Reset_Handler)

/* The stack sits at the top of RAM and grows down towards the heap-less bss. */
__stack_top = ORIGIN(RAM) + LENGTH(RAM);

SECTIONS
{
  .text :
  {
    KEEP(*(.vectors))
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
    . = ALIGN(4);
  } > FLASH

  /* Unwind tables: nothing throws, but libgcc's soft-float objects carry them. */
  .ARM.exidx :
  {
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
  } > FLASH

  __data_load = LOADADDR(.data);
  .data :
  {
    . = ALIGN(4);
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH

  .bss (NOLOAD) :
  {
    . = ALIGN(4);
    __bss_start = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  /* Static destructors never run: the image ends with a semihosting exit. */
  /DISCARD/ : { *(.fini_array*) }
}
