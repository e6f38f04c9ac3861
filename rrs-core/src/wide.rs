//! 128-bit by 64-bit division, the only wide division the fixed-point code needs.
//!
//! Every divisor in the crate fits in 64 bits (a sample count, or a raw `I32F32`), so a
//! general `u128 / u128` is never needed. On 32-bit cores without a 128-bit divide, the
//! compiler's `u128` division is a large routine that LTO copies into each caller (about 1-2 KiB
//! of Cortex-M0 code per site); this one is two `u64` divisions and a few multiplications, kept
//! out of line so that it exists once. Results are bit-identical to `u128` division (tested
//! below against it).

/// `(num / den, num % den)` for `den > 0` (panics on division by zero, like `/`): on x86-64
/// the compiler's, whose runtime routine divides by the 128-by-64-bit `div` instruction;
/// elsewhere [`div_rem_knuth`].
#[cfg_attr(not(target_arch = "x86_64"), inline(never))]
#[cfg_attr(target_arch = "x86_64", inline)]
pub(crate) fn div_rem(num: u128, den: u64) -> (u128, u64) {
    if cfg!(target_arch = "x86_64") {
        let q = num / u128::from(den);
        (q, (num - q * u128::from(den)) as u64)
    } else {
        div_rem_knuth(num, den)
    }
}

/// [`div_rem`] in two `u64` divisions and a few multiplications (tested on every host).
#[inline]
pub(crate) fn div_rem_knuth(num: u128, den: u64) -> (u128, u64) {
    let hi = (num >> 64) as u64;
    let lo = num as u64;
    let (q_hi, r) = (hi / den, hi % den);
    let (q_lo, r) = crate::knuth::div_2by1(r, lo, den);
    ((u128::from(q_hi) << 64) | u128::from(q_lo), r)
}

/// `a.div_euclid(b)` and `a.rem_euclid(b)` for `b > 0`.
#[inline]
pub(crate) fn div_rem_euclid(a: i128, b: u64) -> (i128, u64) {
    let (q, r) = div_rem(a.unsigned_abs(), b);
    if a >= 0 {
        (q as i128, r)
    } else if r == 0 {
        ((q as i128).wrapping_neg(), 0)
    } else {
        ((q as i128).wrapping_neg() - 1, b - r)
    }
}

/// `(a.div_euclid(n), a.rem_euclid(n))`, in 64-bit arithmetic whenever `a` fits.
#[inline]
pub(crate) fn sdiv_rem_euclid(a: i128, n: u64) -> (i128, i128) {
    match (i64::try_from(a), i64::try_from(n)) {
        (Ok(a), Ok(n)) => (i128::from(a.div_euclid(n)), i128::from(a.rem_euclid(n))),
        // 128 by 64 bits, without the compiler's u128 division (large on 32-bit cores).
        _ => {
            let (q, r) = div_rem_euclid(a, n);
            (q, i128::from(r))
        }
    }
}

/// `a / n` rounded to nearest, ties up (`n > 0`).
#[inline]
pub(crate) fn sdiv_round(a: i128, n: u64) -> i128 {
    let (q, r) = sdiv_rem_euclid(a, n);
    if 2 * r >= i128::from(n) { q + 1 } else { q }
}

/// `(a * 2^frac) / b` truncated towards zero and saturated to `i64`, with
/// [`Real::sat_div`](crate::Real::sat_div)'s convention for `b = 0`: the fixed-point division
/// of raw values with `frac` fractional bits (`frac < 64`), equal to the `fixed` crate's
/// `saturating_div` without its 128-bit division.
#[inline]
pub(crate) fn sat_div_frac(a: i64, b: i64, frac: u32) -> i64 {
    if b == 0 {
        return match a {
            0 => 0,
            a if a > 0 => i64::MAX,
            _ => i64::MIN,
        };
    }
    let (q, _) = div_rem(u128::from(a.unsigned_abs()) << frac, b.unsigned_abs());
    if (a < 0) == (b < 0) {
        if q > i64::MAX as u128 { i64::MAX } else { q as i64 }
    } else if q > 1u128 << 63 {
        i64::MIN
    } else {
        (q as i64).wrapping_neg()
    }
}

