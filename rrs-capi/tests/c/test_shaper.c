/*
 * C test of librrs_capi: shapes a reward stream with the float and the Q16.16 shaper and
 * compares every value with an f64 reference of the algorithm computed here, independently
 * of the Rust code (docs/algorithm.md §2, §3, §4 and §6: all-time statistics, scale max_D
 * with the max_D <= 0 guard, f_alpha(x) = sigmoid(alpha x) softplus(alpha x) / alpha, the
 * adaptive alpha rule).
 * Also checks the error codes. Prints one line per check and "c: N passed, M failed", and a
 * checksum of every shaped value's bits (FNV-1a), which must be the same on every target.
 *
 * Host:  gcc -std=c11 -Wall -Wextra -Werror -I include tests/c/test_shaper.c librrs_capi.a -lm
 * Cross: the same file with arm-none-eabi-gcc against the thumbv7em-none-eabihf library
 *        (run-c-tests), to prove that it links.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "rrs.h"

#define STEPS 2000
#define WINDOW 50

static int passed, failed;

/* FNV-1a over the bits of every shaped value: equal on every target that computes the same. */
static uint32_t shaped_hash = 2166136261u;
static void hash_bits(uint32_t w) {
    for (int i = 0; i < 4; i++) shaped_hash = (shaped_hash ^ ((w >> (8 * i)) & 0xffu)) * 16777619u;
}

static void check(int ok, const char *what) {
    if (ok) {
        passed++;
        printf("ok   %s\n", what);
    } else {
        failed++;
        printf("FAIL %s\n", what);
    }
}

/* Deterministic rewards: an LCG mapped to [-1.5, 2.5), a few larger outliers. */
static uint32_t lcg_state = 12345u;
static double next_reward(void) {
    lcg_state = lcg_state * 1664525u + 1013904223u;
    double u = (double)(lcg_state >> 8) / 16777216.0;
    return (lcg_state & 0x3f) == 0 ? 10.0 * u - 3.0 : 4.0 * u - 1.5;
}

/* ---- the f64 reference ---- */
static double g(double u) {
    double e = exp(-fabs(u));
    double softplus = (u > 0.0 ? u : 0.0) + log1p(e);
    double sigmoid = u >= 0.0 ? 1.0 / (1.0 + e) : e / (1.0 + e);
    return sigmoid * softplus;
}

struct reference {
    double n, mean, m2, min, max; /* Welford, all-time */
    double alpha, xi;
    unsigned steps;
    double alpha_min, alpha_max, eps;
};

static void ref_init(struct reference *r, double alpha_min, double alpha_max, double eps) {
    memset(r, 0, sizeof *r);
    r->min = INFINITY;
    r->max = -INFINITY;
    r->alpha = alpha_max;
    r->alpha_min = alpha_min;
    r->alpha_max = alpha_max;
    r->eps = eps;
}

/* Observe x, then shape it: the order of docs/algorithm.md §7. */
static double ref_step(struct reference *r, double x) {
    r->n += 1.0;
    double d = x - r->mean;
    r->mean += d / r->n;
    r->m2 += d * (x - r->mean);
    if (x < r->min) r->min = x;
    if (x > r->max) r->max = x;
    double std = sqrt(r->m2 / r->n);
    if (std > 0.0) r->xi += 1.0 / std;
    if (++r->steps == WINDOW) {
        r->alpha = r->alpha_min + (r->alpha_max - r->alpha_min) / (1.0 + exp(-r->xi / WINDOW));
        r->xi = 0.0;
        r->steps = 0;
    }
    double scale = r->max > 0.0 ? r->max : fmax(fabs(r->min), fabs(r->max));
    if (scale < r->eps) scale = r->eps;
    return g(r->alpha * (x - r->mean) / scale) / r->alpha;
}

/* State memory, as firmware would declare it. */
static _Alignas(RRS_STATE_ALIGN) unsigned char state[RRS_STATE_SIZE];

