//! Integer kernels of `I16F16` for 32-bit cores without a divide instruction or a 64-bit
//! multiply (Cortex-M0): every operation here is 32-bit, or a 32 x 32 -> 64-bit product, or one
//! small shift-and-subtract division routine that exists once in the binary.
//!
//! * [`div_digit`]: `(hi * 2^32 + lo) / d` for `hi < d`, the one division; on 64-bit hosts the
//!   native one. Longer divisions are chains of it (32-bit digits, schoolbook).
//! * The statistics (`ExactMoments32`, `ExactSum64`): Euclidean division of an `i64` by the
//!   count, the exact variance from a 96-bit sum of squares, and a bit-by-bit integer root.
//! * The activation: `e^-|u|` as a `Q2.30` mantissa and a power of two (so that its relative
//!   precision does not degrade far out), `ln(1 + e)` and `1 / (1 + e)` in `Q2.30`, products
//!   of 32 x 32 -> 64 bits; the result is assembled in `Q32.32` and rounded once. `I32F32`'s
//!   activation uses the same pieces and keeps the `Q32.32` result.
//!
//! Every function here is tested against the wide or generic operation it replaces (below and
//! in `tests/activation.rs`).

use crate::coefficients::{ATANH_POS, EXP2_POS, LOG1M_POS};

/// `(hi * 2^32 + lo) / d` and the remainder, for `hi < d` (so that the quotient fits in 32
/// bits; `d > 0` follows). Cores without a divide instruction (Cortex-M0, cfg `rrs_soft_div`
/// from the build script) shift and subtract, a few dozen bytes of code where the compiler's
/// 64-bit division is about 1 KiB; other 32-bit cores divide by 16-bit digits with their 32-bit
/// divide instruction; 64-bit hosts use the native division.
#[cfg_attr(target_pointer_width = "32", inline(never))]
#[cfg_attr(not(target_pointer_width = "32"), inline)]
pub(crate) fn div_digit(hi: u32, lo: u32, d: u32) -> (u32, u32) {
    if hi == 0 && lo < d {
        return (0, lo);
    }
    if cfg!(rrs_soft_div) {
        div_digit_serial(hi, lo, d)
    } else if cfg!(target_pointer_width = "32") {
        div_digit_hw(hi, lo, d)
    } else {
        let n = (u64::from(hi) << 32) | u64::from(lo);
        let d = u64::from(d.max(1));
        ((n / d) as u32, (n % d) as u32)
    }
}

/// [`div_digit`] by shift and subtract, one quotient bit per step (the version for cores
/// without a divide instruction; tested on every host).
#[inline]
pub(crate) fn div_digit_serial(hi: u32, lo: u32, d: u32) -> (u32, u32) {
    // Only the quotient's significant bits, to the byte: when `num >> k < d` the quotient has
    // at most k bits, the bits of num above the lowest k start as the partial remainder and k
    // steps remain (k = 16, 24 or 32), where 32 were taken before (a 13-bit quotient takes 16;
    // the fixed-point quotients here have 16 bits or more). Constant shifts only: no count of
    // leading zeros, no 64-bit shift routine on the Cortex-M0.
    let num = (u64::from(hi) << 32) | u64::from(lo);
    let d64 = u64::from(d);
    let (k, mut r, mut n) = if num >> 16 < d64 {
        (16, (num >> 16) as u32, lo << 16)
    } else if num >> 24 < d64 {
        (24, (num >> 24) as u32, lo << 8)
    } else {
        (32, hi, lo)
    };
    for _ in 0..k {
        // r < d <= 2^32 - 1, so 2r + bit < 2^33: `carry` is the 33rd bit.
        let carry = r >> 31;
        r = (r << 1) | (n >> 31);
        n <<= 1;
        if carry != 0 || r >= d {
            r = r.wrapping_sub(d);
            n |= 1;
        }
    }
    (n, r)
}

/// [`div_digit`] by Knuth's algorithm D with 16-bit digits and 32-bit divisions
/// ([`knuth::div_2by1`](crate::knuth::div_2by1)), for cores with a 32-bit divide instruction
/// (tested on every host).
#[inline]
pub(crate) fn div_digit_hw(u1: u32, u0: u32, v: u32) -> (u32, u32) {
    crate::knuth::div_2by1(u1, u0, v.max(1))
}

/// `(n / d, n % d)` for `d > 0`: two 32-bit digits on 32-bit cores, one native division on
/// 64-bit hosts.
#[inline]
pub(crate) fn div_u64(n: u64, d: u32) -> (u64, u32) {
    if cfg!(target_pointer_width = "32") {
        div_u64_digits(n, d)
    } else {
        let d = u64::from(d.max(1));
        (n / d, (n % d) as u32)
    }
}

/// [`div_u64`] by two 32-bit digits of [`div_digit`] (32-bit cores; tested on every host).
#[inline]
pub(crate) fn div_u64_digits(n: u64, d: u32) -> (u64, u32) {
    let (q1, r) = div_digit(0, (n >> 32) as u32, d);
    let (q0, r) = div_digit(r, n as u32, d);
    ((u64::from(q1) << 32) | u64::from(q0), r)
}

