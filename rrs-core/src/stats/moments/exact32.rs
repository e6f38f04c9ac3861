//! Exact `I16F16` moments in 64-bit and 96-bit integers, without 128-bit multiplication or
//! division (the Cortex-M0 path).

use fixed::types::I16F16;

use super::Moments;
use super::exact::floor_near;
use crate::num::Fixed;

/// Exact sums for `I16F16` in 64-bit and 96-bit integers: count `n` (`u32`), `S = sum(x)`
/// (`i64`) and `Q = sum(x^2)` (96 bits: a `u64` and a `u32` with carry), raw values.
///
/// The same guarantees as [`ExactMoments`](super::ExactMoments) (exact add, remove and merge; mean rounded to
/// nearest, ties up; std the exact population standard deviation rounded down to one LSB) in 24
/// bytes instead of 48, and without 128-bit multiplication or division: the variance is
/// computed from `n`, `S` and `Q` with 32 x 32 -> 64-bit products and 32-bit-digit division.
///
/// Limit: exact for up to `2^32 - 1` samples (`|S| < 2^63`, `Q < 2^94`), that is 49 days of
/// rewards at 1 kHz. The count saturates there: further pushes leave count, mean and std
/// unchanged (those of the first `2^32 - 1` samples; the extremes of
/// [`RunningStats`](crate::RunningStats) keep updating), and a merge whose total would exceed
/// it keeps the accumulator of the larger part. Nothing wraps.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ExactMoments32 {
    n: u32,
    sum_sq_hi: u32,
    sum: i64,
    sum_sq_lo: u64,
}

impl ExactMoments32 {
    /// The most samples the sums hold exactly; the count saturates here.
    pub const MAX_COUNT: u32 = u32::MAX;

    /// Removes a sample that was pushed before (exact).
    #[inline]
    pub fn pop(&mut self, x: I16F16) {
        if self.n == 0 {
            return;
        }
        let raw = x.to_bits();
        let a = raw.unsigned_abs();
        self.n -= 1;
        self.sum -= i64::from(raw);
        self.set_sum_sq(self.sum_sq().wrapping_sub(u128::from(u64::from(a) * u64::from(a))));
    }

    /// `Q` as a 128-bit value (only added, subtracted and compared: no wide multiplication).
    #[inline]
    fn sum_sq(&self) -> u128 {
        (u128::from(self.sum_sq_hi) << 64) | u128::from(self.sum_sq_lo)
    }

    #[inline]
    fn set_sum_sq(&mut self, q: u128) {
        self.sum_sq_lo = q as u64;
        self.sum_sq_hi = (q >> 64) as u32;
    }

    /// `floor(variance)` in raw units squared (`2^-32`), exact.
    ///
    /// With `S = n m + r` (`0 <= r < n`), `D = Q - n m^2 - 2 m r = sum((x - m)^2) < n 2^64` is
    /// exact in wrapping 128-bit additions; with `D = n q + s`, `variance = q + (s n - r^2) /
    /// n^2`, whose second term lies in `(-1, 1)`.
    pub fn variance_raw(&self) -> u64 {
        if self.n == 0 {
            return 0;
        }
        self.variance_raw_from(crate::q16::div_euclid(self.sum, self.n))
    }

    /// `D = Q - n m^2 - 2 m r = sum((x - m)^2) < n 2^64`, exact in wrapping 128-bit additions,
    /// given `(m, r) = div_euclid(S, n)`.
    #[inline]
    fn deviations(&self, (m, r): (i64, u32)) -> u128 {
        // |m| <= 2^31: m^2 <= 2^62, n m^2 < 2^94, |2 m r| < 2^64.
        let am = m.unsigned_abs() as u32;
        let m2 = u64::from(am) * u64::from(am);
        let n_m2 = (u128::from(u64::from(self.n) * (m2 >> 32)) << 32)
            + u128::from(u64::from(self.n) * (m2 & 0xffff_ffff));
        let mr2 = u128::from(u64::from(am) * u64::from(r)) << 1;
        let d = self.sum_sq().wrapping_sub(n_m2);
        if m >= 0 { d.wrapping_sub(mr2) } else { d.wrapping_add(mr2) }
    }

