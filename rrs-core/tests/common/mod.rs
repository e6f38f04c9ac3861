//! The f64 reference the tests compare against, and the tolerance table.
#![allow(dead_code)]

pub mod draws;
pub mod exact;
pub mod reference;
pub mod streams;
pub mod tolerance;

use rrs_core::Real;

/// Rounds a reference input to the type under test and back, so both sides see the same value.
pub fn quantize<T: Real>(x: f64) -> f64 {
    T::from_f64(x).to_f64()
}

/// Values every statistic must survive: zero, tiny, huge, signs, the type's limits.
pub fn edge_values<T: Real>() -> Vec<f64> {
    let lim = T::MAX.to_f64();
    let mut v = vec![0.0, 1.0, -1.0, 0.5, -0.5, 1e-3, -1e-3, 1e-6, -1e-6, 123.456, -987.25];
    v.push(T::TINY.to_f64());
    v.push(-T::TINY.to_f64());
    // Large but with room for sums of squares in the reference.
    v.push(lim.min(1e6));
    v.push(-lim.min(1e6));
    v.into_iter().map(quantize::<T>).collect()
}
