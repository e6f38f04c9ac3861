//! The activation written once over [`Real`]'s own arithmetic: the float types' kernels (the
//! monotone exp/log-free form and its pieces), and the former generic evaluation that the
//! fixed-point kernel tests compare against. The fixed-point kernels are in `q16.rs`.

use crate::activation::kind::Activation;
use crate::coefficients::{ATANH_POS, EXP2_POS, LOG1M_POS};
use crate::num::Real;

/// Evaluates a polynomial at `x` in `[0, 1]` (Horner); partial sums stay within `[-2, 2]`.
/// (Estrin's scheme, shorter in latency, moved `f32`'s `u >= 0` branch to 3 ulp back at
/// adjacent inputs near `u = 0.3`, over the documented 2: this one stays sequential.)
#[inline]
fn horner<W: Real>(coefficients: &[W; 7], x: W) -> W {
    let mut y = coefficients[6];
    let mut i = 6;
    while i > 0 {
        i -= 1;
        y = y.mul_bounded(x).sat_add(coefficients[i]);
    }
    y
}

/// `e^-|u|` without an `exp` call, in `(0, 1]` (0 where it underflows the type).
#[inline]
pub fn exp_neg_abs<W: Real>(u: W) -> W {
    let v = u.abs().sat_mul(W::LOG2_E);
    let (k, f) = v.split_floor();
    horner(&W::EXP2_NEG, f).mul_exp2_neg(k)
}

/// `g(u)` by the rational form, in the working type, without the positivity clamp.
///
/// With `e = e^-|u|`, `l = ln(1 + e)` and `s = 1 / (1 + e)`: `g = u - (u e - l) s` for `u >= 0`
/// (the same as `(u + l) / (1 + e)`, but `s` only multiplies terms below 1, so a reciprocal
/// good to one LSB keeps the absolute error at one LSB for every `u`), and `g = e l s` for
/// `u < 0`.
///
/// The former evaluation (not monotone at adjacent inputs), kept as the reference the kernel
/// tests compare against.
#[cfg(test)]
#[inline]
fn g_work<W: Real>(u: W) -> W {
    let e = exp_neg_abs(u);
    let log1p = e.mul_bounded(horner(&W::LOG1P_RATIO, e));
    let s = W::ONE.sat_add(e).recip_1_2();
    if u >= W::ZERO {
        u.sat_sub(u.sat_mul(e).sat_sub(log1p).mul_bounded(s))
    } else {
        e.mul_bounded(log1p).mul_bounded(s)
    }
}

/// A polynomial with non-negative coefficients (an `f64` table) at `x >= 0`, by Estrin's scheme
/// (`x^2`, `x^4` and pairs `c_i + c_{i+1} x`, three levels deep instead of seven): every
/// intermediate is a product or a sum of non-negative values that are each non-decreasing in
/// `x`, so the rounded result is non-decreasing in `x` (IEEE rounding is monotone in each
/// operand), as with Horner's rule.
#[inline]
fn horner_pos<W: Real>(c: &[f64; 8], x: W) -> W {
    let k = |i: usize| W::from_f64(c[i]);
    let x2 = x.mul_bounded(x);
    let x4 = x2.mul_bounded(x2);
    let a0 = k(1).mul_bounded(x).sat_add(k(0));
    let a1 = k(3).mul_bounded(x).sat_add(k(2));
    let a2 = k(5).mul_bounded(x).sat_add(k(4));
    let a3 = k(7).mul_bounded(x).sat_add(k(6));
    let b0 = a1.mul_bounded(x2).sat_add(a0);
    let b1 = a3.mul_bounded(x2).sat_add(a2);
    b1.mul_bounded(x4).sat_add(b0)
}

/// For `|u| = a`: `(p, k)` with `e^-a = p 2^-k`, `p = P(1 - frac(a log2 e))` in `[1/2, 1]`
/// (forced to 1 where `1 - frac` rounds to 1, so the seams meet exactly): non-increasing in
/// `a`. Selects, no branches (batch loops vectorize).
#[inline]
fn exp_neg_float<W: Real>(a: W) -> (W, u32) {
    let (k, f) = a.sat_mul(W::LOG2_E).split_floor();
    let w = W::ONE.sat_sub(f);
    let p = horner_pos(&EXP2_POS, w).min(W::ONE);
    (if w == W::ONE { W::ONE } else { p }, k)
}

