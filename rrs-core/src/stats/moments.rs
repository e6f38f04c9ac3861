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
        // Two passes: the mean first, then squared deviations from it.
        let mut acc = Self::EMPTY;
        for &x in xs {
            acc.n += 1;
            acc.mean = acc.mean + (x - acc.mean) / T::from_count(acc.n);
        }
        let mut m2 = T::ZERO;
        for &x in xs {
            let d = x - acc.mean;
            m2 = m2 + d * d;
        }
        acc.m2 = m2;
        acc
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

    /// [`variance_raw`](Self::variance_raw) given `(m, r) = div_rem_euclid(S, n)`, `n > 0`.
    fn variance_raw_from(&self, (m, r): (i128, i128)) -> Option<u128> {
        if self.sum_sq == i128::MAX {
            return None;
        }
        let n = i128::from(self.n);
        let d = self
            .sum_sq
            .wrapping_sub(n.wrapping_mul(m.wrapping_mul(m)))
            .wrapping_sub(2i128.wrapping_mul(m).wrapping_mul(r)) as u128;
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
        Ok(v) => u128::from(v.isqrt()),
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
        std_of(self.variance_raw())
    }

    #[inline]
    fn mean_std(&self) -> (T, T) {
        if self.n == 0 {
            return (T::ZERO, T::ZERO);
        }
        // One division of S by n serves both.
        let (m, r) = div_rem_euclid(self.sum, self.n);
        let mean = if 2 * r >= i128::from(self.n) { m + 1 } else { m };
        (T::from_raw(mean), std_of(self.variance_raw_from((m, r))))
    }
}

/// The standard deviation from a raw variance (`MAX` once saturated).
#[cfg(feature = "fixed")]
#[inline]
fn std_of<T: Fixed>(variance_raw: Option<u128>) -> T {
    match variance_raw {
        Some(v) => T::from_raw(isqrt(v) as i128),
        None => T::MAX,
    }
}
