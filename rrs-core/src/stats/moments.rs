//! Count, mean and population variance, the part of the statistics that is not an extreme.
//!
//! * Floats: Welford's update, Chan et al.'s merge, and the reverse update for removals (which
//!   drifts: [`Moments::DRIFTS`] tells a window to rebuild from its samples now and then).
//! * Fixed point: exact integer sums of the raw values and their squares, so adding, removing
//!   and merging are exact, and mean and standard deviation are rounded only once.

#[cfg(feature = "fixed")]
use core::marker::PhantomData;

use num_traits::Float;

#[cfg(feature = "fixed")]
use fixed::types::I16F16;

#[cfg(feature = "fixed")]
use crate::num::Fixed;
use crate::num::Real;

/// An accumulator of count, mean and population variance (ddof = 0).
///
/// `mean`, `variance` and `std` of an empty accumulator are 0; [`crate::stats::Statistics`]
/// turns that case into `None`.
pub trait Moments<T>: Copy + core::fmt::Debug + PartialEq {
    /// No samples.
    const EMPTY: Self;
    /// Whether [`pop`](Self::pop) accumulates rounding error (floats), so that a window must
    /// rebuild the accumulator from its samples periodically.
    const DRIFTS: bool;
    /// Number of samples.
    fn count(&self) -> u64;
    /// Adds a sample.
    fn push(&mut self, x: T);
    /// Removes a sample that was pushed before.
    fn pop(&mut self, x: T);
    /// Replaces a sample that was pushed before by a new one (a full window's step): the same
    /// as `pop(old)` then `push(new)`.
    #[inline]
    fn replace(&mut self, old: T, new: T) {
        self.pop(old);
        self.push(new);
    }
    /// Adds all samples of `other`.
    fn merge(&mut self, other: &Self);
    /// The accumulator of exactly these samples, computed as accurately as the type allows.
    fn of_slice(xs: &[T]) -> Self;
    /// Arithmetic mean.
    fn mean(&self) -> T;
    /// Population variance.
    fn variance(&self) -> T;
    /// Population standard deviation.
    fn std(&self) -> T;
    /// `(mean, std)` together (cheaper than apart in fixed point).
    #[inline]
    fn mean_std(&self) -> (T, T) {
        (self.mean(), self.std())
    }
}

/// Welford's running mean and sum of squared deviations.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Welford<T> {
    n: u64,
    mean: T,
    m2: T,
}

impl<T: Float + Real> Moments<T> for Welford<T> {
    const EMPTY: Self = Self { n: 0, mean: T::ZERO, m2: T::ZERO };
    const DRIFTS: bool = true;

    #[inline]
    fn count(&self) -> u64 {
        self.n
    }

    #[inline]
    fn push(&mut self, x: T) {
        self.n += 1;
        let d = x - self.mean;
        self.mean = self.mean + d / T::from_count(self.n);
        self.m2 = self.m2 + d * (x - self.mean);
    }

    #[inline]
    fn pop(&mut self, x: T) {
        if self.n <= 1 {
            *self = Self::EMPTY;
            return;
        }
        self.n -= 1;
        let d = x - self.mean;
        self.mean = self.mean - d / T::from_count(self.n);
        self.m2 = self.m2 - d * (x - self.mean);
    }

    #[inline]
    fn replace(&mut self, old: T, new: T) {
        // At constant n: one division instead of two, and no intermediate n - 1 state.
        if self.n == 0 {
            self.push(new);
            return;
        }
        let mean = self.mean + (new - old) / T::from_count(self.n);
        self.m2 = self.m2 + (new - old) * ((new - mean) + (old - self.mean));
        self.mean = mean;
    }

    fn merge(&mut self, other: &Self) {
        if other.n == 0 {
            return;
        }
        if self.n == 0 {
            *self = *other;
            return;
        }
        let n = self.n + other.n;
        let (na, nb, nt) = (T::from_count(self.n), T::from_count(other.n), T::from_count(n));
        let d = other.mean - self.mean;
        self.mean = self.mean + d * (nb / nt);
        self.m2 = self.m2 + other.m2 + d * d * (na * (nb / nt));
        self.n = n;
    }