/// `(a.div_euclid(n), a.rem_euclid(n))` for `n > 0`.
#[inline]
pub(crate) fn div_euclid(a: i64, n: u32) -> (i64, u32) {
    let (q, r) = div_u64(a.unsigned_abs(), n);
    if a >= 0 {
        (q as i64, r)
    } else if r == 0 {
        ((q as i64).wrapping_neg(), 0)
    } else {
        ((q as i64).wrapping_neg().wrapping_sub(1), n - r)
    }
}

/// `a / n` rounded to nearest, ties up, for `n > 0`.
#[inline]
pub(crate) fn div_round(a: i64, n: u32) -> i64 {
    let (q, r) = div_euclid(a, n);
    // 2r >= n without overflowing u32.
    if r >= n - r { q + 1 } else { q }
}

/// `floor(sqrt(v))`: on hosts with a hardware square root from it ([`isqrt_float`]),
/// elsewhere by one Newton step from a 16-bit root ([`isqrt_newton`]). Equal results (tested).
#[inline]
pub(crate) fn isqrt(v: u64) -> u64 {
    if cfg!(rrs_hard_sqrt) { isqrt_float(v) } else { isqrt_newton(v) }
}

/// `floor(sqrt(v))` of a 32-bit value, bit by bit in 32-bit operations (16 rounds at most).
#[inline]
pub(crate) fn isqrt32(v: u32) -> u32 {
    let (mut rem, mut root) = (v, 0u32);
    let mut bit = 1u32 << 30;
    while bit > v {
        bit >>= 2;
    }
    while bit != 0 {
        if rem >= root + bit {
            rem -= root + bit;
            root = (root >> 1) + bit;
        } else {
            root >>= 1;
        }
        bit >>= 2;
    }
    root
}

/// `floor(sqrt(v))` for cores without a hardware root: `w = v 4^s` with its top word `t` in
/// `[2^30, 2^32)`, `r0 = (isqrt32(t) + 1) 2^16`, which is above `sqrt(w)` by less than `2^16`;
/// one integer Newton step `r1 = (r0 + floor(w / r0)) / 2` (one [`div_digit`]: `t < r0`) is then
/// at least `floor(sqrt(w))` (Newton from above never undershoots the floor) and above
/// `sqrt(w)` by at most `(r0 - sqrt w)^2 / (2 r0) < 1`; `r1 >> s` is the root of `v` or one
/// more, which one comparison of `r^2` with `v` settles. A division and 16 cheap rounds where
/// [`isqrt_bits`] takes 32 rounds of 64-bit operations.
#[inline]
pub(crate) fn isqrt_newton(v: u64) -> u64 {
    if v >> 32 == 0 {
        return u64::from(isqrt32(v as u32));
    }
    // w = v 4^s with w >= 2^62 (v >= 2^32): where counting leading zeros is a routine of its
    // own (Cortex-M0), by four constant shifts.
    let (w, s) = if cfg!(rrs_soft_div) {
        let (mut w, mut s) = (v, 0);
        if w >> 48 == 0 {
            (w, s) = (w << 16, 8);
        }
        if w >> 56 == 0 {
            (w, s) = (w << 8, s + 4);
        }
        if w >> 60 == 0 {
            (w, s) = (w << 4, s + 2);
        }
        if w >> 62 == 0 {
            (w, s) = (w << 2, s + 1);
        }
        (w, s)
    } else {
        let s = v.leading_zeros() / 2;
        (v << (2 * s), s)
    };
    let t = (w >> 32) as u32;
    let r16 = isqrt32(t);
    let r1 = if r16 == 0xffff {
        // r0 = 2^32: w / r0 is t itself.
        ((1u64 << 32) + u64::from(t)) >> 1
    } else {
        let r0 = (r16 + 1) << 16;
        let (q, _) = div_digit(t, w as u32, r0);
        (u64::from(r0) + u64::from(q)) >> 1
    };
    let r = r1 >> s;
    if r * r > v { r - 1 } else { r }
}

/// `floor(sqrt(v))` from the correctly rounded `f64` root, corrected to the exact floor: `v`
/// rounds to 53 bits and the root is within one of the floor, so one step each way suffices
/// (the loops run at most once). A few instructions where [`isqrt_bits`] takes 32 rounds.
#[inline]
pub(crate) fn isqrt_float(v: u64) -> u64 {
    let mut r = (libm::sqrt(v as f64) as u64).min(u64::from(u32::MAX));
    while r * r > v {
        r -= 1;
    }
    // (r + 1)^2 in 128 bits: r + 1 may be 2^32.
    while u128::from(r + 1) * u128::from(r + 1) <= u128::from(v) {
        r += 1;
    }
    r
}

