/* Arm MPS2 FPGA image AN505 (Cortex-M33 with FPU, TrustZone), QEMU machine `mps2-an505`: the core
   boots in the secure state from the secure alias of ZBT SSRAM1 (0x10000000, the reset vector
   table's address) and uses the secure alias of ZBT SSRAM2 (0x28000000) for data (QEMU
   hw/arm/mps2-tz.c). FLASH is RAM here, sized as a small part's flash. */
MEMORY
{
  FLASH : ORIGIN = 0x10000000, LENGTH = 256K
  RAM   : ORIGIN = 0x28000000, LENGTH = 64K
}