    fn of_slice(xs: &[T]) -> Self {
        // Two passes (the corrected two-pass algorithm of Chan, Golub and LeVeque): the mean
        // from the sum, then the squared deviations from it, less the square of the
        // deviations' sum over n (which removes the mean's rounding error to first order).
        if xs.is_empty() {
            return Self::EMPTY;
        }
        let n = T::from_count(xs.len() as u64);
        let [sum] = lane_sums(xs, |x| [x]);
        let mean = sum / n;
        let [dev, sq] = lane_sums(xs, |x| [x - mean, (x - mean) * (x - mean)]);
        let m2 = sq - dev * dev / n;
        Self { n: xs.len() as u64, mean: mean + dev / n, m2: Float::max(m2, T::ZERO) }
    }

    #[inline]
    fn mean(&self) -> T {
        self.mean
    }

    #[inline]
    fn variance(&self) -> T {
        if self.n == 0 {
            return T::ZERO;
        }
        // Removals can leave a tiny negative m2 behind: clamp.
        Float::max(self.m2, T::ZERO) / T::from_count(self.n)
    }

    #[inline]
    fn std(&self) -> T {
        Float::sqrt(self.variance())
    }
}

/// Sums of `K` functions of the samples, each in [`LANES`] interleaved partial sums:
/// independent additions that the processor overlaps (one running sum is a chain of
/// dependent additions), and a smaller rounding error than one running sum.
#[inline]
fn lane_sums<T: Real, const K: usize>(xs: &[T], f: impl Fn(T) -> [T; K]) -> [T; K] {
    let mut lanes = [[T::ZERO; LANES]; K];
    let mut chunks = xs.chunks_exact(LANES);
    for chunk in &mut chunks {
        for (i, &x) in chunk.iter().enumerate() {
            for (lane, v) in lanes.iter_mut().zip(f(x)) {
                lane[i] = lane[i].sat_add(v);
            }
        }
    }
    let mut out = [T::ZERO; K];
    for &x in chunks.remainder() {
        for (o, v) in out.iter_mut().zip(f(x)) {
            *o = o.sat_add(v);
        }
    }
    for (o, lane) in out.iter_mut().zip(&lanes) {
        *o = lane.iter().fold(*o, |acc, &l| acc.sat_add(l));
    }
    out
}

/// Partial sums per [`lane_sums`].
const LANES: usize = 8;

/// Exact sums of raw fixed-point values `S = sum(x)` and squares `Q = sum(x^2)` in `i128`.
///
/// * Add, remove and merge are exact integer operations.
/// * `mean` is `S / n` rounded to nearest (ties up); `std` is the exact population standard
///   deviation rounded **down** to one LSB, computed from `n`, `S` and `Q` without leaving 128-bit
///   integers (see [`ExactMoments::variance_raw`]).
/// * Limits: `S` never overflows (`|x| < 2^63` raw, `n < 2^64`). `Q` is exact for `I16F16`
///   always (`x^2 < 2^62` raw); for `I32F32` while `sum(r^2) < 2^63` in real units (e.g.
///   `10^6` rewards of magnitude up to `3 * 10^6`). Beyond that `Q` saturates and `variance`
///   and `std` saturate to the type's `MAX`, and stay there; nothing wraps.
#[cfg(feature = "fixed")]
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ExactMoments<T> {
    n: u64,
    sum: i128,
    sum_sq: i128,
    _t: PhantomData<T>,
}

