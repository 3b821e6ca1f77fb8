/* Linker script of the embedded check (issue 29): QEMU's mps2-an386 (Cortex-M4), everything
   in the 4 MB SSRAM at 0x00000000 that QEMU loads the ELF into. newlib's rdimon start-up code
   (rdimon-crt0.o, _start) zeroes .bss but does not copy .data: .data is linked at its load
   address (one region, no AT>), so nothing needs copying. The stack is at the top of the RAM
   (rdimon's _start takes its stack and heap from the semihosting call SYS_HEAPINFO and falls
   back to __stack). */
MEMORY
{
  RAM (rwx) : ORIGIN = 0x00000000, LENGTH = 4M
}
ENTRY(Reset_Handler)
SECTIONS
{
  .vectors : { KEEP(*(.vectors)) } > RAM
  .text :
  {
    *(.text .text.* .gnu.linkonce.t.*)
    KEEP(*(.init))
    KEEP(*(.fini))
    *(.rodata .rodata.* .gnu.linkonce.r.*)
    . = ALIGN(4);
  } > RAM
  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > RAM
  .ARM.exidx :
  {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > RAM
  .preinit_array :
  {
    PROVIDE_HIDDEN(__preinit_array_start = .);
    KEEP(*(.preinit_array))
    PROVIDE_HIDDEN(__preinit_array_end = .);
  } > RAM
  .init_array :
  {
    PROVIDE_HIDDEN(__init_array_start = .);
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    PROVIDE_HIDDEN(__init_array_end = .);
  } > RAM
  .fini_array :
  {
    PROVIDE_HIDDEN(__fini_array_start = .);
    KEEP(*(SORT(.fini_array.*)))
    KEEP(*(.fini_array))
    PROVIDE_HIDDEN(__fini_array_end = .);
  } > RAM
  .data :
  {
    . = ALIGN(8);
    *(.data .data.* .gnu.linkonce.d.*)
    . = ALIGN(8);
  } > RAM
  .bss (NOLOAD) :
  {
    . = ALIGN(8);
    __bss_start__ = .;
    *(.bss .bss.* .gnu.linkonce.b.*)
    *(COMMON)
    . = ALIGN(8);
    __bss_end__ = .;
  } > RAM
  . = ALIGN(8);
  end = .;
  __end__ = .;
  PROVIDE(_end = .);
  __stack = ORIGIN(RAM) + LENGTH(RAM);
  __StackTop = __stack;
}