/// `floor(sqrt(v))` for `v >= 2^64` (smaller values take `u64::isqrt`), without the compiler's
/// `u128` square root and division: Newton's iteration `x <- (x + v / x) / 2` from an upper
/// bound, whose divisions are 128 by 64 bits since `sqrt(v) < 2^64`. It decreases
/// monotonically to the floor of the root and stops there.
#[inline(never)]
pub(crate) fn isqrt(v: u128) -> u128 {
    if let Ok(v) = u64::try_from(v) {
        return u128::from(crate::q16::isqrt(v));
    }
    if cfg!(rrs_hard_sqrt) { isqrt_float(v) } else { isqrt_newton(v) }
}

/// [`isqrt`] for `v >= 2^64` from the `f64` root and a correction. The root is good to
/// 53 bits: below `2^52` (`v < 2^104`, every standard deviation under `2^20` in `I32F32`) it
/// is within one of the floor; above, within `2^12`, and one Newton step (which lands on the
/// floor or one above, never below, since the integer step `(x + v / x) / 2` is at least
/// `floor(sqrt(v))` for every `x > 0`) comes first. Equal to [`isqrt_newton`] (tested).
#[inline]
pub(crate) fn isqrt_float(v: u128) -> u128 {
    let hi = (v >> 64) as u64;
    // sqrt(v) >= 2^32; the estimate is clamped into [2^32, 2^64 - 1] so the divisor fits.
    let x = (libm::sqrt(to_f64(v)) as u64).max(1 << 32);
    let mut r = if hi < 1 << 40 {
        u128::from(x)
    } else {
        let (q, _) = div_rem(v, x);
        (u128::from(x) + q) >> 1
    };
    while r.checked_mul(r).is_none_or(|s| s > v) {
        r -= 1;
    }
    while (r + 1).checked_mul(r + 1).is_some_and(|s| s <= v) {
        r += 1;
    }
    r
}

/// `v` as `f64` (rounded) from its two halves, without the compiler's 128-bit conversion
/// routine.
#[inline]
pub(crate) fn to_f64(v: u128) -> f64 {
    ((v >> 64) as u64) as f64 * 18_446_744_073_709_551_616.0 + (v as u64) as f64
}

/// [`isqrt`] for `v >= 2^64` by Newton's iteration alone (cores without a float root).
#[inline]
pub(crate) fn isqrt_newton(v: u128) -> u128 {
    // Upper bound: with v = w 4^k, w < 2^64, sqrt(v) < (isqrt(w) + 1) 2^k.
    let k = (128 - v.leading_zeros()).saturating_sub(62).div_ceil(2);
    let w = (v >> (2 * k)) as u64;
    let mut x = (u128::from(w.isqrt()) + 1) << k;
    // sqrt(v) < 2^64: clamp so that the divisor fits in 64 bits.
    x = x.min(u128::from(u64::MAX));
    loop {
        let (q, _) = div_rem(v, x as u64);
        let y = (x + q) >> 1;
        if y >= x {
            return x;
        }
        x = y;
    }
}

/// `I32F32` saturating multiplication, kept out of line on 32-bit targets: there the
/// 64 x 64 -> 128-bit product is a few dozen instructions that inlining would copy into every
/// polynomial step (the activation has a dozen); on 64-bit hosts it stays inline.
#[cfg_attr(target_pointer_width = "32", inline(never))]
#[cfg_attr(not(target_pointer_width = "32"), inline)]
pub(crate) fn sat_mul_i32f32(a: i64, b: i64) -> i64 {
    use fixed::types::I32F32;
    I32F32::from_bits(a).saturating_mul(I32F32::from_bits(b)).to_bits()
}