static void test_float(unsigned activation, const char *name) {
    rrs_config c;
    rrs_config_default(&c);
    c.window = WINDOW;
    c.activation = activation;
    check(rrs_f32_init(state, sizeof state, &c) == RRS_OK, name);
    struct reference ref;
    ref_init(&ref, 0.5, 1.0, 1e-8);
    lcg_state = 12345u;
    double max_err = 0.0;
    int ok = 1;
    for (int t = 0; t < STEPS; t++) {
        float r = (float)next_reward();
        float y;
        double want = ref_step(&ref, (double)r);
        if (rrs_f32_step(state, r, &y) != RRS_OK) { ok = 0; break; }
        uint32_t bits;
        memcpy(&bits, &y, sizeof bits);
        hash_bits(bits);
        double err = fabs((double)y - want);
        if (err > max_err) max_err = err;
        /* f32 rounding of statistics and activation: well below 1e-5 on this stream. */
        if (err > 1e-5 + 1e-5 * fabs(want) || !(y > 0.0f)) {
            printf("     step %d: %.9g vs reference %.9g\n", t, (double)y, want);
            ok = 0;
            break;
        }
    }
    float alpha;
    rrs_f32_alpha(state, &alpha);
    printf("     %s: max |error| %.3g over %d steps, alpha %.6f (reference %.6f)\n", name, max_err, STEPS,
           (double)alpha, ref.alpha);
    check(ok && fabs((double)alpha - ref.alpha) < 1e-6, "float shaper matches the f64 reference");
}

static void test_q16(void) {
    rrs_config c;
    rrs_config_default(&c);
    c.window = WINDOW;
    check(rrs_q16_init(state, sizeof state, &c) == RRS_OK, "q16 init");
    struct reference ref;
    /* Q16.16 rounds the configuration: 0.5 and 1.0 are exact; eps is one LSB. */
    ref_init(&ref, 0.5, 1.0, 1.0 / 65536.0);
    lcg_state = 12345u;
    double max_err = 0.0;
    int ok = 1;
    for (int t = 0; t < STEPS; t++) {
        int32_t r = (int32_t)lrint(next_reward() * 65536.0);
        int32_t y;
        double want = ref_step(&ref, r / 65536.0);
        if (rrs_q16_step(state, r, &y) != RRS_OK) { ok = 0; break; }
        hash_bits((uint32_t)y);
        double err = fabs(y / 65536.0 - want);
        if (err > max_err) max_err = err;
        /* One LSB of statistics and a 2-LSB activation, propagated: 8 LSB covers it. */
        if (err > 8.0 / 65536.0 || y < 1) {
            printf("     step %d: %.9g vs reference %.9g\n", t, y / 65536.0, want);
            ok = 0;
            break;
        }
    }
    int32_t alpha;
    rrs_q16_alpha(state, &alpha);
    printf("     q16: max |error| %.3g (%.2f LSB) over %d steps, alpha %.6f (reference %.6f)\n", max_err,
           max_err * 65536.0, STEPS, alpha / 65536.0, ref.alpha);
    check(ok && fabs(alpha / 65536.0 - ref.alpha) < 4.0 / 65536.0, "q16 shaper matches the f64 reference");

    int32_t batch[3] = {0, 65536, -65536};
    int32_t expect[3];
    for (int i = 0; i < 3; i++) rrs_q16_shape(state, batch[i], &expect[i]);
    check(rrs_q16_shape_batch(state, batch, 3) == RRS_OK && memcmp(batch, expect, sizeof batch) == 0,
          "q16 shape_batch equals shape");
}

