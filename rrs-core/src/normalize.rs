//! Normalization (paper Eq. 1): `x = (r - mean_D) / scale_D`.

use crate::num::Real;
use crate::stats::Summary;

/// What `scale_D` is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Scale {
    /// The paper's `max_D`, with the guard below (default).
    ///
    /// Guard (not in the paper): when `max_D <= 0` (every reward non-positive) `max_D` would flip
    /// the sign and reverse the order of rewards; then `max(|min_D|, |max_D|)` is used.
    #[default]
    Max,
    /// `max(|min_D|, |max_D|)`.
    MaxAbs,
    /// The population standard deviation `std_D`.
    Std,
}

impl Scale {
    /// `scale_D` for these statistics, floored at `eps` (`eps > 0`).
    ///
    /// The floor makes `x` finite for every finite reward and non-decreasing in it; with
    /// [`Scale::Max`] the result equals the paper's `max_D` whenever `max_D > eps`.
    #[inline]
    pub fn of<T: Real>(self, stats: &Summary<T>, eps: T) -> T {
        let scale = match self {
            Self::Max if stats.max > T::ZERO => stats.max,
            Self::Max | Self::MaxAbs => stats.min.abs().max(stats.max.abs()),
            Self::Std => stats.std,
        };
        scale.max(eps)
    }
}

/// `x = (r - mean_D) / scale_D` (saturating in fixed point).
#[inline]
pub fn normalize<T: Real>(r: T, stats: &Summary<T>, scale: Scale, eps: T) -> T {
    normalize_with(r, stats.mean, scale.of(stats, eps))
}

/// `x = (r - mean) / scale` with `scale` from [`Scale::of`] computed beforehand (batches).
#[inline]
pub fn normalize_with<T: Real>(r: T, mean: T, scale: T) -> T {
    r.sat_sub(mean).sat_div(scale)
}
