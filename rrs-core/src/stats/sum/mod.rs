//! Plain sums, as the adaptive-alpha rule needs them (`Xi`, paper Eq. 4): the [`Sum`] trait,
//! and its accumulators per number family.

mod compensated;
#[cfg(feature = "fixed")]
mod exact;

pub use compensated::CompensatedSum;
#[cfg(feature = "fixed")]
pub use exact::{ExactSum, ExactSum64};

/// A sum of values that can be read back as a mean over a count.
pub trait Sum<T>: Copy + core::fmt::Debug + PartialEq {
    /// The empty sum.
    const ZERO: Self;
    /// Adds one value.
    fn add(&mut self, x: T);
    /// `sum / n` (0 for `n = 0`), rounded to `T`, saturating in fixed point.
    fn div_count(&self, n: u32) -> T;
}
