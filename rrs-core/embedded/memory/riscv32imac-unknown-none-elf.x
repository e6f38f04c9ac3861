/* QEMU's RISC-V `virt` board with `-bios none`: the hart starts at the base of DRAM
   (0x80000000), where the image is loaded. The image and the data are in DRAM; FLASH and RAM are
   sized as a small part's (riscv-rt's region names below). */
MEMORY
{
  FLASH : ORIGIN = 0x80000000, LENGTH = 256K
  RAM   : ORIGIN = 0x80040000, LENGTH = 64K
}
REGION_ALIAS("REGION_TEXT", FLASH);
REGION_ALIAS("REGION_RODATA", FLASH);
REGION_ALIAS("REGION_DATA", RAM);
REGION_ALIAS("REGION_BSS", RAM);
REGION_ALIAS("REGION_HEAP", RAM);
REGION_ALIAS("REGION_STACK", RAM);
