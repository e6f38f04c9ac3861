//! The accepted range of every shaped value and alpha, computed before the firmware runs (the
//! target checks the ranges itself), and the encoding of a case for the firmware.
//!
//! Fixed point: `stream_matches`' error model of `rrs-core/tests/shaper.rs` with one LSB `u` of
//! error on the values and statistics (the statistics are exact sums, rounded once).
//!
//! Floats: derived from the crate's documented guarantees, not grown with the stream (issue 17:
//! the former `u = eps M 16 sqrt(n)` was about 1000 times the measured error). See
//! [`FloatBound`].

use crate::common::reference::{self, Alpha, Step};
use crate::common::{quantize, tolerance};
use crate::streams::{Case, Stats};
use crate::{Expected, Kind, MAGIC, Raw, WINDOW};
use rrs_core::{Activation, Real};

/// The largest magnitude among the rewards the statistics describe after each step (`M` of the
/// statistics guarantee): all rewards so far, or the window's current contents.
fn described_magnitude(rewards: &[f64], window: Option<usize>) -> Vec<f64> {
    (0..rewards.len())
        .map(|t| {
            let start = window.map_or(0, |w| (t + 1).saturating_sub(w));
            rewards[start..=t].iter().fold(0.0f64, |m, r| m.max(r.abs()))
        })
        .collect()
}

/// The float error bound, from what the arithmetic guarantees. Notation: `e` machine epsilon
/// (`f32::EPSILON`, twice the unit roundoff: one rounded operation errs by at most `e / 2`
/// relative), `M` the largest magnitude the statistics describe (window contents or all rewards
/// so far), `x`, `s`, `alpha`, `y` the exact (f64 reference) normalized reward, scale, alpha and
/// shaped value.
///
/// 1. Statistics (rrs-core README, "Statistics accuracy", tested against exact big-integer
///    sums): mean and std within `dm = ds = 4 e M`; min and max exact. So the scale errs by
///    `ds` for `Scale::Std` and by 0 for `Max` / `MaxAbs` (the `eps` floor is 1-Lipschitz).
/// 2. `x = fl(fl(r - mean) / s)`: `|(r - m')/s' - x| <= (dm + |x| ds) / (s - ds) =: E1`, and the
///    two roundings multiply by `1 + theta`, `|theta| <= e (1 + e/4)`:
///    `|x' - x| <= ex := (1 + e) E1 + e |x|`.
/// 3. Alpha (adaptive): `Xi` sums `fl(1 / std')` in a compensated (Kahan) sum, then divides by
///    `w`. Per step: `|1/std' - 1/std| <= ds / (std (std - ds))`, the rounding of `1/std'` is
///    `e/2 / (std - ds)`, Kahan's sum adds `e` times the sum of magnitudes and the division `e/2`
///    of the result: `2 e / (std - ds)` per term covers all three. Alpha is
///    `min + (max - min) sigmoid(Xi / w)`: sigmoid's slope is at most 1/4, its error `E_sig`
///    (rational: `< 1e-6`, tests/activation.rs `sigmoid_forms_agree`; libm: `4 e`, one `expf`
///    within an ulp and two rounded operations), three rounded operations `1.5 e alpha`:
///    `da = (max - min) (err(Xi / w) / 4 + E_sig) + 1.5 e max`.
/// 4. `u = fl(x' alpha')`: `|u' - alpha x| <= alpha ex + (|x| + ex) da + e/2 (alpha + da)(|x| + ex)`.
///    `g` has slope in `[0, 1.1)`, its evaluation errs by `G`: rational `tolerance.g_rational`
///    (the tested promise, 1e-5 for `f32`: rrs-core README, "Accuracy of the exp/log-free
///    activation"), libm `8 e g` (an `expf` and a `log1pf` within an ulp each, five rounded
///    operations: 6 e, rounded up). `y' = fl(g' fl(1 / alpha'))`, two roundings:
///    `|y' - y| <= (1 + e) ((G + 1.1 |u' - alpha x|) + y da) / (alpha - da) + e y`.
///    The caps (`min(x')` from `u >= 1`, `x'` from `u >= 64`, `TINY`) move the result by at
///    most `ex` or towards the exact value, within the bound since `1.1 alpha / (alpha - da) > 1`.
///
/// Dropped: terms of relative order `e^2` and Kahan's `n e^2` term (`w <= 100` here), covered by
/// a factor `1 + 1e-4`. Where `s <= ds` or `std <= ds` nothing is guaranteed: the bound is
/// infinite there (counted as unbounded steps: in this harness only the first step of the
/// `Scale::Std` stream, where the std of one reward is 0 and the scale is the `eps` floor).
struct FloatBound {
    e: f64,
    g: f64,
    exact: bool,
    e_sig: f64,
    std_scale: bool,
}

impl FloatBound {
    fn new<T: Real>(activation: Activation, scale: reference::Scale) -> Self {
        let tol = tolerance::of::<T>();
        let exact = matches!(activation, Activation::Exact);
        Self {
            e: tol.unit,
            g: tol.g_rational,
            exact,
            e_sig: if exact { 4.0 * tol.unit } else { 1e-6 },
            std_scale: matches!(scale, reference::Scale::Std),
        }
    }

    /// `(dm, ds)`: the errors of mean and std (item 1), for the magnitude `m`.
    fn stats(&self, m: f64) -> (f64, f64) {
        let tol = 4.0 * self.e * m;
        (tol, tol)
    }

    /// One step's contribution to the error of `Xi` (item 3).
    fn xi_term(&self, std: f64, ds: f64) -> f64 {
        if std == 0.0 {
            // The reference adds nothing, and neither does the firmware: a single reward's (or
            // a constant run's) float std is exactly 0.
            0.0
        } else if std > ds {
            ds / (std * (std - ds)) + 2.0 * self.e / (std - ds)
        } else {
            f64::INFINITY
        }
    }

