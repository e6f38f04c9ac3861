//! What [`ReplayStats`](super::ReplayStats) needs of a reward type: the [`Reward`] types and
//! their [`Accumulator`]s of count, mean and variance with exact removal; the fixed-point ones
//! are `rrs-core`'s exact integer sums (the float ones: [`ShiftedSums`](super::ShiftedSums)).

use std::fmt::Debug;

use rrs_core::Real;
use rrs_core::fixed::types::{I16F16, I32F32};
use rrs_core::stats::moments::{ExactMoments, Moments};
use serde::Serialize;
use serde::de::DeserializeOwned;

pub(super) mod sealed {
    pub trait Sealed {}
}

/// A reward type [`ReplayStats`](super::ReplayStats) can hold: `f32`, `f64`, `I16F16`, `I32F32`.
pub trait Reward: Real + Serialize + DeserializeOwned + sealed::Sealed {
    /// The count/mean/variance accumulator: [`ShiftedSums`](super::ShiftedSums) for floats, [`ExactMoments`] for
    /// fixed point.
    type Acc: Accumulator<Self>;
}

/// Count, mean and population variance of a multiset of rewards that supports exact removal
/// of a reward added before.
pub trait Accumulator<T>: Clone + Debug + PartialEq + Serialize + DeserializeOwned {
    /// Whether removals can leave rounding behind, so that the owner rebuilds now and then.
    const DRIFTS: bool;
    /// No rewards.
    fn empty() -> Self;
    /// The accumulator of exactly these rewards, as accurately as the type allows.
    fn of_slice(values: &[T]) -> Self;
    /// Number of rewards.
    fn count(&self) -> u64;
    /// Adds a reward.
    fn push(&mut self, x: T);
    /// Removes a reward that was pushed before.
    fn pop(&mut self, x: T);
    /// Arithmetic mean (0 when empty).
    fn mean(&self) -> T;
    /// Population standard deviation (0 when empty).
    fn std(&self) -> T;
    /// Whether the accumulator has become inaccurate for its current contents and should be
    /// rebuilt from them (never, unless [`DRIFTS`](Self::DRIFTS)).
    fn ill_conditioned(&self) -> bool {
        false
    }
}

macro_rules! impl_fixed_reward {
    ($($t:ty),*) => {$(
        impl sealed::Sealed for $t {}
        impl Reward for $t {
            type Acc = ExactMoments<$t>;
        }
        impl Accumulator<$t> for ExactMoments<$t> {
            const DRIFTS: bool = false;
            fn empty() -> Self {
                <Self as Moments<$t>>::EMPTY
            }
            fn of_slice(values: &[$t]) -> Self {
                <Self as Moments<$t>>::of_slice(values)
            }
            fn count(&self) -> u64 {
                Moments::count(self)
            }
            #[inline]
            fn push(&mut self, x: $t) {
                Moments::push(self, x);
            }
            #[inline]
            fn pop(&mut self, x: $t) {
                ExactMoments::pop(self, x);
            }
            #[inline]
            fn mean(&self) -> $t {
                Moments::mean(self)
            }
            #[inline]
            fn std(&self) -> $t {
                Moments::std(self)
            }
        }
    )*};
}

impl_fixed_reward!(I16F16, I32F32);