/// `floor(sqrt(v))`, bit by bit in 64-bit operations (no division, no multiplication): the
/// former root of cores without an FPU, kept as a reference of the tests.
#[cfg(test)]
pub(crate) fn isqrt_bits(v: u64) -> u64 {
    let mut rem = v;
    let mut root = 0u64;
    let mut bit = 1u64 << 62;
    while bit > v {
        bit >>= 2;
    }
    while bit != 0 {
        if rem >= root + bit {
            rem -= root + bit;
            root = (root >> 1) + bit;
        } else {
            root >>= 1;
        }
        bit >>= 2;
    }
    root
}

/// `a * b` as a 64-bit product of 32-bit factors (one `__aeabi_lmul` on a Cortex-M0).
#[inline]
fn mul(a: u32, b: u32) -> u64 {
    u64::from(a) * u64::from(b)
}

/// `v >> sh`, 0 for `sh >= 64`.
#[inline]
fn shr(v: u64, sh: u32) -> u64 {
    v.checked_shr(sh).unwrap_or(0)
}

/// `floor(m * w / 2^sh)` for `sh >= 1` (the 96-bit product in two 32 x 32 -> 64-bit pieces),
/// saturating to `u64::MAX` if it does not fit.
#[inline]
fn mul_shr(m: u32, w: u64, sh: u32) -> u64 {
    let lo = mul(m, w as u32);
    // hi * 2^32 + (lo mod 2^32) is the product; hi < 2^64 since m, w >> 32 < 2^32.
    let hi = mul(m, (w >> 32) as u32) + (lo >> 32);
    if sh >= 32 {
        shr(hi, sh - 32)
    } else {
        // 1 <= sh < 32: 32 - sh more bits from the low word.
        let s = 32 - sh;
        if hi >> (64 - s) != 0 { u64::MAX } else { (hi << s) | ((lo as u32) >> sh) as u64 }
    }
}

/// One in `Q2.30`.
const ONE: u32 = 1 << 30;

/// Compile-time conversion of a non-negative value to `Q2.30`, rounding to nearest.
const fn q30(x: f64) -> u32 {
    (x * ONE as f64 + 0.5) as u32
}

/// Converts a coefficient table.
const fn q30_table(t: [f64; 8]) -> [u32; 8] {
    let mut out = [0; 8];
    let mut i = 0;
    while i < 8 {
        out[i] = q30(t[i]);
        i += 1;
    }
    out
}

/// `P(w) ~ 2^(w - 1)` in `Q2.30` with `P(1) = 1` exactly: the linear coefficient absorbs the
/// rounding of the others, so the coefficients sum to `2^30` (at `w = 1` every product of the
/// evaluation is exact).
const P: [u32; 8] = {
    let mut c = q30_table(EXP2_POS);
    let mut rest = 0;
    let mut i = 0;
    while i < 8 {
        if i != 1 {
            rest += c[i];
        }
        i += 1;
    }
    c[1] = ONE - rest;
    c
};
/// `Q(t) ~ -ln(1 - t) / t` and `R(y) ~ atanh(sqrt y) / sqrt y` in `Q2.30`.
const Q: [u32; 8] = q30_table(LOG1M_POS);
const R: [u32; 8] = q30_table(ATANH_POS);
/// `log2(e)` in `Q1.31`.
const LOG2_E_Q31: u32 = (core::f64::consts::LOG2_E * (1u64 << 31) as f64 + 0.5) as u32;
/// `ln 2` in units of `2^-38` (softplus is assembled in them: `j ln 2` for `j` up to 93 stays
/// within `2^-31` of exact).
const LN2_38: u64 = (core::f64::consts::LN_2 * (1u64 << 38) as f64 + 0.5) as u64;

/// `floor(a * b / 2^30)` for `a, b <= 2^31`.
#[inline]
const fn mul30(a: u32, b: u32) -> u32 {
    ((a as u64 * b as u64) >> 30) as u32
}

/// `ceil(a * b / 2^30)` for `a, b <= 2^31`: mantissa products round up, so that at a seam the
/// coarser representation (exponent `k`) is never below the finer one (`k + 1`) of a smaller
/// value (`2 ceil(y) >= ceil(2 y)`).
#[inline]
fn mul30_up(a: u32, b: u32) -> u32 {
    ((u64::from(a) * u64::from(b) + u64::from(ONE - 1)) >> 30) as u32
}

/// A degree-7 polynomial with non-negative coefficients at `x` in `[0, 1]` (`Q2.30`), by
/// Estrin's scheme (`x^2`, `x^4`, then independent pairs: three levels of products instead of
/// Horner's chain of seven; the activation is latency-bound). Every operation is a floor-rounded
/// product or a sum of non-negative values, each non-decreasing in `x`: so is the result,
/// exactly, despite the rounding. Partial sums stay below `2^31`. Out of line on 32-bit
/// targets: both polynomials of a call share it.
#[cfg_attr(target_pointer_width = "32", inline(never))]
#[cfg_attr(not(target_pointer_width = "32"), inline)]
const fn poly(c: &[u32; 8], x: u32) -> u32 {
    let x2 = mul30(x, x);
    let x4 = mul30(x2, x2);
    let a = c[0] + mul30(c[1], x);
    let b = c[2] + mul30(c[3], x);
    let d = c[4] + mul30(c[5], x);
    let h = c[6] + mul30(c[7], x);
    a + mul30(b, x2) + mul30(d + mul30(h, x2), x4)
}

