/* QEMU's mps2-an500 (Cortex-M7): 4 MiB ZBT SSRAM1 at 0x0 holds code and the vector table
   (the board boots from it), 4 MiB ZBT SSRAM2/3 at 0x20000000 holds data and the stack.
   .data (with picolibc's thread-local .tdata) is copied from its load address in CODE at
   reset, as on a board with flash. No heap: the script defines no heap symbols and the
   firmware no sbrk, so anything that calls malloc fails to link. */
ENTRY(Reset_Handler)

MEMORY
{
  CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

STACK_SIZE = 32K;

SECTIONS
{
  .isr_vector : ALIGN(128)
  {
    KEEP(*(.isr_vector))
  } > CODE

  .text :
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > CODE

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > CODE
  .ARM.exidx :
  {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > CODE

  .init_array : ALIGN(4)
  {
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > CODE

  .data : ALIGN(8)
  {
    __data_start__ = .;
    *(.data .data.*)
    . = ALIGN(8);
  } > RAM AT > CODE
  __data_load__ = LOADADDR(.data);

  /* picolibc keeps errno thread-local: one TLS block, .tdata then .tbss, registered with
     _set_tls() at reset. On ARM the thread pointer sits a TCB (8 bytes, or the TLS
     alignment if larger) below the block. */
  .tdata : ALIGN(8)
  {
    __tls_base = .;
    *(.tdata .tdata.*)
    . = ALIGN(4);
    __data_end__ = .;
  } > RAM AT > CODE

  .tbss (NOLOAD) : ALIGN(4)
  {
    __bss_start__ = .;
    *(.tbss .tbss.*)
    *(.tcommon)
  } > RAM
  __arm32_tls_tcb_offset = MAX(8, MAX(ALIGNOF(.tdata), ALIGNOF(.tbss)));
  /* ld does not advance the location counter over a .tbss section; reserve its bytes. */
  .tbss_space (NOLOAD) :
  {
    . = ADDR(.tbss) + SIZEOF(.tbss);
  } > RAM

  .bss (NOLOAD) : ALIGN(4)
  {
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end__ = .;
  } > RAM

  /* The stack gets its own region so the high-water mark can be measured by painting it. */
  .stack (NOLOAD) : ALIGN(8)
  {
    __stack_limit__ = .;
    . += STACK_SIZE;
    . = ALIGN(8);
    __stack_top__ = .;
  } > RAM

  /DISCARD/ : { *(.note.GNU-stack) }
}
