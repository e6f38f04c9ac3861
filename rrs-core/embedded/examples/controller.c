/*
 * A firmware controller that shapes its reward, in C through the C API (rrs-capi/include/rrs.h):
 * the C twin of controller.rs. Copy this to start.
 *
 * A 1 kHz control loop paced by SysTick reads a reward from a sensor, shapes it in Q16.16
 * (rrs_q16_*: all-time statistics, the C API's, and the paper's adaptive alpha) and hands the
 * shaped value to the rest of the controller. A bad sample (the sensor's NaN, or a reading
 * outside Q16.16's range) is reported and skipped; every call's error code is checked.
 *
 * Output: one line per tick on stdout (semihosting), which the test command checks against the
 * f64 reference (host/src/controller.rs). Built and run by rrs-core/embedded/run-controller for
 * QEMU's mps2-an386 (Cortex-M4F) with the startup and linker script of rrs-capi's C test.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>

#include "rrs.h"

#define CLOCK_HZ 25000000u /* mps2-an386 core clock */
#define RATE_HZ 1000u
#define TICKS 300u

/* SysTick (ARMv7-M system control space). */
#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define SYST_CSR_ENABLE 1u
#define SYST_CSR_CLKSOURCE_CORE 4u
#define SYST_CSR_COUNTFLAG (1u << 16)

enum sensor_fault { SENSOR_OK = 0, SENSOR_NAN, SENSOR_RANGE };

/* Stand-in for the real sensor: the same stream as controller.rs (uniform in [-1, 3) plus a
 * slow drift, NaN at ticks 50, 147 and 244, a saturated 1e6 at tick 150). */
static uint32_t lcg = 1;
static float sensor_read(uint32_t tick) {
    lcg = lcg * 1664525u + 1013904223u;
    float noise = (float)(lcg >> 8) * (1.0f / 4194304.0f) - 1.0f;
    if (tick == 150) return 1.0e6f;
    if (tick % 97 == 50) return NAN;
    return noise + (float)tick * (1.0f / 128.0f);
}

/* The sensed value in Q16.16, rounded to nearest (ties to even, the default rounding mode). */
static enum sensor_fault to_q16(float x, int32_t *out) {
    if (isnan(x) || isinf(x)) return SENSOR_NAN;
    float scaled = x * 65536.0f;
    if (!(scaled >= -2147483648.0f && scaled < 2147483648.0f)) return SENSOR_RANGE;
    *out = (int32_t)lrintf(scaled);
    return SENSOR_OK;
}

/* Blocks until the next SysTick period; returns 1 when it had already ended (an overrun). */
static int wait_for_tick(void) {
    if (SYST_CSR & SYST_CSR_COUNTFLAG) return 1;
    while (!(SYST_CSR & SYST_CSR_COUNTFLAG)) {
    }
    return 0;
}

static void actuate(int32_t shaped) { (void)shaped; }

int main(void) {
    /* The shaper's state: caller-provided memory, no allocation. */
    static _Alignas(RRS_STATE_ALIGN) unsigned char state[RRS_STATE_SIZE];
    rrs_config config;
    int32_t rc = rrs_config_default(&config);
    config.alpha_mode = RRS_ALPHA_ADAPTIVE;
    config.window = 50;
    config.alpha_min = 0.5f;
    config.alpha_max = 1.0f;
    if (rc == RRS_OK) rc = rrs_q16_init(state, sizeof state, &config);
    if (rc != RRS_OK) {
        printf("shaper configuration refused: code %ld\n", (long)rc);
        return 1;
    }
    printf("controller Q16.16 all-time state %u bytes\n", (unsigned)RRS_STATE_SIZE);

    SYST_RVR = CLOCK_HZ / RATE_HZ - 1;
    SYST_CVR = 0;
    SYST_CSR = SYST_CSR_ENABLE | SYST_CSR_CLKSOURCE_CORE;

    uint32_t faults = 0, overruns = 0;
    for (uint32_t tick = 0; tick < TICKS; tick++) {
        overruns += (uint32_t)wait_for_tick();
        int32_t reward;
        enum sensor_fault fault = to_q16(sensor_read(tick), &reward);
        if (fault != SENSOR_OK) {
            faults++;
            printf("tick %lu fault %s\n", (unsigned long)tick, fault == SENSOR_NAN ? "nan" : "range");
            continue;
        }
        int32_t shaped, alpha;
        rc = rrs_q16_step(state, reward, &shaped);
        if (rc == RRS_OK) rc = rrs_q16_alpha(state, &alpha);
        if (rc != RRS_OK) {
            printf("tick %lu error code %ld\n", (unsigned long)tick, (long)rc);
            continue;
        }
        actuate(shaped);
        printf("tick %lu reward %08lx shaped %08lx alpha %08lx\n", (unsigned long)tick,
               (unsigned long)(uint32_t)reward, (unsigned long)(uint32_t)shaped,
               (unsigned long)(uint32_t)alpha);
    }
    printf("done ticks %lu faults %lu overruns %lu\n", (unsigned long)TICKS, (unsigned long)faults,
           (unsigned long)overruns);
    return 0;
}
