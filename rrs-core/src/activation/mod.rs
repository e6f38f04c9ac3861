//! The RRS activation (paper Eq. 2): `f_alpha(x) = g(alpha x) / alpha` with
//! `g(u) = sigmoid(u) * softplus(u)`.
//!
//! Two evaluations of `g`:
//!
//! * [`Activation::Exact`] (floats): the stable closed form, `softplus(u) = max(u, 0) +
//!   ln(1 + e^-|u|)` and the sigmoid from the same `e^-|u|`, through libm (or std's math with the
//!   `std` feature). Never overflows: the naive form does in `f32` once `u > ~88`.
//! * [`Activation::Rational`] (every type; the only one in fixed point): no `exp` or `log` call.
//!   `e = e^-|u| = 2^-k P(1 - f)` by range reduction (`k = floor(|u| log2 e)`, `f` the
//!   fraction, `P(w) ~ 2^(w-1)` of degree 7 with positive coefficients, `P(0) = 1/2` and
//!   `P(1) = 1` exactly, so `e` is non-increasing across the seams), `t = sigmoid(-|u|) =
//!   e / (1 + e)`, and `g = sigma (-ln(1 - sigma))`, `sigma = sigmoid(u)`, as a function of `t`:
//!   `g = t (t Q(t))` for `u < 0` (`Q(t) ~ -ln(1 - t) / t`) and `g = (1 - t) (-ln t)` for
//!   `u >= 0` (`-ln t = j ln 2 + 2 atanh z`, `2 atanh z = 2 z R(z^2)`). Every polynomial has
//!   non-negative coefficients and every step is monotone in `|u|` in one direction per branch,
//!   so the rounded result is non-decreasing at adjacent inputs exactly (fixed point, `f64`);
//!   `f32` keeps `u` exact for `u >= 0` with `u - (u e - ln(1 + e)) / (1 + e)` (at most 2 ulp
//!   back, tested). The fixed-point types compute in 32-bit integers (`Q2.30` mantissas with a
//!   separate power of two, 32 x 32 -> 64-bit products, Estrin's scheme, mantissa products
//!   rounded up so the seams stay ordered: see `q16.rs`) and assemble the result in `Q32.32`,
//!   which `I16F16` rounds once; floats compute in their own type (Horner's rule).
//!
//! Both are clamped below at [`Real::TINY`] (smallest positive normal float, or one LSB), so
//! `f_alpha` is strictly positive in floats and never below one LSB in fixed point. The measured
//! accuracy of the rational form is in the crate README; the coefficients come from
//! `rrs-core/tools/fit_activation.py`. `f_alpha` never returns NaN or infinity for finite `x`
//! and a valid alpha (finite, `> 0`; others give [`Real::TINY`]).

pub(crate) mod generic;
pub(crate) mod kind;

pub use generic::exp_neg_abs;
#[cfg(test)]
pub(crate) use generic::{f_alpha_inv_generic, g_rational_generic};
pub use kind::Activation;

use crate::num::Real;

impl Activation {
    /// `Exact` where the type has it (floats), `Rational` otherwise (fixed point).
    pub const fn default_for<T: Real>() -> Self {
        if T::HAS_EXACT { Self::Exact } else { Self::Rational }
    }
}

/// Whether `alpha` is in the activation's domain: finite and `> 0`.
#[inline]
pub fn alpha_valid<T: Real>(alpha: T) -> bool {
    alpha.is_finite() && alpha > T::ZERO
}

/// `g(u) = sigmoid(u) * softplus(u)` without `exp` or `log`: see the module docs.
///
/// # Examples
/// ```
/// use fixed::types::I16F16;
/// use rrs_core::activation::g_rational;
///
/// let g0 = g_rational(I16F16::ZERO);
/// assert!((g0.to_num::<f64>() - core::f64::consts::LN_2 / 2.0).abs() < 2.0 / 65536.0);
/// ```
#[inline]
pub fn g_rational<T: Real>(u: T) -> T {
    u.g_rational_kernel()
}

/// `g(u)` by the chosen evaluation (`Exact` falls back to `Rational` in fixed point).
#[inline]
pub fn g<T: Real>(u: T, activation: Activation) -> T {
    match activation {
        Activation::Exact => u.g_exact().max(T::TINY),
        Activation::Rational => g_rational(u),
    }
}

/// `sigmoid(u) = 1 / (1 + e^-u)` without an `exp` call (same `e^-|u|` as [`g_rational`]).
#[inline]
pub fn sigmoid_rational<T: Real>(u: T) -> T {
    u.sigmoid_rational_kernel()
}

/// `sigmoid(u)` by the chosen evaluation.
#[inline]
pub fn sigmoid<T: Real>(u: T, activation: Activation) -> T {
    match activation {
        Activation::Exact => u.sigmoid_exact(),
        Activation::Rational => sigmoid_rational(u),
    }
}

/// The RRS activation `f_alpha(x) = g(alpha x) / alpha` (paper Eq. 2), for `alpha > 0`.
///
/// Non-decreasing at adjacent inputs (fixed point and `f64` rational exactly; `f32` and the exact
/// form within 2 ulp), never NaN or infinite for a finite `x`; an `alpha` that is not finite
/// and `> 0` is rejected with [`Real::TINY`].
///
/// Smooth, strictly increasing, `f(0) = ln 2 / (2 alpha)`, `f'(0) = (1 + ln 2) / 4`,
/// `f(x) ~ x` for large `x` and `f(x) -> 0+` for `x -> -inf`; never below [`Real::TINY`].
/// The rational form computes the product, `g` and the quotient in the working type and rounds
/// once.
///
/// # Examples
/// ```
/// use rrs_core::activation::{f_alpha, Activation};
///
/// let f = f_alpha(1.0f64, 0.5, Activation::Exact);
/// assert!((f - 1.2126).abs() < 1e-4); // docs/algorithm.md §4 table: x = 1, alpha = 0.5
/// ```
#[inline]
pub fn f_alpha<T: Real>(x: T, alpha: T, activation: Activation) -> T {
    f_alpha_inv(x, alpha, inverse(alpha), activation)
}

/// `1 / alpha` in the working type, as [`f_alpha_inv`] takes it: saturating at `MAX` (floats: an
/// alpha below `1 / MAX`), and 0 for an invalid alpha (not finite, or `<= 0`), which
/// [`f_alpha_inv`] rejects anyway.
#[inline]
pub fn inverse<T: Real>(alpha: T) -> T::Work {
    if alpha_valid(alpha) { alpha.inverse_work() } else { <T::Work as Real>::ZERO }
}

/// [`f_alpha`] with `1 / alpha` computed beforehand (by [`inverse`]): a multiplication instead
/// of a division per reward, for the hot path where alpha changes rarely.
#[inline]
pub fn f_alpha_inv<T: Real>(x: T, alpha: T, inv_alpha: T::Work, activation: Activation) -> T {
    T::f_alpha_kernel(x, alpha, inv_alpha, activation)
}
