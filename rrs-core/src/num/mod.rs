//! The numeric abstraction: one trait, [`Real`], for `f32`, `f64` and the fixed-point types.
//!
//! Every other type in the crate is generic over it. The implementations are written once per
//! family by a macro, never copied per type: `num/float.rs` (`f32`, `f64`) and `num/fixed.rs`
//! (`I16F16`, `I32F32`). This file names only the accumulator traits (`Moments`, `Sum`) and the
//! `Activation` enum, whose files import nothing above them; the impls sit above the kernels
//! and accumulators they bind (see the crate README's module map).
//!
//! Arithmetic goes through explicit `sat_*` methods: in fixed point they **saturate** at the
//! type's limits (they never wrap, and never panic, also on division by zero); in floats they are
//! the ordinary IEEE operations.

use crate::activation::kind::Activation;
use crate::stats::moments::Moments;
use crate::stats::sum::Sum;

pub(crate) mod sealed {
    pub trait Sealed {}
}

/// A number the shaper can compute in: `f32`, `f64`, and with the `fixed` feature
/// [`I16F16`](::fixed::types::I16F16) and [`I32F32`](::fixed::types::I32F32).
///
/// The trait is sealed: its accuracy guarantees are measured per type.
pub trait Real: Copy + PartialOrd + core::fmt::Debug + sealed::Sealed + 'static {
    /// Count, mean and variance accumulator: Welford updates in floats, exact integer sums in
    /// fixed point.
    type Moments: Moments<Self>;
    /// Plain sum accumulator (the adaptive-alpha rule's `Xi`): compensated in floats, exact in
    /// fixed point.
    type Sum: Sum<Self>;
    /// The type of `1 / alpha` ([`inverse`](crate::activation::inverse)) and of the generic
    /// exp/log-free activation before rounding back: `I32F32` for `I16F16` (whose activation
    /// runs on integer kernels and only reads `1 / alpha` from it), the type itself otherwise.
    type Work: Real;

    /// Short type name, for reports.
    const NAME: &'static str;
    /// 0.
    const ZERO: Self;
    /// 1/2.
    const HALF: Self;
    /// 1.
    const ONE: Self;
    /// Largest finite value.
    const MAX: Self;
    /// Most negative finite value.
    const MIN: Self;
    /// Smallest positive value the activation returns: the smallest positive normal float, or
    /// one LSB in fixed point.
    const TINY: Self;
    /// Default scale floor: `1e-8` in floats, one LSB in fixed point.
    const DEFAULT_EPS: Self;
    /// Whether the exact (libm) activation exists for this type (floats only).
    const HAS_EXACT: bool;
    /// log2(e), for range reduction.
    const LOG2_E: Self;
    /// Coefficients of p(f) ~ 2^-f on [0, 1), lowest degree first.
    const EXP2_NEG: [Self; 7];
    /// Coefficients of q(e) ~ ln(1 + e) / e on [0, 1], lowest degree first.
    const LOG1P_RATIO: [Self; 7];

    /// Nearest value (saturating; NaN gives 0).
    fn from_f64(x: f64) -> Self;
    /// The value as `f64` (exact for every type here but `f64`-rounding of `I32F32` extremes).
    fn to_f64(self) -> f64;
    /// A sample count as a value (rounded, saturating).
    fn from_count(n: u64) -> Self;
    /// False for NaN and infinities; always true in fixed point.
    fn is_finite(self) -> bool;
    /// Whether every value of `xs` is finite: without an early exit, so that the check
    /// vectorizes (batches are checked before they are changed).
    #[inline]
    fn all_finite(xs: &[Self]) -> bool {
        xs.iter().fold(true, |ok, x| ok & x.is_finite())
    }
    /// `self + rhs`, saturating in fixed point.
    fn sat_add(self, rhs: Self) -> Self;
    /// `self - rhs`, saturating in fixed point.
    fn sat_sub(self, rhs: Self) -> Self;
    /// `self * rhs`, saturating in fixed point.
    fn sat_mul(self, rhs: Self) -> Self;
    /// `self / rhs`, saturating in fixed point (division by zero gives `MAX` or `MIN` by the
    /// sign of `self`, and 0 for 0 / 0).
    fn sat_div(self, rhs: Self) -> Self;
    /// `|self|`, saturating in fixed point (`|MIN|` is `MAX`).
    fn abs(self) -> Self;
    /// The larger of two values (the first for ties).
    #[inline]
    fn max(self, other: Self) -> Self {
        if other > self { other } else { self }
    }
    /// The smaller of two values (the first for ties).
    #[inline]
    fn min(self, other: Self) -> Self {
        if other < self { other } else { self }
    }
    /// For `self >= 0`: `(k, f)` with `k = floor(self)` and `f = self - k` in `[0, 1)`. Values
    /// too large for the range reduction give `(u32::MAX, 0)`, which makes `2^-k` vanish.
    fn split_floor(self) -> (u32, Self);
    /// `self * 2^-k` (a shift in fixed point, rounding towards minus infinity).
    fn mul_exp2_neg(self, k: u32) -> Self;
    /// Widen to the working type (exact).
    fn to_work(self) -> Self::Work;
    /// Round from the working type to the nearest value (saturating).
    fn from_work(w: Self::Work) -> Self;
    /// `self * rhs` where the caller guarantees that no saturation can occur (both factors of
    /// magnitude at most 2 in the activation's polynomials): skips the overflow checks.
    #[doc(hidden)]
    fn mul_bounded(self, rhs: Self) -> Self;
    /// `1 / self` for `self` in `[1, 2]`: in fixed point one 64-bit division instead of the
    /// general 128-bit one, within one LSB.
    #[doc(hidden)]
    fn recip_1_2(self) -> Self;
    /// `sigmoid(u) * softplus(u)` by libm (floats); fixed point falls back to the rational form.
    fn g_exact(self) -> Self;
    /// `1 / self` in the working type ([`inverse`](crate::activation::inverse)).
    #[doc(hidden)]
    #[inline]
    fn inverse_work(self) -> Self::Work {
        // Saturating at MAX: floats below 1 / MAX would give infinity.
        <Self::Work as Real>::ONE.sat_div(self.to_work()).min(<Self::Work as Real>::MAX)
    }
    /// The rational `g` ([`g_rational`](crate::activation::g_rational)): the monotone float
    /// algorithm in floats, integer kernels in fixed point.
    #[doc(hidden)]
    fn g_rational_kernel(self) -> Self;
    /// The rational sigmoid ([`sigmoid_rational`](crate::activation::sigmoid_rational)).
    #[doc(hidden)]
    fn sigmoid_rational_kernel(self) -> Self;
    /// [`f_alpha_inv`](crate::activation::f_alpha_inv).
    #[doc(hidden)]
    fn f_alpha_kernel(x: Self, alpha: Self, inv_alpha: Self::Work, activation: Activation) -> Self;
    /// `1 / (1 + e^-u)` by libm (floats); fixed point falls back to the rational form.
    fn sigmoid_exact(self) -> Self;
}

/// Fixed-point types: access to the raw two's-complement bits.
pub trait Fixed: Real {
    /// Number of fractional bits: one LSB is `2^-FRAC_BITS`.
    const FRAC_BITS: u32;
    /// The raw bits, sign-extended.
    fn to_raw(self) -> i64;
    /// The value with these raw bits, saturating to the type's range.
    fn from_raw(raw: i128) -> Self;
}

/// Converts an `f64` coefficient table at compile time.
macro_rules! const_table {
    ($conv:expr, $table:expr) => {{
        let src = $table;
        let mut out = [$conv(0.0); 7];
        let mut i = 0;
        while i < 7 {
            out[i] = $conv(src[i]);
            i += 1;
        }
        out
    }};
}

// After the macro, which the impl files use.
#[cfg(feature = "fixed")]
mod fixed;
mod float;