#[cfg(feature = "fixed")]
impl<T: Fixed> ExactMoments<T> {
    /// `floor(variance)` in raw units squared (`2^-2F`), or `None` once `Q` has saturated.
    ///
    /// With `S = n m + r` (`0 <= r < n`), `D = Q - n m^2 - 2 m r = sum((x - m)^2)` is exact in
    /// wrapping 128-bit arithmetic because the true `D` fits; then with `D = n q + s`,
    /// `variance = q + (s n - r^2) / n^2`, whose second term lies in `(-1, 1)`.
    pub fn variance_raw(&self) -> Option<u128> {
        if self.n == 0 {
            return Some(0);
        }
        self.variance_raw_from(div_rem_euclid(self.sum, self.n))
    }

    /// `D = sum((x - m)^2) = Q - n m^2 - 2 m r`, exact in wrapping 128-bit arithmetic because
    /// the true `D` fits, given `(m, r) = div_rem_euclid(S, n)`.
    #[inline]
    fn deviations(&self, (m, r): (i128, i128)) -> u128 {
        let n = i128::from(self.n);
        self.sum_sq
            .wrapping_sub(n.wrapping_mul(m.wrapping_mul(m)))
            .wrapping_sub(2i128.wrapping_mul(m).wrapping_mul(r)) as u128
    }

    /// [`variance_raw`](Self::variance_raw) given `(m, r) = div_rem_euclid(S, n)`, `n > 0`.
    fn variance_raw_from(&self, (m, r): (i128, i128)) -> Option<u128> {
        if self.sum_sq == i128::MAX {
            return None;
        }
        let d = self.deviations((m, r));
        let nu = u128::from(self.n);
        let (q, s) = match u64::try_from(d) {
            // The common case: 64-bit division is several times faster than 128-bit.
            Ok(d) => ((d / self.n) as u128, (d % self.n) as u128),
            Err(_) => {
                let (q, s) = crate::wide::div_rem(d, self.n);
                (q, u128::from(s))
            }
        };
        let r = r as u128;
        Some(if s * nu < r * r { q.saturating_sub(1) } else { q })
    }

    /// `floor(std)` in raw units given `(m, r)` (`None` once `Q` has saturated): the root of
    /// [`variance_raw_from`](Self::variance_raw_from), or on hosts with a hardware square
    /// root first [`std_raw_float`], which skips the wide division.
    #[inline]
    fn std_raw_from(&self, (m, r): (i128, i128)) -> Option<u128> {
        if cfg!(rrs_hard_sqrt) && self.sum_sq != i128::MAX {
            let d = self.deviations((m, r));
            if let Some(s) = std_raw_float(self.n, d, r as u64) {
                return Some(u128::from(s));
            }
        }
        self.variance_raw_from((m, r)).map(isqrt)
    }
}

/// `floor(sqrt(V))` for the variance `V = (n D - r^2) / n^2` (raw units squared; `D` the sum of
/// squared deviations about `m`, `S = n m + r`), from the `f64` root of `D / n` and an exact
/// check, without dividing `D` by `n`: `s^2 <= V` exactly when `(s n)^2 + r^2 <= n D`. The
/// estimate (`sqrt(D * (1 / n))`, a few roundings of `2^-53`) is within one of the result while
/// `V < 2^104`; `None` when it is not, or when the check's products leave 128 bits (large
/// counts or deviations): then the division path.
#[cfg(feature = "fixed")]
#[inline]
fn std_raw_float(n: u64, d: u128, r: u64) -> Option<u64> {
    // 1 / n first: it does not wait for D, so D's chain has a product where it had a quotient.
    let inv_n = 1.0 / n as f64;
    let nd = d.checked_mul(u128::from(n))?;
    let r2 = u128::from(r) * u128::from(r);
    let within = |s: u64| -> Option<bool> {
        let sn = u64::try_from(u128::from(s) * u128::from(n)).ok()?;
        Some((u128::from(sn) * u128::from(sn)).checked_add(r2)? <= nd)
    };
    let estimate = libm::sqrt(crate::wide::to_f64(d) * inv_n) as u64;
    if within(estimate)? {
        let up = estimate.checked_add(1)?;
        if !within(up)? {
            Some(estimate)
        } else if !within(up.checked_add(1)?)? {
            Some(up)
        } else {
            None
        }
    } else {
        let down = estimate.checked_sub(1)?;
        if within(down)? { Some(down) } else { None }
    }
}

