//! Count, mean and population variance, the part of the statistics that is not an extreme.
//!
//! * Floats ([`Welford`]): Welford's recurrence for the sum of squared deviations, on a mean
//!   taken from a Kahan-compensated sum, with that sum of squares compensated too: the error
//!   stays at a few units in the last place, whatever the count.
//! * Fixed point ([`ExactMoments`], [`ExactMoments32`]): exact integer sums of the raw values
//!   and their squares, so adding, removing and merging are exact, and mean and standard
//!   deviation are rounded only once.
//!
//! A window ([`crate::WindowStats`]) uses them differently per family
//! ([`Moments::window_step`]): exact sums remove the evicted reward; floats never remove
//! anything (a removal cancels catastrophically once a large reward leaves) and instead merge
//! the moments of the part of the last lap still in the window, computed when that lap ended,
//! with those of the current lap.

/// The window methods of an accumulator with exact removal (`pop`): a step removes the evicted
/// reward and adds the new one; there is no lap state. For the impls of `Moments<$t>`.
#[cfg(feature = "fixed")]
macro_rules! window_by_exact_removal {
    ($t:ty) => {
        #[inline]
        fn window_step(&mut self, evicted: Option<$t>, x: $t) {
            if let Some(old) = evicted {
                self.pop(old);
            }
            self.push(x);
        }

        #[inline]
        fn window_end_lap(&mut self, _ring: &[$t], _suffix: &mut [()]) {}

        #[inline]
        fn window_mean_std(&self, _suffix: &(), _count: u64, _len: u64) -> ($t, $t) {
            self.mean_std()
        }

        #[inline]
        fn window_mean(&self, _suffix: &(), _count: u64, _len: u64) -> $t {
            self.mean_of_mean_std()
        }
    };
}

#[cfg(feature = "fixed")]
mod exact;
#[cfg(feature = "fixed")]
mod exact32;
mod float;

#[cfg(feature = "fixed")]
pub use exact::ExactMoments;
#[cfg(feature = "fixed")]
pub use exact32::ExactMoments32;
pub use float::{Suffix, Welford};

/// An accumulator of count, mean and population variance (ddof = 0).
///
/// `mean`, `variance` and `std` of an empty accumulator are 0; [`crate::stats::Statistics`]
/// turns that case into `None`.
pub trait Moments<T>: Copy + core::fmt::Debug + PartialEq {
    /// No samples.
    const EMPTY: Self;
    /// What a window keeps for each slot of its last lap: the moments of the lap's suffix that
    /// starts there (floats), or nothing (`()`) where removal is exact.
    type Suffix: Copy + core::fmt::Debug;
    /// The suffix slot of a window whose first lap has not ended.
    const NO_SUFFIX: Self::Suffix;
    /// Number of samples.
    fn count(&self) -> u64;
    /// Adds a sample (ignored once [`is_saturated`](Self::is_saturated)).
    fn push(&mut self, x: T);
    /// Adds all samples of `other`.
    fn merge(&mut self, other: &Self);
    /// The accumulator of exactly these samples.
    #[inline]
    fn of_slice(xs: &[T]) -> Self
    where
        T: Copy,
    {
        let mut acc = Self::EMPTY;
        for &x in xs {
            acc.push(x);
        }
        acc
    }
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
    /// `mean_std().0`, bit for bit, without computing the standard deviation where that costs
    /// (fixed point: a division and an integer root). The default computes both.
    #[inline]
    fn mean_of_mean_std(&self) -> T {
        self.mean_std().0
    }
    /// Whether the count has reached the most samples the accumulator holds exactly, so that
    /// further pushes are ignored (only [`ExactMoments32`], at `2^32 - 1`; the others count to
    /// `2^64 - 1`, 584 years at 1 GHz).
    #[inline]
    fn is_saturated(&self) -> bool {
        false
    }

    /// Whether the sums are finite (floats; always in fixed point, whose sums are exact).
    #[inline]
    fn is_finite(&self) -> bool {
        true
    }
    /// Whether a window of `capacity` rewards takes `x`: floats `x^2 <= MAX / (8 capacity)`,
    /// so that every sum, suffix and merge of the window stays finite (a lap's sum of squared
    /// deviations is below `capacity (2 max|x|)^2 <= MAX / 2`); fixed point every value.
    #[inline]
    fn window_accepts(_x: T, _capacity: usize) -> bool {
        true
    }

    /// A window step: `x` enters and, once the window is full, `evicted` leaves. Exact sums
    /// remove `evicted`; floats add `x` to the current lap's accumulator (the evicted reward is
    /// simply no longer part of the suffix that [`window_mean_std`](Self::window_mean_std)
    /// reads).
    fn window_step(&mut self, evicted: Option<T>, x: T);
    /// The end of a lap: `ring` holds the window's rewards oldest first; floats set
    /// `suffix[i]` to the moments of `ring[i..]` and start a new lap (exact sums: nothing).
    fn window_end_lap(&mut self, ring: &[T], suffix: &mut [Self::Suffix]);
    /// Mean and standard deviation of a window made of the last lap's suffix `suffix` (of
    /// `count` rewards; `count = 0` before the first lap has ended) and `self`'s rewards;
    /// `len = count + self.count()`, the window's length, passed in because a full window's is
    /// the constant `N` (so that its reciprocal is one too).
    fn window_mean_std(&self, suffix: &Self::Suffix, count: u64, len: u64) -> (T, T);
    /// `window_mean_std(suffix, count, len).0`, bit for bit, without the standard deviation
    /// where that costs (see [`mean_of_mean_std`](Self::mean_of_mean_std)). The default
    /// computes both.
    #[inline]
    fn window_mean(&self, suffix: &Self::Suffix, count: u64, len: u64) -> T {
        self.window_mean_std(suffix, count, len).0
    }
}