    /// [`variance_raw`](Self::variance_raw) given `(m, r) = div_euclid(S, n)`, `n > 0`.
    #[inline]
    fn variance_raw_from(&self, (m, r): (i64, u32)) -> u64 {
        let d = self.deviations((m, r));
        // D < n 2^64: two 32-bit digits of quotient from the top word down (on x86-64 one
        // native 128-by-64-bit division instead).
        let (q, s) = if cfg!(target_arch = "x86_64") {
            let (q, s) = crate::wide::div_rem(d, u64::from(self.n));
            (q as u64, s as u32)
        } else {
            let (q1, s) = crate::q16::div_digit((d >> 64) as u32, (d >> 32) as u32, self.n);
            let (q0, s) = crate::q16::div_digit(s, d as u32, self.n);
            ((u64::from(q1) << 32) | u64::from(q0), s)
        };
        let (sn, r2) = (u64::from(s) * u64::from(self.n), u64::from(r) * u64::from(r));
        if sn < r2 { q.saturating_sub(1) } else { q }
    }

    /// `W = n Q - S^2 = n^2 variance` (raw units to the fourth power), exact: `n < 2^32` and
    /// `Q < 2^94` give `n Q < 2^126` from two 64-bit products, `S^2 < 2^126`, and `W >= 0`
    /// (Cauchy-Schwarz), so it needs no division by `n` first.
    #[inline]
    fn scaled_variance(&self) -> u128 {
        let n = u64::from(self.n);
        let n_q = (u128::from(n * u64::from(self.sum_sq_hi)) << 64)
            + u128::from(n) * u128::from(self.sum_sq_lo);
        let s = self.sum.unsigned_abs();
        n_q.wrapping_sub(u128::from(s) * u128::from(s))
    }

    /// `floor(std) = floor(sqrt(W) / n)` in raw units from the `f64` root of `W` and an exact
    /// check (`s` is the result exactly when `(s n)^2 <= W < ((s + 1) n)^2`), without waiting
    /// for the division of `S` by `n`. The estimate `sqrt(W) * (1 / n)` carries a few roundings
    /// of `2^-53` of a value below `2^31`, so it is within `2^-19` of the true root and its
    /// floor within one of the result; `None` if not (never seen; then the division path).
    #[inline]
    fn std_raw_root(&self) -> Option<u64> {
        let n = u64::from(self.n);
        let w = self.scaled_variance();
        // W < 2^126: both halves of a split at bit 63 convert as signed 64-bit integers.
        let w_f = ((w >> 63) as i64) as f64 * 9_223_372_036_854_775_808.0
            + ((w as u64 & (u64::MAX >> 1)) as i64) as f64;
        // std < 2^31 raw: the clamp only keeps the products below in 64 bits.
        let s = ((libm::sqrt(w_f) * (1.0 / n as f64)) as i64).clamp(0, 1 << 31) as u64;
        // s + 2 <= 2^31 + 2 and n < 2^32: s n < 2^64.
        floor_near(s, |s| {
            let sn = u128::from(s * n);
            Some(sn * sn <= w)
        })
    }

    /// `floor(std)` in raw units given `(m, r)`: on hosts with a hardware square root
    /// [`std_raw_root`](Self::std_raw_root), otherwise (or if its estimate is off) the root of
    /// [`variance_raw_from`](Self::variance_raw_from).
    #[inline]
    fn std_raw_from(&self, (m, r): (i64, u32)) -> u64 {
        let fast = if cfg!(rrs_hard_sqrt) { self.std_raw_root() } else { None };
        fast.unwrap_or_else(|| crate::q16::isqrt(self.variance_raw_from((m, r))))
    }
}

impl Moments<I16F16> for ExactMoments32 {
    const EMPTY: Self = Self { n: 0, sum_sq_hi: 0, sum: 0, sum_sq_lo: 0 };
    type Suffix = ();
    const NO_SUFFIX: () = ();

    #[inline]
    fn count(&self) -> u64 {
        u64::from(self.n)
    }

    #[inline]
    fn push(&mut self, x: I16F16) {
        if self.n == Self::MAX_COUNT {
            return;
        }
        let raw = x.to_bits();
        let a = raw.unsigned_abs();
        self.n += 1;
        self.sum += i64::from(raw);
        self.set_sum_sq(self.sum_sq() + u128::from(u64::from(a) * u64::from(a)));
    }

    fn merge(&mut self, other: &Self) {
        match self.n.checked_add(other.n) {
            Some(n) => {
                self.n = n;
                self.sum += other.sum;
                self.set_sum_sq(self.sum_sq() + other.sum_sq());
            }
            None if other.n > self.n => *self = *other,
            None => {}
        }
    }

    #[inline]
    fn mean(&self) -> I16F16 {
        if self.n == 0 {
            return I16F16::ZERO;
        }
        I16F16::from_raw(i128::from(crate::q16::div_round(self.sum, self.n)))
    }

    #[inline]
    fn mean_of_mean_std(&self) -> I16F16 {
        // The same division and rounding as `mean_std` (tested).
        self.mean()
    }