/// `(a.div_euclid(n), a.rem_euclid(n))`, in 64-bit arithmetic whenever `a` fits.
#[cfg(feature = "fixed")]
#[inline]
pub(crate) fn div_rem_euclid(a: i128, n: u64) -> (i128, i128) {
    match (i64::try_from(a), i64::try_from(n)) {
        (Ok(a), Ok(n)) => (i128::from(a.div_euclid(n)), i128::from(a.rem_euclid(n))),
        // 128 by 64 bits, without the compiler's u128 division (large on 32-bit cores).
        _ => {
            let (q, r) = crate::wide::div_rem_euclid(a, n);
            (q, i128::from(r))
        }
    }
}

/// `a / n` rounded to nearest, ties up (`n > 0`).
#[cfg(feature = "fixed")]
#[inline]
pub(crate) fn div_round(a: i128, n: u64) -> i128 {
    let (q, r) = div_rem_euclid(a, n);
    if 2 * r >= i128::from(n) { q + 1 } else { q }
}

/// Integer square root, in 64-bit arithmetic whenever `v` fits.
#[cfg(feature = "fixed")]
#[inline]
fn isqrt(v: u128) -> u128 {
    match u64::try_from(v) {
        Ok(v) => u128::from(crate::q16::isqrt(v)),
        // Without the compiler's u128 root (large on 32-bit cores); equal results.
        Err(_) => crate::wide::isqrt(v),
    }
}

#[cfg(feature = "fixed")]
impl<T: Fixed> Moments<T> for ExactMoments<T> {
    const EMPTY: Self = Self { n: 0, sum: 0, sum_sq: 0, _t: PhantomData };
    const DRIFTS: bool = false;

    #[inline]
    fn count(&self) -> u64 {
        self.n
    }

    #[inline]
    fn push(&mut self, x: T) {
        let raw = i128::from(x.to_raw());
        self.n += 1;
        self.sum += raw;
        self.sum_sq = self.sum_sq.saturating_add(raw * raw);
    }

    #[inline]
    fn pop(&mut self, x: T) {
        if self.n == 0 {
            return;
        }
        let raw = i128::from(x.to_raw());
        self.n -= 1;
        self.sum -= raw;
        if self.sum_sq != i128::MAX {
            self.sum_sq -= raw * raw;
        }
    }

    fn merge(&mut self, other: &Self) {
        self.n += other.n;
        self.sum += other.sum;
        self.sum_sq = if other.sum_sq == i128::MAX {
            i128::MAX
        } else {
            self.sum_sq.saturating_add(other.sum_sq)
        };
    }

    fn of_slice(xs: &[T]) -> Self {
        let mut acc = Self::EMPTY;
        for &x in xs {
            acc.push(x);
        }
        acc
    }

    #[inline]
    fn mean(&self) -> T {
        if self.n == 0 {
            return T::ZERO;
        }
        T::from_raw(div_round(self.sum, self.n))
    }

    #[inline]
    fn variance(&self) -> T {
        // Raw units squared to raw units: drop FRAC_BITS, rounding down.
        match self.variance_raw() {
            Some(v) => T::from_raw((v >> T::FRAC_BITS).min(i128::MAX as u128) as i128),
            None => T::MAX,
        }
    }

    #[inline]
    fn std(&self) -> T {
        self.mean_std().1
    }

    #[inline]
    fn mean_std(&self) -> (T, T) {
        if self.n == 0 {
            return (T::ZERO, T::ZERO);
        }
        // One division of S by n serves both.
        let (m, r) = div_rem_euclid(self.sum, self.n);
        let mean = if 2 * r >= i128::from(self.n) { m + 1 } else { m };
        (T::from_raw(mean), std_of(self.std_raw_from((m, r))))
    }
}