/// `e^-|u|` for `|u| = ua / 2^32 < 64`, as `(p, k)` with `e = p 2^-30 2^-k` and `p` in
/// `[2^29, 2^30]`: `v = |u| log2 e` (rounded down), `k = floor(v)`, `p = P(1 - frac(v))`.
/// Non-increasing in `|u|`: within a segment `p` falls with `frac(v)`; at a seam the segment's
/// last value is at least `2^29 2^-k = 2^30 2^-(k+1)`, the next segment's first.
#[inline]
fn exp_neg(ua: u64) -> (u32, u32) {
    // v = |u| log2 e in Q32.32; |u| < 2^6 so v < 2^39.
    let v = mul_shr(LOG2_E_Q31, ua, 31);
    let k = (v >> 32) as u32;
    (poly(&P, ONE - ((v as u32) >> 2)), k)
}

/// `sigmoid(-|u|) = e / (1 + e)` from `e = p 2^-30 2^-k`, as a mantissa `t` with the same
/// exponent (`t 2^-30 2^-k`, `t` in `[2^28, 2^30]`), rounded up: `p 2^30 / (2^30 + (p >> k))`
/// is non-decreasing in `p` (the floor inside the divisor moves it by at most what `p` gains),
/// and rounding up keeps the seams ordered.
#[inline]
fn sigmoid_neg(p: u32, k: u32) -> u32 {
    let e = p.checked_shr(k).unwrap_or(0);
    // p 2^30 = (p >> 2) 2^32 + (p << 30), p >> 2 < 2^30 < 2^30 + e: one 32-bit digit.
    let (q, r) = div_digit(p >> 2, p << 30, ONE + e);
    q + u32::from(r != 0)
}

/// `softplus(u) = -ln(sigmoid(-u))` for `u >= 0`, in units of `2^-38`, from `e^-u = p 2^-30
/// 2^-k` (as [`exp_neg`] gives it). With `D = 2^30 + (p >> k)`, the divisor of
/// [`sigmoid_neg`], the sigmoid is `t = p 2^30 / D` (mantissa, exponent `k`, unrounded),
/// normalized to `tau 2^-30 2^-j` with `tau = c t` in `[2^29, 2^30]` (`c = 2` and `j = k + 1`
/// where `2 p < D`); `-ln = j ln 2 + 2 atanh(z)` with `z = (1 - tau) / (1 + tau) = 2 D / (D + c
/// p) - 1`: one division of exact integers, rounded down (before: two, `t` rounded, then `2 /
/// (1 + tau)`; the second no longer waits for the first). Non-increasing in `t`, which is
/// non-increasing in `u` (within a segment `p / D` grows with `p`, since the floor in `D`
/// moves by one unit only when `p` gains `2^k`; across a seam of [`exp_neg`] both `e` and its
/// floor `p >> k` are ordered): `z` falls as `tau` grows, the polynomial has positive
/// coefficients, and the atanh part is capped at `ln 2` so that a smaller `j` never overtakes.
#[inline]
fn softplus_38(p: u32, k: u32) -> u64 {
    let d = ONE + p.checked_shr(k).unwrap_or(0);
    // p <= 2^30 and D <= 2^31: c p < D + 2^30, so D + c p < 2^32; D >= c p, so z >= 0 and
    // the quotient (at most 2^31 4/3) is one 32-bit digit: D 2^31 = (D >> 1) 2^32 + (D << 31).
    let (cp, j) = if 2 * p < d { (2 * p, k + 1) } else { (p, k) };
    let (q, _) = div_digit(d >> 1, d << 31, d + cp);
    neg_ln_38(q - ONE, j)
}

/// `j ln 2 + min(2 atanh(z), ln 2)` in units of `2^-38`, for `z` in `[0, 1/3]` (`Q2.30`).
#[inline]
const fn neg_ln_38(z: u32, j: u32) -> u64 {
    let a = mul30(2 * z, poly(&R, mul30(z, z))) as u64;
    let cap = LN2_38 >> 8;
    j as u64 * LN2_38 + ((if a > cap { cap } else { a }) << 8)
}

/// `g(0) = ln 2 / 2` as the `u >= 0` path computes it (units of `2^-38`): the `u < 0` path is
/// capped below it, so the two branches meet without a step back.
const G0_38: u64 = {
    // u = 0: p = P(1) = 2^30, k = 0, so D = 2^31, c = 1 and z = 2^62 / (3 2^30) - 2^30, as
    // `softplus_38(ONE, 0)` computes it (tested).
    let sp = neg_ln_38(((1u64 << 62) / (3u64 << 30)) as u32 - ONE, 0);
    sp - (sp >> 1)
};

