/* Memory map for the example firmware. Regions are those of an STM32F405 (Crazyflie 2.x,
 * Pixhawk-class FMU: 1 MiB flash, 128 KiB SRAM + 64 KiB CCM = 192 KiB) placed at the
 * addresses of QEMU's mps2-an386 (code memory at 0x0, SSRAM2/3 at 0x20000000), so an
 * image that links here fits the real part and runs unchanged in qemu-system-arm. The
 * per-image budgets (2x64 actor <= 32 KiB flash, 2x256 <= 128 KiB) are tighter than the
 * region and are checked by tests/cross (check_budget.cmake), not by the linker. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 1024K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 192K
}

ENTRY(Reset_Handler)

/* Stack reserve; the firmware paints it and reports the high-water mark. */
_stack_size = 16K;

SECTIONS
{
  .isr_vector : ALIGN(4)
  {
    KEEP(*(.isr_vector))
  } > FLASH

  .text : ALIGN(4)
  {
    *(.text .text.*)
    *(.glue_7 .glue_7t .vfp11_veneer .v4_bx)
    KEEP(*(.init)) KEEP(*(.fini))
  } > FLASH

  /* The embedded .qw gets its own section so the size report can show weights apart from
   * code (size -A). It is read in place by the core (zero-copy), never copied to RAM. */
  .weights : ALIGN(4)
  {
    KEEP(*(.weights))
  } > FLASH

  .rodata : ALIGN(4)
  {
    *(.rodata .rodata.*)
    . = ALIGN(4);
    __preinit_array_start = .;
    KEEP(*(.preinit_array))
    __preinit_array_end = .;
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

  _sidata = LOADADDR(.data);
  .data : ALIGN(4)
  {
    _sdata = .;
    *(.data .data.*)
    . = ALIGN(4);
    _edata = .;
  } > RAM AT > FLASH

  .bss (NOLOAD) : ALIGN(4)
  {
    _sbss = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    _ebss = .;
  } > RAM

  /* Benchmark-only state (a second copy of the actor for the bare-inference timing). Its
   * own section so the RAM figure of the deployable part (.data + .bss) excludes it. */
  .bench_bss (NOLOAD) : ALIGN(4)
  {
    _sbench = .;
    *(.bench_bss .bench_bss.*)
    . = ALIGN(4);
    _ebench = .;
  } > RAM

  .stack (NOLOAD) : ALIGN(8)
  {
    _sstack = .;
    . = . + _stack_size;
    . = ALIGN(8);
    _estack = .;
  } > RAM

  /DISCARD/ : { *(.ARM.attributes.discard) }
}