/// For `|u| = a`: `(q, k)` with `e^a = q 2^k`, `q = 2 P(frac(a log2 e))` in `[1, 2]`: the
/// reciprocal of [`exp_neg_float`]'s mantissa (`1 / p = 2^frac = 2 P(frac)`, since `P(w) =
/// 2^(w - 1)`) from the same polynomial, without a division. Non-decreasing in `a` within a
/// segment (`P` has non-negative coefficients) and meeting at the seams: `q 2^k` ends at `P(1)
/// 2^(k + 1) = 2^(k + 1)` (capped there) and the next segment starts at `2 P(0) 2^(k + 1)`, the
/// same.
#[inline]
fn exp_pos_float<W: Real>(a: W) -> (W, u32) {
    let (k, f) = a.sat_mul(W::LOG2_E).split_floor();
    let q = horner_pos(&EXP2_POS, f).min(W::ONE);
    (q.sat_add(q), k)
}

/// `T` with `sigmoid(-a) = T 2^-k`, `T` in `[1/3, 1]`, from `e^a = q 2^k`: `p / (1 + p 2^-k)` for
/// `p = 1 / q`, evaluated as `1 / (q + 2^-k)`: one division (before: two, `1 / p` first), every
/// step monotone in `q`.
#[inline]
fn sigmoid_neg_float<W: Real>(q: W, k: u32) -> W {
    W::ONE.sat_div(q.sat_add(W::ONE.mul_exp2_neg(k)))
}

/// `softplus(u) = -ln(sigmoid(-u)) = -ln(T 2^-k)` for `u >= 0` (floats): `T` normalized to
/// `tau 2^-j`, `tau` in `[1/2, 1]`, `z = 2 / (1 + tau) - 1`, `-ln = (j + min(2 atanh(z) / ln 2,
/// 1)) ln 2`: non-increasing in the value `T 2^-k`, exactly, in floats too (the cap keeps a
/// smaller `j` below the next one; `j + a` and the product in f64, rounded once to `W`).
#[inline]
fn softplus_float<W: Real>(big_t: W, k: u32) -> W {
    let (tau, j) = if big_t < W::HALF { (big_t.sat_add(big_t), k + 1) } else { (big_t, k) };
    let z = W::from_f64(2.0).sat_div(W::ONE.sat_add(tau)).sat_sub(W::ONE);
    let atanh2 = z.mul_bounded(horner_pos(&ATANH_POS, z.mul_bounded(z)));
    let a = atanh2.sat_mul(W::from_f64(2.0 / core::f64::consts::LN_2)).min(W::ONE);
    // j + a in f64 (exact for f32's a; one rounding for f64's), then one product and one
    // rounding to W: monotone, and the 7 bits j takes are not lost from a.
    W::from_f64((f64::from(j) + a.to_f64()) * core::f64::consts::LN_2)
}

/// `g(u)` by the monotone exp/log-free form in floats, for `u < 64` (above, `g(u) = u` to
/// every float's precision): `g = sigma (-ln(1 - sigma))` with `t = sigmoid(-|u|)`,
/// `g = t (t Q(t))` for `u < 0` (capped at the other branch's `g(0)`), and for `u >= 0`:
/// `f64` (a type with at least 40 bits of precision: a constant-folded test) `(1 - t)
/// softplus(u)`, monotone exactly; `f32` `u - (u e - ln(1 + e)) / (1 + e)` with the monotone
/// `e`, which keeps `u` exact (the monotone form would round `softplus ~ u` through `(j + a)
/// ln 2`: f32 max abs error 2.5e-6 instead of 9.5e-7) and steps back by at most 2 ulp at
/// adjacent inputs (measured 2, near u = 0.3; tested). The sigmoid takes `e^|u|` (its one
/// division waits for no other); `f32`'s `u >= 0` branch `e^-|u|` and no sigmoid. The two
/// branches are a branch in scalar code (each step computes one of them) and selects in the
/// batch loops, which the compiler if-converts and vectorizes (the branches are pure
/// arithmetic).
#[cfg_attr(not(target_pointer_width = "32"), inline(always))]
#[cfg_attr(target_pointer_width = "32", inline)]
pub(crate) fn g_float<W: Real>(u: W) -> W {
    if u < W::ZERO {
        let (q, k) = exp_pos_float(u.abs());
        g_float_neg(q, k)
    } else {
        g_float_pos(u)
    }
}

/// Whether `W` has at least 40 bits of precision (`f64`): a constant-folded test.
#[inline(always)]
fn is_wide<W: Real>() -> bool {
    W::from_f64(1.0 + 1.0 / (1u64 << 40) as f64) > W::ONE
}

/// [`g_float`] for `u < 0`, from `e^|u| = q 2^k`: `t (t Q(t))`, `t = sigmoid(u)`, capped at
/// the other branch's `g(0)`.
#[inline(always)]
fn g_float_neg<W: Real>(q: W, k: u32) -> W {
    let t = sigmoid_neg_float(q, k).mul_exp2_neg(k);
    // Constant-folded: the u >= 0 branch at u = 0 (p = 1, k = 0, T = 1/2).
    let g0 = if is_wide::<W>() {
        W::HALF.mul_bounded(softplus_float(W::HALF, 0))
    } else {
        g_float_pos_exact_u(W::ZERO, W::ONE)
    };
    t.mul_bounded(t.mul_bounded(horner_pos(&LOG1M_POS, t))).min(g0)
}

