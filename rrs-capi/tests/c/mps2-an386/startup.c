/*
 * Minimal startup for the C test on QEMU's mps2-an386 (Cortex-M4F): vector table, FPU on,
 * .bss cleared, main() (no constructors: C), and semihosting for output (_write) and the exit status (SYS_EXIT_EXTENDED).
 * Everything is loaded into RAM by QEMU (see mps2-an386.ld), so .data needs no copy.
 * Build: see rrs-capi/run-c-tests. Run: qemu-system-arm -M mps2-an386 -nographic
 *        -semihosting-config enable=on,target=native -kernel test_shaper-an386.elf
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

int main(void);
extern uint32_t __bss_start__, __bss_end__, __stack_top;

static int semihosting(int op, void *arg) {
    register int r0 __asm__("r0") = op;
    register void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

__attribute__((noreturn)) void _exit(int status) {
    uint32_t block[2] = {0x20026u /* ADP_Stopped_ApplicationExit */, (uint32_t)status};
    semihosting(0x20 /* SYS_EXIT_EXTENDED */, block);
    for (;;) {
    }
}

/* stdout and stderr both go to the host's console (":tt", opened for writing). */
int _write(int fd, const char *buf, int len) {
    static int console = -1;
    (void)fd;
    if (console < 0) {
        uint32_t open[3] = {(uint32_t)":tt", 4 /* "w" */, 3};
        console = semihosting(0x01 /* SYS_OPEN */, open);
    }
    uint32_t block[3] = {(uint32_t)console, (uint32_t)buf, (uint32_t)len};
    return len - semihosting(0x05 /* SYS_WRITE */, block);
}

/* exit() runs newlib's destructor list, whose _fini the C runtime files would bring. */
void _fini(void) {}

/* The library's weak rrs_panic_hook is kept: a panic would end in a HardFault, reported here. */
static void fault(void) {
    static const char msg[] = "HardFault\n";
    _write(2, msg, sizeof msg - 1);
    _exit(70);
}

__attribute__((noreturn)) void reset(void) {
    /* CPACR: full access to CP10 and CP11 (the FPU), before any float instruction. */
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20;
    __asm__ volatile("dsb\n\tisb");
    for (uint32_t *p = &__bss_start__; p < &__bss_end__; p++) *p = 0;
    exit(main()); /* flushes stdout, then _exit */
}

__attribute__((section(".vectors"), used)) static void (*const vectors[16])(void) = {
    (void (*)(void))&__stack_top, reset, fault, fault, fault, fault, fault, 0, 0, 0, 0, fault, fault, 0, fault, fault,
};