    /// Alpha's error after a window update (item 3).
    fn alpha(&self, xi_err: f64, window: u32, min: f64, max: f64) -> f64 {
        (max - min) * (xi_err / f64::from(window) / 4.0 + self.e_sig) + 1.5 * self.e * max
    }

    /// The shaped value's error (items 2 and 4); `da` alpha's error.
    fn shaped(&self, w: &Step, m: f64, da: f64) -> f64 {
        let e = self.e;
        let (dm, ds) = self.stats(m);
        let ds = if self.std_scale { ds } else { 0.0 };
        let (x, a, y) = (w.x.abs(), w.alpha, w.shaped);
        if w.scale <= ds || a <= da {
            return f64::INFINITY;
        }
        let ex = (1.0 + e) * (dm + x * ds) / (w.scale - ds) + e * x;
        let du = a * ex + (x + ex) * da + e / 2.0 * (a + da) * (x + ex);
        let g = if self.exact { 8.0 * e * a * y } else { self.g };
        let bound = (1.0 + e) * ((g + 1.1 * du) + y * da) / (a - da) + e * y;
        bound * (1.0 + 1e-4)
    }
}

/// The accepted ranges of one case in `T`, appended to `input` as the firmware reads them.
/// Fixed point, by `stream_matches`' error model: a type whose values and statistics carry `u`
/// of absolute error puts `(2 + |x|) u / scale + u` on `x`, 1.1 times that on `f` (its slope
/// stays below 1.1) plus the activation's error; alpha is off by at most `(max - min) / 4` times
/// the error of `Xi / w`. Floats: [`FloatBound`]. Unlike the test, which uses the alpha error it
/// sees, this uses the bound of the alpha error, so that the target can check before the host
/// has seen anything.
pub fn expect<T: Raw>(
    kind: Kind,
    index: usize,
    case: &Case,
    activation: Activation,
    input: &mut Vec<u8>,
) -> Expected {
    let tol = tolerance::of::<T>();
    let rewards: Vec<f64> = case.rewards.iter().map(|&r| quantize::<T>(r)).collect();
    let eps = T::DEFAULT_EPS;
    let alpha = match case.alpha {
        Alpha::Fixed(a) => Alpha::Fixed(quantize::<T>(a)),
        Alpha::Adaptive { window, min, max } => {
            Alpha::Adaptive { window, min: quantize::<T>(min), max: quantize::<T>(max) }
        }
    };
    let window = match case.stats {
        Stats::Running => None,
        Stats::Window => Some(WINDOW),
    };
    let want = reference::stream(&rewards, case.scale, eps.to_f64(), alpha, window);
    let magnitude = described_magnitude(&rewards, window);
    let float = FloatBound::new::<T>(activation, case.scale);
    let u = tol.unit;
    let act = if matches!(activation, Activation::Exact) { 8.0 * tol.unit } else { tol.g_rational };

    let (scale, (mode, win, a, b)) = (
        match case.scale {
            reference::Scale::Max => 0u32,
            reference::Scale::MaxAbs => 1,
            reference::Scale::Std => 2,
        },
        match alpha {
            Alpha::Fixed(a) => (0u32, 0u32, a, 0.0),
            Alpha::Adaptive { window, min, max } => (1, window, min, max),
        },
    );
    let stats = match case.stats {
        Stats::Running => 0u32,
        Stats::Window => 1,
    };
    for w in [MAGIC, kind.code(), scale, stats, mode, win, rewards.len() as u32, 0] {
        input.extend_from_slice(&w.to_le_bytes());
    }
    for v in [T::from_f64(a), T::from_f64(b), eps] {
        input.extend_from_slice(&v.to_raw().to_le_bytes());
    }

    let mut steps = Vec::with_capacity(rewards.len());
    let (mut xi_err, mut n, mut da) = (0.0f64, 0u32, 0.0f64);
    let mut unchecked = 0;
    for ((&r, w), &m) in rewards.iter().zip(&want).zip(&magnitude) {
        if let Alpha::Adaptive { window, min, max } = alpha {
            if tol.fixed {
                if w.std > 0.0 {
                    xi_err += (u / (w.std * w.std)).min(1.0 / w.std) + tol.unit / w.std;
                }
            } else {
                xi_err += float.xi_term(w.std, float.stats(m).1);
            }
            n += 1;
            if n == window {
                n = 0;
                da = if tol.fixed {
                    (max - min) / 4.0 * xi_err / window as f64 + 4.0 * tol.unit + tol.g_rational
                } else {
                    float.alpha(xi_err, window, min, max)
                };
                xi_err = 0.0;
            }
        }
        let bound = if tol.fixed {
            let a = (w.alpha - da).max(f64::MIN_POSITIVE);
            let dx = (2.0 + w.x.abs()) * u / w.scale + u + w.x.abs() * da / a;
            1.1 * dx + act / a + 2.0 * tol.unit * (1.0 + w.shaped) + w.shaped * da / a
        } else {
            float.shaped(w, m, da)
        };
        unchecked += usize::from(!bound.is_finite());
        let lo = T::round_dir(w.shaped - bound, false).max(T::TINY);
        let hi = T::round_dir(w.shaped + bound, true);
        for v in [T::from_f64(r), lo, hi] {
            input.extend_from_slice(&v.to_raw().to_le_bytes());
        }
        steps.push((w.shaped, bound, w.alpha, da));
    }
    Expected { kind, case: index, steps, unit: tol.unit, fixed: tol.fixed, unchecked }
}