    #[inline]
    fn variance(&self) -> I16F16 {
        // Raw units squared to raw units: drop 16 bits, rounding down.
        let v = self.variance_raw() >> 16;
        I16F16::from_bits(v.min(i32::MAX as u64) as i32)
    }

    #[inline]
    fn std(&self) -> I16F16 {
        self.mean_std().1
    }

    #[inline]
    fn mean_std(&self) -> (I16F16, I16F16) {
        if self.n == 0 {
            return (I16F16::ZERO, I16F16::ZERO);
        }
        // One division of S by n serves both.
        let (m, r) = crate::q16::div_euclid(self.sum, self.n);
        let mean = if r >= self.n - r { m + 1 } else { m };
        let std = self.std_raw_from((m, r));
        // |mean| <= 2^31 - 1 rounded up at most to 2^31 only if every x were 2^31: impossible.
        (
            I16F16::from_bits(mean.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32),
            I16F16::from_bits(std.min(i32::MAX as u64) as i32),
        )
    }

    #[inline]
    fn is_saturated(&self) -> bool {
        self.n == Self::MAX_COUNT
    }

    window_by_exact_removal!(I16F16);
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The state of `n` samples with sum `S` and the smallest `Q >= (s n)^2 + k n + S^2` that
    /// makes `W = n Q - S^2` an integer state: `W` within `n` of `(s n)^2 + k n`, so `sqrt(W) /
    /// n` lies within `2^-31` of an integer: where a float root is most likely to floor wrong.
    fn near_square(n: u32, sum: i64, s: u64, k: i8) -> Option<ExactMoments32> {
        let n128 = u128::from(n);
        let base = (i128::from(s) * i128::from(n)).pow(2) + i128::from(k) * i128::from(n);
        let num = base + i128::from(sum).pow(2);
        let q = u128::try_from(num).ok()?.div_ceil(n128);
        // Real samples: |S| <= n 2^31 and Q <= n 2^62 (every |x| <= 2^31).
        // and W >= 0.
        let fits = sum.unsigned_abs() <= u64::from(n) << 31
            && q <= n128 << 62
            && q * n128 >= u128::from(sum.unsigned_abs()).pow(2);
        fits.then_some(ExactMoments32 { n, sum, sum_sq_lo: q as u64, sum_sq_hi: (q >> 64) as u32 })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]

        /// The division-free root equals the root of the exact variance (the division path),
        /// also where `sqrt(W) / n` is within `2^-31` of an integer.
        #[test]
        fn root_equals_the_division_path(
            n in prop_oneof![1u32..4, 1u32..5000, any::<u32>().prop_map(|n| n.max(1))],
            mean in any::<i32>(),
            offset in any::<u32>(),
            s in prop_oneof![0u64..4, 0u64..1 << 20, 0u64..=1 << 31],
            k in -2i8..3,
        ) {
            let sum = i64::from(mean) * i64::from(n) + i64::from(offset % n);
            let Some(m) = near_square(n, sum, s, k) else { return Ok(()) };
            let want = crate::q16::isqrt(m.variance_raw_from(crate::q16::div_euclid(m.sum, m.n)));
            let got = m.std_raw_root();
            prop_assert!(got.is_some(), "no root for n {} S {} s {} k {}", n, sum, s, k);
            prop_assert_eq!(got.unwrap(), want, "n {} S {} s {} k {}", n, sum, s, k);
        }
    }

    #[test]
    fn count_saturates_instead_of_wrapping() {
        let x = I16F16::MAX;
        let a = u64::from(x.to_bits().unsigned_abs());
        let n = ExactMoments32::MAX_COUNT - 1;
        // n samples of MAX: the sums at the limit.
        let sq = u128::from(n) * u128::from(a * a);
        let mut m = ExactMoments32 {
            n,
            sum: i64::from(n) * i64::from(x.to_bits()),
            sum_sq_lo: sq as u64,
            sum_sq_hi: (sq >> 64) as u32,
        };
        assert_eq!(m.mean_std(), (I16F16::MAX, I16F16::ZERO));
        m.push(I16F16::MIN);
        assert_eq!(m.count(), u64::from(u32::MAX));
        let full = m;
        // Beyond the limit: nothing changes.
        m.push(I16F16::MIN);
        assert_eq!(m, full);
        let (mean, std) = m.mean_std();
        assert!(mean > I16F16::from_num(32767) && std < I16F16::from_num(1.01));
        // A merge beyond it keeps the larger part.
        let mut small = ExactMoments32::EMPTY;
        small.push(I16F16::ONE);
        small.merge(&full);
        assert_eq!(small, full);
        m.merge(&small);
        assert_eq!(m, full);
    }
}