/// `I32F32` wrapping multiplication, out of line on 32-bit targets like [`sat_mul_i32f32`].
#[cfg_attr(target_pointer_width = "32", inline(never))]
#[cfg_attr(not(target_pointer_width = "32"), inline)]
pub(crate) fn wrapping_mul_i32f32(a: i64, b: i64) -> i64 {
    use fixed::types::I32F32;
    I32F32::from_bits(a).wrapping_mul(I32F32::from_bits(b)).to_bits()
}

/// An unsigned 192-bit integer, a high word above a 128-bit low part: the exact `I32F32` sum
/// of squares (`n < 2^64` squares below `2^126`), with only the operations its variance needs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct U192 {
    pub(crate) hi: u64,
    pub(crate) lo: u128,
}

impl U192 {
    /// `self + rhs` modulo `2^192`.
    #[inline]
    pub(crate) fn wrapping_add(self, rhs: Self) -> Self {
        let (lo, carry) = self.lo.overflowing_add(rhs.lo);
        Self { hi: self.hi.wrapping_add(rhs.hi).wrapping_add(u64::from(carry)), lo }
    }

    /// `self - rhs` modulo `2^192`.
    #[inline]
    pub(crate) fn wrapping_sub(self, rhs: Self) -> Self {
        let (lo, borrow) = self.lo.overflowing_sub(rhs.lo);
        Self { hi: self.hi.wrapping_sub(rhs.hi).wrapping_sub(u64::from(borrow)), lo }
    }

    /// `a * b`, exact (below `2^192`).
    #[inline]
    pub(crate) fn mul(a: u128, b: u64) -> Self {
        let p0 = u128::from(a as u64) * u128::from(b);
        let p1 = u128::from((a >> 64) as u64) * u128::from(b);
        let (lo, carry) = p0.overflowing_add(p1 << 64);
        Self { hi: (p1 >> 64) as u64 + u64::from(carry), lo }
    }

