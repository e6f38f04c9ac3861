//! Reward statistics: mean, population standard deviation, minimum and maximum of a population
//! of rewards (paper Eq. 1's `D`).
//!
//! * [`RunningStats`]: every reward observed, in constant memory.
//! * [`WindowStats`]: exactly the last `N` rewards, in constant memory.
//!
//! Both reject NaN and infinite rewards with [`Error::NonFinite`], and float rewards too large
//! for their sums with [`Error::OutOfRange`], and then change nothing.

pub mod moments;
mod running;
pub mod sum;
mod window;

pub use running::RunningStats;
pub use window::WindowStats;

use crate::error::Error;
use crate::num::Real;

/// A snapshot of a population's statistics (never of an empty one).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary<T> {
    /// Number of rewards in the population (at least 1).
    pub count: u64,
    /// Arithmetic mean.
    pub mean: T,
    /// Population standard deviation (ddof = 0).
    pub std: T,
    /// Smallest reward.
    pub min: T,
    /// Largest reward.
    pub max: T,
}

/// A population of rewards whose statistics are kept up to date as rewards arrive.
pub trait Statistics<T: Real> {
    /// Adds a reward.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for NaN or an infinity, [`Error::OutOfRange`] for a float reward
    /// whose sums would overflow; the statistics are then unchanged.
    fn push(&mut self, x: T) -> Result<(), Error>;
    /// Number of rewards in the population.
    fn count(&self) -> u64;
    /// Mean, population standard deviation and extremes, or `None` when empty.
    fn summary(&self) -> Option<Summary<T>>;
    /// Population standard deviation, or `None` when empty.
    fn std(&self) -> Option<T>;
    /// [`summary`](Self::summary) with every field but `std` bit for bit the same and `std`
    /// left at 0, for callers that do not read it ([`Shaper::shape`](crate::Shaper::shape)
    /// unless the scale is [`Scale::Std`](crate::Scale::Std)): in fixed point it skips a
    /// division and an integer root. The default is `summary` itself.
    #[doc(hidden)]
    #[inline]
    fn summary_without_std(&self) -> Option<Summary<T>> {
        self.summary()
    }
    /// Forgets every reward.
    fn clear(&mut self);

    /// `true` when no reward has been pushed (or all were cleared).
    fn is_empty(&self) -> bool {
        self.count() == 0
    }
    /// Arithmetic mean, or `None` when empty.
    fn mean(&self) -> Option<T> {
        self.summary().map(|s| s.mean)
    }
    /// Smallest reward, or `None` when empty.
    fn min(&self) -> Option<T> {
        self.summary().map(|s| s.min)
    }
    /// Largest reward, or `None` when empty.
    fn max(&self) -> Option<T> {
        self.summary().map(|s| s.max)
    }
}