/// [`g_float`] for `u >= 0`: `f64` from `e^u = q 2^k`, `f32` from `e^-u = p 2^-k`.
#[inline(always)]
fn g_float_pos<W: Real>(u: W) -> W {
    if is_wide::<W>() {
        let (q, k) = exp_pos_float(u);
        let big_t = sigmoid_neg_float(q, k);
        W::ONE.sat_sub(big_t.mul_exp2_neg(k)).sat_mul(softplus_float(big_t, k))
    } else {
        let (p, k) = exp_neg_float(u);
        g_float_pos_exact_u(u, p.mul_exp2_neg(k))
    }
}

/// `g(u) = u - (u e - ln(1 + e)) / (1 + e)` for `u >= 0` and `e = e^-u`, `u` exact (the former
/// evaluation, on the monotone `e`).
#[inline]
fn g_float_pos_exact_u<W: Real>(u: W, e: W) -> W {
    let log1p = e.mul_bounded(horner(&W::LOG1P_RATIO, e));
    let s = W::ONE.sat_add(e).recip_1_2();
    u.sat_sub(u.sat_mul(e).sat_sub(log1p).mul_bounded(s))
}

/// [`g_rational`] in floats ([`g_float`], capped at `u` from 1 on, `u` itself from 64 on), at
/// least [`Real::TINY`].
#[inline]
pub(crate) fn g_rational_float<T: Real>(u: T) -> T {
    if u >= T::from_f64(64.0) {
        u
    } else if u >= T::ONE {
        // g(u) < u from 1 on: the cap keeps the step to the tail's u forward.
        g_float(u).min(u)
    } else {
        g_float(u).max(T::TINY)
    }
}

/// [`f_alpha_inv`] in floats: the monotone form, `x` itself from `alpha x >= 64` on (where
/// `g(u) / alpha = x` to every float's precision, and `alpha x` may overflow), capped at `x`
/// from `alpha x >= 1` on (`g(u) < u` there) and at `MAX`; never NaN or infinite for finite
/// `x` and valid `alpha`; [`Real::TINY`] for an invalid `alpha` (not finite, or `<= 0`).
#[cfg_attr(not(target_pointer_width = "32"), inline(always))]
#[cfg_attr(target_pointer_width = "32", inline)]
pub(crate) fn f_alpha_inv_float<T: Real>(
    x: T,
    alpha: T,
    inv_alpha: T::Work,
    activation: Activation,
) -> T {
    // Outside the domain (`alpha_valid`: finite and > 0).
    if !(alpha.is_finite() && alpha > T::ZERO) {
        return T::TINY;
    }
    let u = x.to_work().sat_mul(alpha.to_work());
    // Selects, no early return: the batch loops vectorize. Where u >= 64 (or overflowed), g
    // may be NaN, and is not selected.
    let g = match activation {
        Activation::Exact => u.g_exact(),
        Activation::Rational => g_float(u),
    };
    let f = T::from_work(g.sat_mul(inv_alpha)).min(T::MAX).max(T::TINY);
    let f = if u >= <T::Work as Real>::ONE { f.min(x) } else { f };
    if u >= <T::Work as Real>::from_f64(64.0) { x } else { f }
}

/// [`g_rational`] by the former generic algorithm in the working type (test reference).
#[cfg(test)]
#[inline]
pub(crate) fn g_rational_generic<T: Real>(u: T) -> T {
    T::from_work(g_work(u.to_work())).max(T::TINY)
}

/// [`sigmoid_rational`] by the generic algorithm in the working type.
#[inline]
pub(crate) fn sigmoid_rational_generic<T: Real>(u: T) -> T {
    let w = u.to_work();
    let e = exp_neg_abs(w);
    let numerator = if w >= <T::Work as Real>::ZERO { <T::Work as Real>::ONE } else { e };
    T::from_work(numerator.mul_bounded(<T::Work as Real>::ONE.sat_add(e).recip_1_2()))
}

/// [`f_alpha_inv`] by the former generic algorithm in the working type (test reference).
#[cfg(test)]
#[inline]
pub(crate) fn f_alpha_inv_generic<T: Real>(
    x: T,
    alpha: T,
    inv_alpha: T::Work,
    activation: Activation,
) -> T {
    let u = x.to_work().sat_mul(alpha.to_work());
    let g = match activation {
        Activation::Exact => u.g_exact(),
        Activation::Rational => g_work(u),
    };
    T::from_work(g.sat_mul(inv_alpha)).max(T::TINY)
}