static void test_errors(void) {
    rrs_config c;
    rrs_config_default(&c);
    float y = 0.0f;
    check(rrs_f32_init(state, RRS_STATE_SIZE - 1, &c) == RRS_ERR_SIZE, "too little memory: RRS_ERR_SIZE");
    check(rrs_f32_init(state + 4, RRS_STATE_SIZE, &c) == RRS_ERR_ALIGN, "misaligned memory: RRS_ERR_ALIGN");
    check(rrs_f32_init(NULL, RRS_STATE_SIZE, &c) == RRS_ERR_NULL, "NULL memory: RRS_ERR_NULL");
    memset(state, 0, sizeof state);
    check(rrs_f32_observe(state, 1.0f) == RRS_ERR_UNINIT, "zeroed memory: RRS_ERR_UNINIT");
    c.alpha_min = 2.0f;
    check(rrs_f32_init(state, sizeof state, &c) == RRS_ERR_CONFIG, "alpha_min > alpha_max: RRS_ERR_CONFIG");
    rrs_config_default(&c);
    c.activation = RRS_ACTIVATION_EXACT;
    check(rrs_q16_init(state, sizeof state, &c) == RRS_ERR_CONFIG, "exact activation in Q16.16: RRS_ERR_CONFIG");
    rrs_config_default(&c);
    check(rrs_f32_init(state, sizeof state, &c) == RRS_OK, "f32 init");
    check(rrs_f32_shape(state, 1.0f, &y) == RRS_ERR_EMPTY, "shape before observe: RRS_ERR_EMPTY");
    check(rrs_f32_observe(state, NAN) == RRS_ERR_NON_FINITE, "NaN: RRS_ERR_NON_FINITE");
    check(rrs_q16_observe(state, 0) == RRS_ERR_UNINIT, "float state used as Q16.16: RRS_ERR_UNINIT");
    uint64_t n = 99;
    check(rrs_f32_count(state, &n) == RRS_OK && n == 0, "rejected rewards are not counted");

    /* Issue 17: damaged state, batch arguments, non-finite results, the same rules for both formats. */
    check(rrs_f32_observe(state, 2e38f) == RRS_OK, "2e38 alone is observed");
    check(rrs_f32_observe(state, -2e38f) == RRS_ERR_RANGE, "-2e38 after 2e38: RRS_ERR_RANGE");
    check(rrs_f32_shape(state, 1.0f, &y) == RRS_OK && isfinite(y), "the statistics stay finite");
    float batch[2] = {1.0f, 2.0f};
    check(rrs_f32_shape_batch(state, (float *)(void *)(state + 16), 2) == RRS_ERR_OVERLAP,
          "a batch inside the state: RRS_ERR_OVERLAP");
    check(rrs_f32_shape(state, 1.0f, (float *)(void *)(state + 8)) == RRS_ERR_OVERLAP,
          "an output inside the state: RRS_ERR_OVERLAP");
    check(rrs_f32_shape_batch(state, batch, SIZE_MAX) == RRS_ERR_SIZE, "n = SIZE_MAX: RRS_ERR_SIZE");
    check(rrs_f32_shape_batch(state, batch, 2) == RRS_OK && isfinite(batch[0]), "a batch beside it is shaped");
    state[20] ^= 1;
    check(rrs_f32_observe(state, 1.0f) == RRS_ERR_CORRUPT, "a flipped configuration bit: RRS_ERR_CORRUPT");
    check(rrs_f32_reset(state) == RRS_ERR_CORRUPT, "a damaged state is not reset");
    state[20] ^= 1;
    check(rrs_f32_reset(state) == RRS_OK, "the restored state is usable");
    rrs_config_default(&c);
    c.alpha_mode = RRS_ALPHA_FIXED;
    c.alpha = 1e-40f;
    check(rrs_f32_init(state, sizeof state, &c) == RRS_ERR_CONFIG && rrs_q16_init(state, sizeof state, &c) == RRS_ERR_CONFIG,
          "alpha 1e-40: RRS_ERR_CONFIG in both formats");
    rrs_config_default(&c);
    c.eps = INFINITY;
    check(rrs_f32_init(state, sizeof state, &c) == RRS_ERR_CONFIG && rrs_q16_init(state, sizeof state, &c) == RRS_ERR_CONFIG,
          "eps +inf: RRS_ERR_CONFIG in both formats");
}

int main(void) {
    test_float(RRS_ACTIVATION_DEFAULT, "f32 exact");
    test_float(RRS_ACTIVATION_RATIONAL, "f32 rational");
    test_q16();
    test_errors();
    printf("c: shaped values checksum %08lx\n", (unsigned long)shaped_hash);
    printf("c: %d passed, %d failed\n", passed, failed);
    return failed == 0 ? 0 : 1;
}
