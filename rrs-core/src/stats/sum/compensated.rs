//! The float sum: Kahan-compensated, with Neumaier's variant for bounded counts.

use num_traits::Float;

use crate::num::Real;
use crate::stats::sum::Sum;

/// Kahan-compensated float sum: the error stays within two units in the last place of the result
/// plus `O(n eps^2)` of the terms' magnitudes, where a plain `f32` sum of `10^5` terms loses
/// about three digits, and a plain sum of `10^8` equal terms stops growing altogether.
///
/// `compensation` holds minus the low-order part that the last additions lost; each addition
/// first adds it back (Kahan's algorithm, not Neumaier's variant: Neumaier collects the lost
/// parts in a second sum, which itself stops growing once the first one has, for example after
/// `10^7` rewards of about 3 in `f32`).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CompensatedSum<T> {
    sum: T,
    compensation: T,
}

impl<T: Float + Real> CompensatedSum<T> {
    /// The sum's value, `sum - compensation`, rounded once.
    #[inline]
    pub fn value(&self) -> T {
        self.sum - self.compensation
    }

    /// Adds `x` by Neumaier's variant: the rounding error of `sum + x` (Knuth's branch-free
    /// TwoSum) is collected in the compensation, which is never added back into `sum`. Each
    /// addition then waits for one addition only (Kahan's waits for four), but the
    /// compensation stops growing once `sum` has: use it only for sums of a bounded number of
    /// terms (a window's lap, at most `N < 2^22` terms of one magnitude before it could), and
    /// [`Sum::add`] for unbounded counts. Do not mix the two on one sum.
    #[inline]
    pub fn add_bounded(&mut self, x: T) {
        let t = self.sum + x;
        let xb = t - self.sum;
        let err = (self.sum - (t - xb)) + (x - xb);
        self.compensation = self.compensation - err;
        self.sum = t;
    }
}

impl<T: Float + Real> Sum<T> for CompensatedSum<T> {
    const ZERO: Self = Self { sum: T::ZERO, compensation: T::ZERO };

    #[inline]
    fn add(&mut self, x: T) {
        let y = x - self.compensation;
        let t = self.sum + y;
        self.compensation = (t - self.sum) - y;
        self.sum = t;
    }

    #[inline]
    fn div_count(&self, n: u32) -> T {
        if n == 0 {
            return T::ZERO;
        }
        self.value() / T::from_count(u64::from(n))
    }
}
