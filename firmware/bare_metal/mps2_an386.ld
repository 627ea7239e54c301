/* mps2-an386 (Cortex-M4): 4 MiB SSRAM1 at 0 for code, 4 MiB SSRAM2/3 at 0x20000000 for data.
   No heap region and no _sbrk: anything that calls malloc fails to link. */
MEMORY
{
  CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  DATA (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}
ENTRY(Reset_Handler)
SECTIONS
{
  .text : {
    KEEP(*(.vectors))
    *(.text*)
    *(.rodata*)
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > CODE
  .ARM.exidx : { *(.ARM.exidx*) } > CODE
  __data_load__ = ALIGN(4);
  .data : AT(__data_load__) {
    __data_start__ = .;
    *(.data*)
    . = ALIGN(4);
    __data_end__ = .;
  } > DATA
  .bss (NOLOAD) : {
    __bss_start__ = .;
    *(.bss*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end__ = .;
  } > DATA
  __stack_top__ = ORIGIN(DATA) + LENGTH(DATA);
}