/// `floor(g inv / 2^sh)` for `g 2^-sh` and `inv = 1 / alpha` (`Q32.32`), as the sum of the
/// two 32-bit halves of `inv`, each product rounded down (so at most one unit low, and
/// non-decreasing in the value `g 2^-sh`); saturating. `sh >= 33`.
#[inline]
fn scale(g: u64, inv: u64, sh: u32) -> u64 {
    mul_shr(inv as u32, g, sh).saturating_add(mul_shr((inv >> 32) as u32, g, sh - 32))
}

/// `f_alpha(x) = g(alpha x) / alpha` in `Q32.32`, from the raw values of `max(x, 0)`
/// (`Q32.32`), `u = alpha x` (`Q32.32`) and `inv = 1 / alpha` (`Q32.32`, `> 0`): the part
/// [`f_alpha`] (`I16F16`) and [`f_alpha_i32f32`] share.
///
/// `g = sigma softplus = sigma (-ln(1 - sigma))` depends on `u` only through `sigma =
/// sigmoid(u)`, and increases with it. With `t = sigmoid(-|u|)` (mantissa and exponent):
/// `g = t (-ln(1 - t))` for `u < 0` (`-ln(1 - t) = t Q(t)`), `g = (1 - t) (-ln t)` for
/// `u >= 0`. Every step is an operation on non-negative values that is monotone in `|u|`, in one
/// direction per branch, and rounds in the direction that keeps the range-reduction seams
/// ordered: so the result is non-decreasing in `u` exactly, despite the rounding (tested
/// exhaustively for `I16F16` over an alpha grid, by dense runs for `I32F32`). For `u >= 1` it
/// is capped at `x` (`g(u) < u` there), so large inputs give `x` itself.
#[inline]
fn f_alpha_q32(xu: u64, u: i64, inv: u64) -> u64 {
    let ua = u.unsigned_abs();
    if ua >= 64 << 32 {
        // e < 2^-92: zero for every purpose here.
        return if u >= 0 { xu } else { 0 };
    }
    let (p, k) = exp_neg(ua);
    let t = sigmoid_neg(p, k);
    if u < 0 {
        // -ln(1 - t) = t Q(t), Q of the absolute t; both mantissas with exponent k.
        let l = mul30_up(t, poly(&Q, t.checked_shr(k).unwrap_or(0)));
        let g = mul30_up(t, l);
        // g 2^-30 2^-2k; for k = 0 (u > -ln 2) at most g(0) as the other branch has it.
        let g = if k == 0 { g.min((G0_38 >> 8) as u32) } else { g };
        scale(u64::from(g) << 8, inv, 38 + 2 * k)
    } else {
        // g = softplus - softplus t; t <= 1/2, so the difference only grows with softplus.
        let sp = softplus_38(p, k);
        let g = sp - mul_shr(t, sp, 30 + k);
        let f = scale(g, inv, 38);
        if ua >= 1 << 32 { f.min(xu) } else { f }
    }
}

/// `f_alpha(x) = g(alpha x) / alpha` for `I16F16` on raw values: `x` (`Q16.16`), `u = alpha x`
/// exactly (`Q32.32`, as `x * alpha` of the raw values), `inv = 1 / alpha` (`Q32.32`, `> 0`).
/// Result rounded to nearest `Q16.16`, saturating, at least one LSB.
#[cfg_attr(target_pointer_width = "32", inline(never))]
#[cfg_attr(not(target_pointer_width = "32"), inline)]
pub(crate) fn f_alpha(x: i32, u: i64, inv: u64) -> i32 {
    // x and u have the same sign (alpha > 0).
    let y = f_alpha_q32(u64::from(x.max(0) as u32) << 16, u, inv);
    (y.saturating_add(1 << 15) >> 16).clamp(1, i32::MAX as u64) as i32
}

/// [`f_alpha`] for `I32F32` on raw values: `x` (`Q32.32`), `u = alpha x` (`Q32.32`, saturated),
/// `inv = 1 / alpha` (`Q32.32`, `> 0`), from the same `Q2.30` pieces. Result `Q32.32` rounded
/// down, saturating, at least one LSB.
#[cfg_attr(target_pointer_width = "32", inline(never))]
#[cfg_attr(not(target_pointer_width = "32"), inline)]
pub(crate) fn f_alpha_i32f32(x: i64, u: i64, inv: u64) -> i64 {
    f_alpha_q32(x.max(0) as u64, u, inv).clamp(1, i64::MAX as u64) as i64
}

/// `g(u) = sigmoid(u) softplus(u)` on a raw `Q16.16` value: [`f_alpha`] with alpha 1.
#[inline]
pub(crate) fn g(u: i32) -> i32 {
    f_alpha(u, i64::from(u) << 16, 1 << 32)
}

/// `g(u)` on a raw `Q32.32` value: [`f_alpha_i32f32`] with alpha 1.
#[inline]
pub(crate) fn g_i32f32(u: i64) -> i64 {
    f_alpha_i32f32(u, u, 1 << 32)
}

