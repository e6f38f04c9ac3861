//! Float moments: Welford's recurrence on a compensated mean, and the window's suffix moments.

use num_traits::Float;

use super::Moments;
use crate::num::Real;
use crate::stats::sum::{CompensatedSum, Sum};

/// Count, mean and sum of squared deviations of float samples, accurate to a few units in the
/// last place whatever the count.
///
/// * The sum of the samples is Kahan-compensated and the mean is that sum over the count,
///   rounded once: `|mean - exact| <= 2 eps mean(|x|) + O(n eps^2)`, with no growth in `n` to
///   first order (a running mean `m += (x - m) / n` errs by `eps |m|` per step, `10^9` steps of
///   `f32` by about `10^-4`, and at `n = 5 10^7` new rewards barely move it).
/// * The sum of squared deviations `M2` grows by Welford's term `(x - m_old) (x - m_new)`
///   (non-negative, so no cancellation), into a compensated sum.
/// * [`merge`](Moments::merge) is Chan et al.'s formula.
/// * In a window ([`window_step`](Moments::window_step), the lap and suffix passes) the sums
///   are compensated by Neumaier's variant ([`CompensatedSum::add_bounded`]): a quarter of
///   Kahan's latency per sample, and safe there because a lap holds at most `N` samples.
/// * Both compensations leave a second-order term of at most about `n^2 eps^2 M` in the worst
///   arrangement of rounding errors (`M` the largest magnitude): for `f32`, one `eps M` at
///   `n` of a few thousand identical worst cases; random rounding leaves far less (`10^9`
///   rewards stay within `10^-7`).
///
/// 32 bytes for `f32`, 48 for `f64`. Sums must stay finite: for `f32`, `n |x| < 3.4e38` and
/// `n x^2 < 3.4e38` (for example `|x| < 1.8e14` at `n = 10^9`); the statistics refuse a reward
/// that would make them infinite ([`is_finite`](Moments::is_finite) on the updated copy;
/// [`Error::OutOfRange`](crate::Error::OutOfRange)).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Welford<T> {
    n: u64,
    sum: CompensatedSum<T>,
    mean: T,
    m2: CompensatedSum<T>,
}

/// The moments of a suffix of a window's last lap ([`Moments::Suffix`] of floats): its mean
/// and its sum of squared deviations, each rounded once; the count is the suffix's length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Suffix<T> {
    mean: T,
    m2: T,
}

impl<T: Float + Real> Welford<T> {
    /// `M2`, the sum of squared deviations from the mean (never negative).
    #[inline]
    fn m2(&self) -> T {
        Float::max(self.m2.value(), T::ZERO)
    }

    /// Adds a sample, with `add` as the compensated addition.
    #[inline(always)]
    fn push_by(&mut self, x: T, add: impl Fn(&mut CompensatedSum<T>, T)) {
        let old = self.mean;
        self.n += 1;
        add(&mut self.sum, x);
        // The loop-carried chains are the two compensated additions; the division and the
        // product wait for them but nothing waits for the division but the next product.
        self.mean = self.sum.value() / T::from_count(self.n);
        add(&mut self.m2, (x - old) * (x - self.mean));
    }

    /// [`push`](Moments::push) for a bounded number of samples (a window's lap, at most `N`),
    /// by [`CompensatedSum::add_bounded`]: a quarter of the latency per sample.
    #[inline]
    fn push_bounded(&mut self, x: T) {
        self.push_by(x, CompensatedSum::add_bounded);
    }
}

impl<T: Float + Real> Moments<T> for Welford<T> {
    const EMPTY: Self = Self { n: 0, sum: Sum::ZERO, mean: T::ZERO, m2: Sum::ZERO };
    type Suffix = Suffix<T>;
    const NO_SUFFIX: Suffix<T> = Suffix { mean: T::ZERO, m2: T::ZERO };

    #[inline]
    fn count(&self) -> u64 {
        self.n
    }

    #[inline]
    fn push(&mut self, x: T) {
        self.push_by(x, <CompensatedSum<T> as Sum<T>>::add);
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
        self.sum.add(other.sum.value());
        self.m2.add(other.m2());
        self.m2.add(d * d * (na * (nb / nt)));
        self.n = n;
        self.mean = self.sum.value() / nt;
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
        self.m2() / T::from_count(self.n)
    }

    #[inline]
    fn std(&self) -> T {
        Float::sqrt(self.variance())
    }

    #[inline]
    fn is_finite(&self) -> bool {
        // inf - inf is NaN: value() is finite only if both parts are.
        Real::is_finite(self.sum.value()) && Real::is_finite(self.m2.value())
    }

    #[inline]
    fn window_accepts(x: T, capacity: usize) -> bool {
        // Constant-folded bound; x * x is infinite for |x| beyond sqrt(MAX), and refused.
        x * x <= T::MAX / T::from_count(8 * capacity as u64)
    }

    #[inline]
    fn window_step(&mut self, _evicted: Option<T>, x: T) {
        self.push_bounded(x);
    }

    fn window_end_lap(&mut self, ring: &[T], suffix: &mut [Suffix<T>]) {
        // Backwards: after pushing ring[i], the accumulator holds exactly ring[i..].
        let mut acc = Self::EMPTY;
        for (&x, slot) in ring.iter().zip(suffix.iter_mut()).rev() {
            acc.push_bounded(x);
            *slot = Suffix { mean: acc.mean, m2: acc.m2() };
        }
        *self = Self::EMPTY;
    }

    #[inline]
    fn window_mean_std(&self, suffix: &Suffix<T>, count: u64, len: u64) -> (T, T) {
        debug_assert_eq!(len, count + self.n);
        if count == 0 {
            return (self.mean, self.std());
        }
        if self.n == 0 {
            return (suffix.mean, Float::sqrt(suffix.m2 / T::from_count(count)));
        }
        // Chan et al.'s merge of the suffix (a) and the current lap (b); every term of the
        // merged M2 is non-negative. One division, of counts only, which in a full window
        // (`len = N`) is a constant.
        let inv_n = T::ONE / T::from_count(len);
        let wb = T::from_count(self.n) * inv_n;
        let d = self.mean - suffix.mean;
        let mean = suffix.mean + d * wb;
        let m2 = suffix.m2 + self.m2() + d * d * (T::from_count(count) * wb);
        (mean, Float::sqrt(m2 * inv_n))
    }
}
