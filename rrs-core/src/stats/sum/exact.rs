//! Exact fixed-point sums of raw values.

use core::marker::PhantomData;

use crate::num::Fixed;
use crate::stats::sum::Sum;

/// Exact fixed-point sum: the raw values added in an `i128`, exact for more than `2^63` terms
/// of any `I32F32` value.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ExactSum<T> {
    raw: i128,
    _t: PhantomData<T>,
}

impl<T: Fixed> Sum<T> for ExactSum<T> {
    const ZERO: Self = Self { raw: 0, _t: PhantomData };

    #[inline]
    fn add(&mut self, x: T) {
        self.raw = self.raw.saturating_add(i128::from(x.to_raw()));
    }

    #[inline]
    fn div_count(&self, n: u32) -> T {
        if n == 0 {
            return T::ZERO;
        }
        T::from_raw(crate::wide::sdiv_round(self.raw, u64::from(n)))
    }
}

/// Exact `I16F16` sum: the raw values added in an `i64`, saturating. Exact for every window of
/// the adaptive rule (each term is at most `2^31` raw, a window at most `2^32 - 1` steps).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ExactSum64 {
    raw: i64,
}

impl Sum<fixed::types::I16F16> for ExactSum64 {
    const ZERO: Self = Self { raw: 0 };

    #[inline]
    fn add(&mut self, x: fixed::types::I16F16) {
        self.raw = self.raw.saturating_add(i64::from(x.to_bits()));
    }

    #[inline]
    fn div_count(&self, n: u32) -> fixed::types::I16F16 {
        if n == 0 {
            return fixed::types::I16F16::ZERO;
        }
        let q = crate::q16::div_round(self.raw, n);
        fixed::types::I16F16::from_bits(q.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32)
    }
}
