use crate::error::Error;
use crate::num::Real;
use crate::stats::moments::Moments;
use crate::stats::{Statistics, Summary};

/// Count, mean, population standard deviation, minimum and maximum of every reward pushed, in
/// constant memory (40 bytes for `f32`).
///
/// Floats ([`Welford`](crate::stats::moments::Welford)): a compensated mean and Welford's sum of
/// squared deviations, compensated too, so the error stays at a few units in the last place of
/// the rewards' magnitude however many there are (`f32`: within `10^-5` after `10^9` rewards);
/// [`merge`](Self::merge) is Chan et al.'s. Fixed point keeps exact integer sums (see
/// [`ExactMoments`](crate::stats::moments::ExactMoments) and
/// [`ExactMoments32`](crate::stats::moments::ExactMoments32) for the limits). Minimum and
/// maximum are exact.
///
/// # Examples
/// ```
/// use rrs_core::{RunningStats, Statistics};
///
/// let mut stats = RunningStats::<f32>::new();
/// for r in [1.0, 2.0, 3.0, 4.0] {
///     stats.push(r).unwrap();
/// }
/// let s = stats.summary().unwrap();
/// assert_eq!((s.count, s.min, s.max), (4, 1.0, 4.0));
/// assert!((s.mean - 2.5).abs() < 1e-6);
/// assert!((s.std - 1.25f32.sqrt()).abs() < 1e-6);
/// assert!(stats.push(f32::NAN).is_err());
/// assert_eq!(stats.count(), 4);
/// ```
///
/// With the `serde` feature the statistics serialize (moments and extremes), so that a
/// checkpoint resumes them bit for bit.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: serde::Serialize, T::Moments: serde::Serialize",
        deserialize = "T: serde::Deserialize<'de>, T::Moments: serde::Deserialize<'de>"
    ))
)]
pub struct RunningStats<T: Real> {
    moments: T::Moments,
    min: T,
    max: T,
}

impl<T: Real> RunningStats<T> {
    /// Empty statistics.
    pub const fn new() -> Self {
        Self { moments: <T::Moments as Moments<T>>::EMPTY, min: T::MAX, max: T::MIN }
    }

    /// Adds all rewards of `other`, as if they had been pushed here.
    pub fn merge(&mut self, other: &Self) {
        self.moments.merge(&other.moments);
        self.min = self.min.min(other.min);
        self.max = self.max.max(other.max);
    }

    /// Whether the accumulator has stopped counting: `RunningStats<I16F16>` after `2^32 - 1`
    /// rewards (49 days at 1 kHz), when count, mean and std keep the values of those rewards
    /// and only the extremes still update; the other types count to `2^64 - 1`. See
    /// [`Moments::is_saturated`].
    pub fn is_saturated(&self) -> bool {
        self.moments.is_saturated()
    }

    /// The count/mean/variance accumulator.
    pub fn moments(&self) -> &T::Moments {
        &self.moments
    }
}

impl<T: Real> Default for RunningStats<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real> Statistics<T> for RunningStats<T> {
    #[inline]
    fn push(&mut self, x: T) -> Result<(), Error> {
        if !x.is_finite() {
            return Err(Error::NonFinite);
        }
        // On a copy: a reward whose sums would overflow changes nothing.
        let mut moments = self.moments;
        moments.push(x);
        if !moments.is_finite() {
            return Err(Error::OutOfRange);
        }
        self.moments = moments;
        self.min = self.min.min(x);
        self.max = self.max.max(x);
        Ok(())
    }

    #[inline]
    fn count(&self) -> u64 {
        self.moments.count()
    }

    #[inline]
    fn summary(&self) -> Option<Summary<T>> {
        (self.count() > 0).then(|| {
            let (mean, std) = self.moments.mean_std();
            Summary {
                count: self.count(),
                // Float rounding may push the mean a hair outside the extremes.
                mean: mean.max(self.min).min(self.max),
                std,
                min: self.min,
                max: self.max,
            }
        })
    }

    #[inline]
    fn summary_without_std(&self) -> Option<Summary<T>> {
        (self.count() > 0).then(|| Summary {
            count: self.count(),
            mean: self.moments.mean_of_mean_std().max(self.min).min(self.max),
            std: T::ZERO,
            min: self.min,
            max: self.max,
        })
    }

    #[inline]
    fn std(&self) -> Option<T> {
        (self.count() > 0).then(|| self.moments.std())
    }

    fn clear(&mut self) {
        *self = Self::new();
    }
}