/// `sigmoid(u) = 1 / (1 + e^-u)` on a raw `Q32.32` value, in `Q32.32` rounded down (the
/// `u < 0` side rounded up from `Q2.30`).
#[inline]
pub(crate) fn sigmoid_i32f32(u: i64) -> i64 {
    let ua = u.unsigned_abs();
    if ua >= 64 << 32 {
        return if u >= 0 { 1 << 32 } else { 0 };
    }
    let (p, k) = exp_neg(ua);
    let v = if u >= 0 {
        // s = 2^60 / (2^30 + e), at most one unit of 2^-30 low; s in [1/2, 1].
        let e = p.checked_shr(k).unwrap_or(0);
        div_u64(1 << 60, ONE + e).0 << 2
    } else {
        shr(u64::from(sigmoid_neg(p, k)) << 2, k)
    };
    v as i64
}

/// `sigmoid(u) = 1 / (1 + e^-u)` on a raw `Q16.16` value, rounded to nearest.
#[inline]
pub(crate) fn sigmoid(u: i32) -> i32 {
    let v = sigmoid_i32f32(i64::from(u) << 16);
    // v in Q32.32 (at most 2^32); round to Q16.16.
    ((v + (1 << 15)) >> 16) as i32
}

/// `1 / alpha` as a raw `I32F32` from a raw `I16F16`, truncated towards zero: the same as the
/// `I32F32` division `1 / alpha` (`2^64 / (alpha 2^16)`), `MAX` for 0.
#[inline]
pub(crate) fn inverse(alpha: i32) -> i64 {
    if alpha == 0 {
        return i64::MAX;
    }
    let (q, _) = div_u64(1 << 48, alpha.unsigned_abs());
    if alpha > 0 { q as i64 } else { -(q as i64) }
}