    /// `(self / d, self % d)` for `self < d 2^128` (so that the quotient fits in 128 bits):
    /// two steps of [`div_2by1`](crate::knuth::div_2by1).
    #[inline]
    pub(crate) fn div_rem(self, d: u64) -> (u128, u64) {
        let (q1, r) = crate::knuth::div_2by1(self.hi, (self.lo >> 64) as u64, d);
        let (q0, r) = crate::knuth::div_2by1(r, self.lo as u64, d);
        ((u128::from(q1) << 64) | u128::from(q0), r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn edge_u64() -> impl Strategy<Value = u64> {
        prop_oneof![
            Just(1u64),
            Just(2),
            Just(3),
            Just(u64::MAX),
            Just(u64::MAX - 1),
            Just(1 << 32),
            Just((1 << 32) - 1),
            Just((1 << 32) + 1),
            Just(1 << 63),
            1u64..1 << 16,
            1u64..1 << 33,
            1u64..,
        ]
    }

    fn edge_u128() -> impl Strategy<Value = u128> {
        prop_oneof![
            Just(0u128),
            Just(u128::MAX),
            Just(u128::from(u64::MAX)),
            Just(1u128 << 64),
            Just((1u128 << 127) - 1),
            any::<u64>().prop_map(u128::from),
            any::<u128>(),
            (any::<u64>(), 0u32..64).prop_map(|(x, s)| u128::from(x) << s),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]

        #[test]
        fn div_rem_equals_u128_division(num in edge_u128(), den in edge_u64()) {
            let want = (num / u128::from(den), (num % u128::from(den)) as u64);
            prop_assert_eq!(div_rem(num, den), want);
            prop_assert_eq!(div_rem_knuth(num, den), want);
        }

        #[test]
        fn div_rem_euclid_equals_i128(a in any::<i128>().prop_filter("fits", |a| *a > i128::MIN), b in edge_u64()) {
            let bi = i128::from(b);
            prop_assert_eq!(div_rem_euclid(a, b), (a.div_euclid(bi), a.rem_euclid(bi) as u64));
        }

        #[test]
        fn sat_div_frac_equals_fixed(a in any::<i64>(), b in any::<i64>(), small in -1i64 << 40..1 << 40) {
            use fixed::types::I32F32;
            // Also ONE / b (numerator 2^64) and by powers of two (which divide it).
            let one = 1i64 << 32;
            let pow = 1i64 << small.rem_euclid(63);
            for (a, b) in [(a, b), (small, b), (a, small), (small, small >> 20), (one, b), (-one, b), (one, small), (one, pow), (one, -pow), (one, 1), (one, -1), (one, 3)] {
                let want = if b == 0 {
                    match a { 0 => 0, a if a > 0 => i64::MAX, _ => i64::MIN }
                } else {
                    I32F32::from_bits(a).saturating_div(I32F32::from_bits(b)).to_bits()
                };
                prop_assert_eq!(sat_div_frac(a, b, 32), want, "{} / {}", a, b);
            }
        }
    }

    #[test]
    fn isqrt_equals_u128_isqrt() {
        let mut v: u128 = 0x9e37_79b9_7f4a_7c15_f39c_c060_5ced_c834;
        for _ in 0..20_000 {
            v ^= v << 13;
            v ^= v >> 7;
            v ^= v << 17;
            for x in [v, v >> (v as u32 % 120), u128::MAX, 1 << 64, (1 << 64) - 1, (1 << 64) + 1] {
                assert_eq!(isqrt(x), x.isqrt(), "{x}");
                if x >= 1 << 64 {
                    assert_eq!(isqrt_float(x), x.isqrt(), "{x}");
                    assert_eq!(isqrt_newton(x), x.isqrt(), "{x}");
                    let r = x.isqrt();
                    for y in [r * r, r * r - 1, r * r + 2 * r] {
                        if y >= 1 << 64 {
                            assert_eq!(isqrt_float(y), y.isqrt(), "{y}");
                            assert_eq!(isqrt_newton(y), y.isqrt(), "{y}");
                        }
                    }
                }
                let r = x.isqrt();
                if r > 0 && r * r == x {
                    assert_eq!(isqrt(x - 1), r - 1);
                }
            }
        }
    }

    #[test]
    fn div_rem_edges() {
        for &den in &[1u64, 2, 3, 7, (1 << 32) - 1, 1 << 32, (1 << 32) + 1, u64::MAX] {
            for &num in &[0u128, 1, u128::MAX, u128::MAX - 1, 1 << 64, (1 << 64) - 1, 1 << 96] {
                let want = (num / u128::from(den), (num % u128::from(den)) as u64);
                assert_eq!(div_rem(num, den), want);
                assert_eq!(div_rem_knuth(num, den), want);
            }
        }
    }

    #[test]
    fn u192_equals_big_integers() {
        use num_bigint::BigUint;
        let big = |v: U192| (BigUint::from(v.hi) << 128u32) + BigUint::from(v.lo);
        let modulus = BigUint::from(1u8) << 192u32;
        let mut x: u128 = 0x2545_f491_4f6c_dd1d_9e37_79b9_7f4a_7c15;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        for _ in 0..5_000 {
            let (a, b) = (next() >> (next() % 128), (next() >> (next() % 64)) as u64 | 1);
            let p = U192::mul(a, b);
            assert_eq!(big(p), BigUint::from(a) * BigUint::from(b));
            let q = U192 { hi: next() as u64, lo: next() };
            assert_eq!(big(p.wrapping_add(q)), (big(p) + big(q)) % &modulus);
            assert_eq!(big(p.wrapping_sub(q)), (big(p) + &modulus - big(q)) % &modulus);
            // a b + e with e < b: below b 2^128, so the quotient a fits in 128 bits.
            let e = next() as u64 % b;
            assert_eq!(p.wrapping_add(U192 { hi: 0, lo: u128::from(e) }).div_rem(b), (a, e));
        }
    }
}