/// The standard deviation from its raw floor (`MAX` once saturated).
#[cfg(feature = "fixed")]
#[inline]
fn std_of<T: Fixed>(std_raw: Option<u128>) -> T {
    match std_raw {
        Some(s) => T::from_raw(s as i128),
        None => T::MAX,
    }
}

/// Exact sums for `I16F16` in 64-bit and 96-bit integers: count `n` (`u32`), `S = sum(x)`
/// (`i64`) and `Q = sum(x^2)` (96 bits: a `u64` and a `u32` with carry), raw values.
///
/// The same guarantees as [`ExactMoments`] (exact add, remove and merge; mean rounded to
/// nearest, ties up; std the exact population standard deviation rounded down to one LSB) in 24
/// bytes instead of 40, and without 128-bit multiplication or division: the variance is
/// computed from `n`, `S` and `Q` with 32 x 32 -> 64-bit products and 32-bit-digit division.
///
/// Limit: exact for up to `2^32 - 1` samples (`|S| < 2^63`, `Q < 2^94`), that is 49 days of
/// rewards at 1 kHz. The count saturates there: further pushes leave count, mean and std
/// unchanged (those of the first `2^32 - 1` samples; the extremes of
/// [`RunningStats`](crate::RunningStats) keep updating), and a merge whose total would exceed
/// it keeps the accumulator of the larger part. Nothing wraps.
#[cfg(feature = "fixed")]
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ExactMoments32 {
    n: u32,
    sum_sq_hi: u32,
    sum: i64,
    sum_sq_lo: u64,
}

#[cfg(feature = "fixed")]
impl ExactMoments32 {
    /// The most samples the sums hold exactly; the count saturates here.
    pub const MAX_COUNT: u32 = u32::MAX;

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

    /// `floor(variance)` in raw units squared (`2^-32`); always `Some` (the `Option` matches
    /// [`ExactMoments::variance_raw`]).
    ///
    /// With `S = n m + r` (`0 <= r < n`), `D = Q - n m^2 - 2 m r = sum((x - m)^2) < n 2^64` is
    /// exact in wrapping 128-bit additions; with `D = n q + s`, `variance = q + (s n - r^2) /
    /// n^2`, whose second term lies in `(-1, 1)`.
    pub fn variance_raw(&self) -> Option<u64> {
        if self.n == 0 {
            return Some(0);
        }
        Some(self.variance_raw_from(crate::q16::div_euclid(self.sum, self.n)))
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

    /// `floor(std)` in raw units given `(m, r)`: on hosts with a hardware square root
    /// [`std_raw_float`] (always in its range here: `n < 2^32`, `D < n 2^64`) unless its
    /// estimate is off, otherwise the root of [`variance_raw_from`](Self::variance_raw_from).
    #[inline]
    fn std_raw_from(&self, (m, r): (i64, u32)) -> u64 {
        let fast = cfg!(rrs_hard_sqrt)
            .then(|| std_raw_float(u64::from(self.n), self.deviations((m, r)), u64::from(r)))
            .flatten();
        fast.unwrap_or_else(|| crate::q16::isqrt(self.variance_raw_from((m, r))))
    }
}

#[cfg(feature = "fixed")]
impl Moments<I16F16> for ExactMoments32 {
    const EMPTY: Self = Self { n: 0, sum_sq_hi: 0, sum: 0, sum_sq_lo: 0 };
    const DRIFTS: bool = false;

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

