//! Float statistics under eviction: compensated `f64` sums around a shift.

use serde::{Deserialize, Serialize};

use super::accumulator::{Accumulator, Reward, sealed};

/// A Neumaier-compensated `f64` sum: `hi + lo` carries about twice `f64`'s precision.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
struct Compensated {
    hi: f64,
    lo: f64,
}

impl Compensated {
    #[inline]
    fn add(&mut self, x: f64) {
        let t = self.hi + x;
        if self.hi.abs() >= x.abs() {
            self.lo += (self.hi - t) + x;
        } else {
            self.lo += (x - t) + self.hi;
        }
        self.hi = t;
    }

    #[inline]
    fn value(self) -> f64 {
        self.hi + self.lo
    }
}

/// Float statistics kept as compensated `f64` sums of `d = r - K` and `d^2` around a shift `K`
/// (the first reward, or the mean at the last rebuild), so that a mean far from 0 costs no
/// precision in the variance.
///
/// `variance = S2 / n - (S1 / n)^2`, clamped at 0; `mean = K + S1 / n`. Each removal subtracts
/// the very `d` and `d^2` that the insertion added, so the only error is the sums' rounding.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShiftedSums {
    n: u64,
    shift: f64,
    s1: Compensated,
    s2: Compensated,
}

impl ShiftedSums {
    /// No rewards.
    pub const EMPTY: Self = Self {
        n: 0,
        shift: 0.0,
        s1: Compensated { hi: 0.0, lo: 0.0 },
        s2: Compensated { hi: 0.0, lo: 0.0 },
    };

    /// Adds a value.
    #[inline]
    pub fn push_f64(&mut self, x: f64) {
        if self.n == 0 {
            *self = Self { shift: x, ..Self::EMPTY };
        }
        let d = x - self.shift;
        self.n += 1;
        self.s1.add(d);
        self.s2.add(d * d);
    }

    /// Removes a value pushed before.
    #[inline]
    pub fn pop_f64(&mut self, x: f64) {
        if self.n <= 1 {
            *self = Self::EMPTY;
            return;
        }
        let d = x - self.shift;
        self.n -= 1;
        self.s1.add(-d);
        self.s2.add(-(d * d));
    }

    /// Two passes: the mean (compensated), then sums around it.
    pub fn of_values(values: impl Iterator<Item = f64> + Clone) -> Self {
        let mut sum = Compensated::default();
        let mut n = 0u64;
        for x in values.clone() {
            sum.add(x);
            n += 1;
        }
        if n == 0 {
            return Self::EMPTY;
        }
        let shift = sum.value() / n as f64;
        let mut acc = Self { n: 0, shift, ..Self::EMPTY };
        for x in values {
            let d = x - shift;
            acc.n += 1;
            acc.s1.add(d);
            acc.s2.add(d * d);
        }
        acc
    }

    /// Number of values.
    pub fn count(&self) -> u64 {
        self.n
    }

    /// Mean in `f64` (0 when empty).
    #[inline]
    pub fn mean_f64(&self) -> f64 {
        if self.n == 0 {
            return 0.0;
        }
        self.shift + self.s1.value() / self.n as f64
    }

    /// Whether the shift is so far from the mean, relative to the spread, that cancellation in
    /// `S2 / n - (S1 / n)^2` costs precision: `|mean - K| > 1024 std` (the variance then carries
    /// a relative error of about `2^20` `f64` ULPs, `2e-10`; beyond that it grows).
    #[inline]
    pub fn ill_conditioned(&self) -> bool {
        if self.n == 0 {
            return false;
        }
        let m1 = self.s1.value() / self.n as f64;
        m1 * m1 > 1_048_576.0 * self.variance_f64()
    }

    /// Population variance in `f64` (0 when empty).
    #[inline]
    pub fn variance_f64(&self) -> f64 {
        if self.n == 0 {
            return 0.0;
        }
        let n = self.n as f64;
        let m1 = self.s1.value() / n;
        (self.s2.value() / n - m1 * m1).max(0.0)
    }
}

macro_rules! impl_float_reward {
    ($($t:ty),*) => {$(
        impl sealed::Sealed for $t {}
        impl Reward for $t {
            type Acc = ShiftedSums;
        }
        impl Accumulator<$t> for ShiftedSums {
            const DRIFTS: bool = true;
            fn empty() -> Self {
                Self::EMPTY
            }
            fn of_slice(values: &[$t]) -> Self {
                Self::of_values(values.iter().map(|&x| f64::from(x)))
            }
            fn count(&self) -> u64 {
                self.n
            }
            #[inline]
            fn push(&mut self, x: $t) {
                self.push_f64(f64::from(x));
            }
            #[inline]
            fn pop(&mut self, x: $t) {
                self.pop_f64(f64::from(x));
            }
            #[inline]
            fn mean(&self) -> $t {
                self.mean_f64() as $t
            }
            #[inline]
            fn std(&self) -> $t {
                self.variance_f64().sqrt() as $t
            }
            #[inline]
            fn ill_conditioned(&self) -> bool {
                ShiftedSums::ill_conditioned(self)
            }
        }
    )*};
}

impl_float_reward!(f32, f64);
