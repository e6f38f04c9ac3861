/* Arm MPS2 FPGA images AN386 (Cortex-M4F) and AN500 (Cortex-M7), QEMU machines `mps2-an386` and
   `mps2-an500`: ZBT SSRAM1 (4 MiB at 0) holds the image, ZBT SSRAM 2&3 (4 MiB) the data; the
   same map on both (QEMU hw/arm/mps2.c). FLASH is RAM here, sized as a small part's flash. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 256K
  RAM   : ORIGIN = 0x20000000, LENGTH = 64K
}