    #[inline]
    fn pop(&mut self, x: I16F16) {
        if self.n == 0 {
            return;
        }
        let raw = x.to_bits();
        let a = raw.unsigned_abs();
        self.n -= 1;
        self.sum -= i64::from(raw);
        self.set_sum_sq(self.sum_sq().wrapping_sub(u128::from(u64::from(a) * u64::from(a))));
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

    fn of_slice(xs: &[I16F16]) -> Self {
        let mut acc = Self::EMPTY;
        for &x in xs {
            acc.push(x);
        }
        acc
    }

    #[inline]
    fn mean(&self) -> I16F16 {
        if self.n == 0 {
            return I16F16::ZERO;
        }
        I16F16::from_raw(i128::from(crate::q16::div_round(self.sum, self.n)))
    }

    #[inline]
    fn variance(&self) -> I16F16 {
        // Raw units squared to raw units: drop 16 bits, rounding down.
        let v = self.variance_raw().unwrap_or(0) >> 16;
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
}

#[cfg(all(test, feature = "fixed"))]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// `floor(sqrt(V))` by the division path: `floor(V)` from `D / n`, then the `u128` root.
    fn std_by_division(n: u64, d: u128, r: u64) -> u64 {
        let (q, s) = (d / u128::from(n), d % u128::from(n));
        let v = if s * u128::from(n) < u128::from(r) * u128::from(r) { q - 1 } else { q };
        v.isqrt() as u64
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]

        #[test]
        fn std_raw_float_equals_the_division_path(
            n in prop_oneof![1u64..4, 1u64..5000, 1u64..1 << 40, any::<u64>().prop_map(|n| n.max(1))],
            r_frac in 0.0f64..1.0,
            v in prop_oneof![any::<u64>().prop_map(u128::from), any::<u128>(), (any::<u64>(), 0u32..64).prop_map(|(x, s)| u128::from(x) << s)],
            near in any::<bool>(),
        ) {
            let r = ((n as f64 * r_frac) as u64).min(n - 1);
            // D from a variance (or from a perfect square, the root's edge) and the remainder's
            // term, kept at V >= 0 as for real samples; skipped where n D overflows.
            let v = if near { let s = v.isqrt(); s * s } else { v };
            let Some(d) = v.checked_mul(u128::from(n)).and_then(|nd| nd.checked_add((u128::from(r) * u128::from(r)).div_ceil(u128::from(n)))) else {
                return Ok(());
            };
            for d in [d, d.saturating_sub(1).max((u128::from(r) * u128::from(r)).div_ceil(u128::from(n))), d + 1] {
                if let Some(s) = std_raw_float(n, d, r) {
                    prop_assert_eq!(s, std_by_division(n, d, r), "n {} d {} r {}", n, d, r);
                }
            }
        }
    }

    fn samples() -> impl Strategy<Value = Vec<i64>> {
        let raw = prop_oneof![
            -(4i64 << 32)..4i64 << 32,
            Just(i64::from(i32::MAX)),
            Just(i64::from(i32::MIN)),
            any::<i32>().prop_map(i64::from),
            -3i64..3,
        ];
        proptest::collection::vec(raw, 1..300)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2_000))]

        /// Both accumulators' standard deviation (float root where the host has one) equals
        /// the root of their exact variance.
        #[test]
        fn std_equals_the_root_of_the_variance(raw in samples()) {
            use fixed::types::I32F32;
            let mut wide = ExactMoments::<I32F32>::EMPTY;
            let mut narrow = ExactMoments32::EMPTY;
            for &x in &raw {
                wide.push(I32F32::from_bits(x));
                narrow.push(I16F16::from_bits(x.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32));
                let want = wide.variance_raw().map_or(u128::MAX, |v| v.isqrt());
                prop_assert_eq!(u128::from(wide.std().to_bits() as u64), want.min(i64::MAX as u128));
                let want = narrow.variance_raw().unwrap().isqrt();
                prop_assert_eq!(narrow.mean_std().1.to_bits() as u64, want.min(i32::MAX as u64));
            }
        }
    }

    #[test]
    fn std_raw_float_takes_the_common_case() {
        // A window of rewards of magnitude ~4 in I32F32: the float path answers.
        let (n, r) = (1000u64, 999u64);
        let d = 5u128 << 64 | 12_345;
        assert_eq!(
            std_raw_float(n, d * u128::from(n), r),
            Some(std_by_division(n, d * u128::from(n), r))
        );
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