/// `a / b` of raw `I16F16` values (`(a 2^16) / b` truncated towards zero, saturating), for
/// `b != 0`: the `fixed` crate's `saturating_div` without its 64-bit division.
#[inline]
pub(crate) fn sat_div(a: i32, b: i32) -> i32 {
    let (q, _) = div_u64(u64::from(a.unsigned_abs()) << 16, b.unsigned_abs());
    if (a < 0) == (b < 0) {
        q.min(i32::MAX as u64) as i32
    } else if q >= 1 << 31 {
        i32::MIN
    } else {
        -(q as i32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]

        #[test]
        fn div_digit_serial_equals_u64_division(d in 1u32.., lo: u32, hi_frac in 0.0f64..1.0) {
            let hi = ((d as f64 * hi_frac) as u32).min(d - 1);
            let n = (u64::from(hi) << 32) | u64::from(lo);
            let want = ((n / u64::from(d)) as u32, (n % u64::from(d)) as u32);
            prop_assert_eq!(div_digit_serial(hi, lo, d), want);
            prop_assert_eq!(div_digit_hw(hi, lo, d), want);
            prop_assert_eq!(div_digit(hi, lo, d), want);
            prop_assert_eq!(div_digit_hw(d - 1, u32::MAX, d).0, ((((u64::from(d) - 1) << 32) | 0xffff_ffff) / u64::from(d)) as u32);
            prop_assert_eq!(div_digit_serial(d - 1, u32::MAX, d).0, ((((u64::from(d) - 1) << 32) | 0xffff_ffff) / u64::from(d)) as u32);
        }

        #[test]
        fn div_u64_equals_u64_division(n: u64, d in prop_oneof![1u32..4, 1u32.., Just(u32::MAX)]) {
            let want = (n / u64::from(d), (n % u64::from(d)) as u32);
            prop_assert_eq!(div_u64(n, d), want);
            prop_assert_eq!(div_u64_digits(n, d), want);
            prop_assert_eq!(div_u64_digits(n >> 20, d), div_u64(n >> 20, d));
        }

        #[test]
        fn div_euclid_and_round_equal_i64(a: i64, n in prop_oneof![1u32..4, 1u32.., Just(u32::MAX)]) {
            let ni = i64::from(n);
            prop_assert_eq!(div_euclid(a, n), (a.div_euclid(ni), a.rem_euclid(ni) as u32));
            let (q, r) = (a.div_euclid(ni), a.rem_euclid(ni));
            prop_assert_eq!(div_round(a, n), if 2 * r >= ni { q + 1 } else { q });
        }

        #[test]
        fn isqrt_equals_u64_isqrt(v: u64, s in 0u32..64) {
            let r = (v >> s).isqrt();
            for x in [v, v >> s, u64::MAX, (1 << 62) - 1, 1 << 62, r * r, (r * r).saturating_sub(1), r * r + 2 * r] {
                prop_assert_eq!(isqrt(x), x.isqrt());
                prop_assert_eq!(isqrt_bits(x), x.isqrt());
                prop_assert_eq!(isqrt_float(x), x.isqrt());
                prop_assert_eq!(isqrt_newton(x), x.isqrt());
                prop_assert_eq!(isqrt32(x as u32), (x as u32).isqrt());
            }
        }

        #[test]
        fn sat_div_equals_fixed(a: i32, b in any::<i32>().prop_filter("nonzero", |b| *b != 0), small in -1i32 << 20..1 << 20) {
            use fixed::types::I16F16;
            for (a, b) in [(a, b), (small, b), (a, small.max(1)), (i32::MIN, -1), (i32::MIN, 1), (i32::MAX, -1)] {
                let want = I16F16::from_bits(a).saturating_div(I16F16::from_bits(b)).to_bits();
                prop_assert_eq!(sat_div(a, b), want, "{} / {}", a, b);
            }
        }

        #[test]
        fn inverse_equals_i32f32_division(a: i32) {
            use fixed::types::{I16F16, I32F32};
            let want = if a == 0 {
                i64::MAX
            } else {
                I32F32::ONE.saturating_div(I32F32::from_num(I16F16::from_bits(a))).to_bits()
            };
            prop_assert_eq!(inverse(a), want);
        }

        #[test]
        fn mul_shr_equals_u128(m: u32, w: u64, sh in 1u32..100) {
            let want = (u128::from(m) * u128::from(w)).checked_shr(sh).unwrap_or(0);
            let want = u64::try_from(want).unwrap_or(u64::MAX);
            prop_assert_eq!(mul_shr(m, w, sh), want);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(5_000))]

        /// Against the f64 reference, for alphas from 2^-6 to 8 and every input: within one
        /// LSB of the former evaluation's error (generic, in `I32F32`; or of half an LSB, correct
        /// rounding), and for alpha >= 1/4 within one LSB outright. (3 * 10^6 random cases
        /// measured: at most 0.52 LSB beyond the former error, at most 0.58 LSB for alpha >= 1/4;
        /// a CI run found a case 0.06 LSB worse than the former error, which an earlier,
        /// stricter form of this test had claimed impossible.) The sigmoid within one LSB.
        #[test]
        fn f_alpha_close_to_i32f32_evaluation(x: i32, small in -(64i32 << 16)..64 << 16, alpha in 1i32 << 10..8 << 16) {
            use crate::activation::{Activation, f_alpha_inv_generic, inverse};
            use fixed::types::I16F16;
            let a = I16F16::from_bits(alpha);
            for x in [x, small, small >> 8, i32::MAX, i32::MIN, 0, 1, -1] {
                let x = I16F16::from_bits(x);
                let old = f_alpha_inv_generic(x, a, inverse(a), Activation::Rational);
                let new = crate::activation::f_alpha(x, a, Activation::Rational);
                let want = reference_f(x.to_num(), a.to_num()).clamp(2f64.powi(-16), I16F16::MAX.to_num());
                let err = |y: I16F16| (y.to_num::<f64>() - want).abs() * 65536.0;
                prop_assert!(err(new) <= err(old).max(0.5) + 1.0, "f_{a}({x}) = {want}: {new} vs {old}");
                if a >= I16F16::from_num(0.25) {
                    prop_assert!(err(new) <= 1.0, "f_{a}({x}) = {want}: {new}, {} LSB", err(new));
                }
            }
            let u = I16F16::from_bits(small);
            let (old, new) = (crate::activation::generic::sigmoid_rational_generic(u), I16F16::from_bits(sigmoid(small)));
            prop_assert!((old.to_bits() - new.to_bits()).abs() <= 1, "sigmoid({u}): {new} vs {old}");
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(5_000))]

        /// `I32F32` from the `Q2.30` pieces against the f64 reference, for alphas from 2^-6 to
        /// 8: within the fit's error of `g` (`t Q(t)` against `-ln(1 - t)`: 2.1e-7 times
        /// `t <= 1/2`; measured 1.07e-7 on the accuracy grid) plus 8 units of `2^-30`, both
        /// scaled by `1 / alpha`, plus the reference's own rounding; never worse than the
        /// former evaluation (generic, 64 x 64 -> 128-bit products, whose own fit error was
        /// 3.8e-7) by more than that. (Until the monotone kernel: within 6 units of the former
        /// evaluation's error, which the new fit breaks where the old one happened to be
        /// closer.) The sigmoid within 2^-28.
        #[test]
        fn i32f32_close_to_its_former_evaluation(x: i64, small in -(64i64 << 32)..64 << 32, alpha in 1i64 << 26..8 << 32) {
            use crate::activation::{Activation, f_alpha_inv_generic, inverse};
            use fixed::types::I32F32;
            let a = I32F32::from_bits(alpha);
            for x in [x, small, small >> 8, small >> 24, i64::MAX, i64::MIN, 0, 1, -1] {
                let x = I32F32::from_bits(x);
                let old = f_alpha_inv_generic(x, a, inverse(a), Activation::Rational);
                let new = crate::activation::f_alpha(x, a, Activation::Rational);
                let want = reference_f(x.to_num(), a.to_num()).clamp(2f64.powi(-32), I32F32::MAX.to_num());
                let err = |y: I32F32| (y.to_num::<f64>() - want).abs();
                let inv = 1.0 / a.to_num::<f64>();
                let bound = (1.1e-7 + 8.0 * 2f64.powi(-30)) * inv + want.abs() * 2f64.powi(-50);
                prop_assert!(err(new) <= bound, "f_{a}({x}) = {want}: {new}, error {:e}", err(new));
                prop_assert!(err(new) <= err(old) + bound, "f_{a}({x}) = {want}: {new} vs {old}");
            }
            let u = I32F32::from_bits(small);
            let (old, new) = (crate::activation::generic::sigmoid_rational_generic(u), crate::activation::sigmoid_rational(u));
            prop_assert!((old.to_bits() - new.to_bits()).abs() <= 1 << 4, "sigmoid({u}): {new} vs {old}");
        }
    }

    /// `g(alpha x) / alpha` in f64 (the stable closed form).
    fn reference_f(x: f64, alpha: f64) -> f64 {
        let u = x * alpha;
        let e = (-u.abs()).exp();
        let softplus = u.max(0.0) + e.ln_1p();
        let sigmoid = if u >= 0.0 { 1.0 / (1.0 + e) } else { e / (1.0 + e) };
        sigmoid * softplus / alpha
    }

    /// The constant `g(0)` is the `u >= 0` path's own value at `u = 0`, and `z` stays in
    /// `[0, 1/3]` (`Q2.30`) for every mantissa and exponent `exp_neg` gives.
    #[test]
    fn softplus_pieces_in_range() {
        let sp = softplus_38(ONE, 0);
        assert_eq!(G0_38, sp - (sp >> 1));
        for k in [0, 1, 2, 5, 29, 30, 31, 32, 40, 92] {
            for p in (ONE / 2..=ONE).step_by(4099).chain([ONE / 2, ONE / 2 + 1, ONE - 1, ONE]) {
                let d = ONE + p.checked_shr(k).unwrap_or(0);
                let cp = if 2 * p < d { 2 * p } else { p };
                let z = ((u64::from(d) << 31) / u64::from(d + cp)) as u32 - ONE;
                assert!(z <= ONE / 3 + 1, "p {p} k {k}: z {z}");
                // -ln t within 2^-26 of the f64 value (t = p 2^-k / D).
                let t = f64::from(p) * (-f64::from(k)).exp2() / f64::from(d);
                let want = -t.ln() * (1u64 << 38) as f64;
                let got = softplus_38(p, k) as f64;
                assert!((got - want).abs() < 4096.0, "p {p} k {k}: {got} vs {want}");
            }
        }
    }

    #[test]
    fn g_close_to_i32f32_evaluation_everywhere() {
        use fixed::types::I16F16;
        // Every input in [-48, 48], and a stride beyond.
        let mut bits = -(48i32 << 16);
        while bits <= 48 << 16 {
            let u = I16F16::from_bits(bits);
            let old = crate::activation::g_rational_generic(u);
            assert!((old.to_bits() - g(bits)).abs() <= 1, "g({u}): {} vs {old}", g(bits));
            bits += if bits.abs() < 20 << 16 { 1 } else { 7 };
        }
    }

    /// Around every power of two and the squares next to it, and at the top of the range
    /// (where the 16-bit root is `0xffff` and `r0 = 2^32`): the Newton root is the exact floor.
    #[test]
    fn isqrt_newton_edges() {
        let mut xs = vec![0, 1, 2, 3, u64::MAX, u64::MAX - 1, (1 << 32) - 1, 1 << 32];
        for e in 0..64 {
            let p = 1u64 << e;
            xs.extend([p - 1, p, p + 1]);
            let r = p.isqrt();
            for rr in [r.saturating_sub(1), r, r + 1] {
                xs.extend([rr * rr, (rr * rr).saturating_sub(1), rr * rr + 2 * rr]);
            }
        }
        for r in (u64::from(u32::MAX) - 70_000)..=u64::from(u32::MAX) {
            xs.extend([r * r, r * r - 1, (r * r).saturating_add(2 * r)]);
        }
        for x in xs {
            assert_eq!(isqrt_newton(x), x.isqrt(), "{x}");
        }
        for x in 0..1u32 << 20 {
            assert_eq!(isqrt32(x), x.isqrt());
        }
    }

    #[test]
    fn div_digit_edges() {
        for d in [1u32, 2, 3, 0x8000_0000, 0xffff_ffff, 0x7fff_ffff, 0x8000_0001] {
            for hi in [0, d / 2, d - 1] {
                for lo in [0u32, 1, 0x8000_0000, u32::MAX] {
                    let n = (u64::from(hi) << 32) | u64::from(lo);
                    let want = ((n / u64::from(d)) as u32, (n % u64::from(d)) as u32);
                    assert_eq!(div_digit_serial(hi, lo, d), want, "{hi} {lo} / {d}");
                    assert_eq!(div_digit_hw(hi, lo, d), want, "{hi} {lo} / {d}");
                }
            }
        }
    }

    #[test]
    fn polynomial_ends() {
        // P(1) = 1 and P(0) = 1/2 exactly: p(0) = 1, and p(f) >= 1/2 up to f -> 1.
        assert_eq!(poly(&P, ONE), ONE);
        assert_eq!(poly(&P, 0), ONE / 2);
        assert_eq!(poly(&P, 1), ONE / 2);
        assert_eq!(LOG2_E_Q31, 3_098_164_009);
    }
}
