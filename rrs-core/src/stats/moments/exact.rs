//! Exact fixed-point moments: integer sums of the raw values and of their squares.

use core::marker::PhantomData;

use super::Moments;
use crate::num::Fixed;
use crate::wide::U192;

/// Exact sums of raw fixed-point values: `S = sum(x)` in an `i128` and `Q = sum(x^2)` in 192
/// bits, with a `u64` count.
///
/// * Add, remove and merge are exact integer operations, so the statistics depend only on the
///   samples held, never on what was added and removed before.
/// * `mean` is `S / n` rounded to nearest (ties up); `std` is the exact population standard
///   deviation rounded **down** to one LSB; `variance` the exact one rounded down, saturating
///   at `MAX` where it exceeds the type (an `I32F32` spread of more than about `46341`).
/// * Limits: none below `2^64 - 1` samples. `|x| <= 2^63` raw, so `|S| < 2^127` and
///   `Q < 2^190` always fit; the standard deviation is at most half the type's range and
///   always fits. At `2^64 - 1` samples (584 years at 1 GHz) the count saturates: further
///   pushes are ignored ([`is_saturated`](Moments::is_saturated)).
/// * Cost: while `Q < 2^128` (for `I32F32`, for example `10^6` rewards of magnitude up to
///   `1.8 10^10`) the variance is computed in 128-bit arithmetic; beyond, in 192 bits.
///
/// (Until this version `Q` was an `i128` that saturated, and stayed saturated after the large
/// samples had left a window.)
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ExactMoments<T> {
    n: u64,
    sum: i128,
    /// The low 128 bits of `Q`.
    sum_sq: u128,
    /// The bits of `Q` above 128.
    sum_sq_hi: u64,
    _t: PhantomData<T>,
}

impl<T: Fixed> ExactMoments<T> {
    /// `Q`, all 192 bits.
    #[inline]
    fn q(&self) -> U192 {
        U192 { hi: self.sum_sq_hi, lo: self.sum_sq }
    }

    #[inline]
    fn set_q(&mut self, q: U192) {
        self.sum_sq = q.lo;
        self.sum_sq_hi = q.hi;
    }

    /// `x^2` in raw units squared (below `2^126`).
    #[inline]
    fn square(x: T) -> U192 {
        let a = x.to_raw().unsigned_abs();
        U192 { hi: 0, lo: u128::from(a) * u128::from(a) }
    }

    /// Removes a sample that was pushed before (exact).
    #[inline]
    pub fn pop(&mut self, x: T) {
        if self.n == 0 {
            return;
        }
        self.n -= 1;
        self.sum -= i128::from(x.to_raw());
        self.set_q(self.q().wrapping_sub(Self::square(x)));
    }

    /// `floor(variance)` in raw units squared (`2^-2F`), exact.
    ///
    /// With `S = n m + r` (`0 <= r < n`), `D = Q - n m^2 - 2 m r = sum((x - m)^2)` is exact in
    /// wrapping arithmetic (128 bits while `Q < 2^128`, else 192) because the true `D` fits;
    /// then with `D = n q + s`, `variance = q + (s n - r^2) / n^2`, whose second term lies in
    /// `(-1, 1)`.
    pub fn variance_raw(&self) -> u128 {
        if self.n == 0 {
            return 0;
        }
        self.variance_raw_from(crate::wide::sdiv_rem_euclid(self.sum, self.n))
    }

    /// `D` in 128-bit wrapping arithmetic, exact while `Q < 2^128` (then `D <= Q` fits).
    #[inline]
    fn deviations(&self, (m, r): (i128, i128)) -> u128 {
        let am = m.unsigned_abs();
        let n_m2 = u128::from(self.n).wrapping_mul(am.wrapping_mul(am));
        let mr2 = am.wrapping_mul(r as u128).wrapping_shl(1);
        let d = self.sum_sq.wrapping_sub(n_m2);
        if m >= 0 { d.wrapping_sub(mr2) } else { d.wrapping_add(mr2) }
    }

    /// `D` in 192-bit wrapping arithmetic, exact always (`|m| <= 2^63`, `|x - m| <= 2^64`, so
    /// `D < n 2^128`).
    fn deviations_wide(&self, (m, r): (i128, i128)) -> U192 {
        let am = m.unsigned_abs();
        let n_m2 = U192::mul(am * am, self.n);
        let mr = am * r as u128;
        let mr2 = U192 { hi: (mr >> 127) as u64, lo: mr << 1 };
        let d = self.q().wrapping_sub(n_m2);
        if m >= 0 { d.wrapping_sub(mr2) } else { d.wrapping_add(mr2) }
    }

    /// [`variance_raw`](Self::variance_raw) given `(m, r) = sdiv_rem_euclid(S, n)`, `n > 0`.
    fn variance_raw_from(&self, (m, r): (i128, i128)) -> u128 {
        let (q, s) = if self.sum_sq_hi == 0 {
            let d = self.deviations((m, r));
            match u64::try_from(d) {
                // The common case: 64-bit division is several times faster than 128-bit.
                Ok(d) => (u128::from(d / self.n), d % self.n),
                Err(_) => crate::wide::div_rem(d, self.n),
            }
        } else {
            // D < n 2^128: the quotient fits in 128 bits.
            self.deviations_wide((m, r)).div_rem(self.n)
        };
        let r = r as u128;
        if u128::from(s) * u128::from(self.n) < r * r { q - 1 } else { q }
    }

    /// `floor(std) = floor(sqrt(W) / n)` in raw units from `W = n Q - S^2 = n^2 variance`
    /// while `n Q < 2^128` (for `I32F32` rewards of magnitude up to about `10^3` at `10^6`
    /// samples), from the `f64` root of `W` and an exact check (`s` is the result exactly when
    /// `(s n)^2 <= W < ((s + 1) n)^2`): no division waits for the mean's. `None` beyond, or
    /// when the estimate is off by more than one (possible only for a root above `2^50`): then
    /// [`std_raw_float`] or the division path.
    #[inline]
    fn std_raw_root(&self) -> Option<u64> {
        if self.sum_sq_hi != 0 {
            return None;
        }
        let n = self.n;
        let n_q = self.sum_sq.checked_mul(u128::from(n))?;
        // n Q >= S^2 (Cauchy-Schwarz), so S^2 < 2^128 and |S| < 2^64.
        let s = u64::try_from(self.sum.unsigned_abs()).ok()?;
        let w = n_q.checked_sub(u128::from(s) * u128::from(s))?;
        // The count and the estimate through i64 (one instruction each way on x86-64, where
        // u64 <-> f64 are longer sequences): n < 2^63, and an estimate at or past 2^63 (never a
        // floor here) saturates and fails the check below.
        let inv_n = 1.0 / <f64 as crate::num::Real>::from_count(n);
        let e = (libm::sqrt(crate::wide::to_f64(w)) * inv_n) as i64 as u64;
        // sqrt(W) < 2^64: an s n at or above 2^64 is past the root.
        floor_near(e, |s| {
            Some(
                u64::try_from(u128::from(s) * u128::from(n))
                    .is_ok_and(|sn| u128::from(sn) * u128::from(sn) <= w),
            )
        })
    }

    /// `floor(std)` in raw units given `(m, r)`: the root of
    /// [`variance_raw_from`](Self::variance_raw_from), or on hosts with a hardware square root
    /// first [`std_raw_root`](Self::std_raw_root) or [`std_raw_float`], which skip the wide
    /// division.
    #[inline]
    fn std_raw_from(&self, (m, r): (i128, i128)) -> u128 {
        if cfg!(rrs_hard_sqrt)
            && let Some(s) = self.std_raw_root()
        {
            return u128::from(s);
        }
        if cfg!(rrs_hard_sqrt) && self.sum_sq_hi == 0 {
            let d = self.deviations((m, r));
            if let Some(s) = std_raw_float(self.n, d, r as u64) {
                return u128::from(s);
            }
        }
        isqrt(self.variance_raw_from((m, r)))
    }
}

/// `floor(sqrt(V))` for the variance `V = (n D - r^2) / n^2` (raw units squared; `D` the sum of
/// squared deviations about `m`, `S = n m + r`), from the `f64` root of `D / n` and an exact
/// check, without dividing `D` by `n`: `s^2 <= V` exactly when `(s n)^2 + r^2 <= n D`. The
/// estimate (`sqrt(D * (1 / n))`, a few roundings of `2^-53`) is within one of the result while
/// `V < 2^104`; `None` when it is not, or when the check's products leave 128 bits (large
/// counts or deviations): then the division path.
#[inline]
pub(super) fn std_raw_float(n: u64, d: u128, r: u64) -> Option<u64> {
    // 1 / n first: it does not wait for D, so D's chain has a product where it had a quotient.
    let inv_n = 1.0 / <f64 as crate::num::Real>::from_count(n);
    let nd = d.checked_mul(u128::from(n))?;
    let r2 = u128::from(r) * u128::from(r);
    let within = |s: u64| -> Option<bool> {
        let sn = u64::try_from(u128::from(s) * u128::from(n)).ok()?;
        Some((u128::from(sn) * u128::from(sn)).checked_add(r2)? <= nd)
    };
    // Through i64, as in `std_raw_root` (the estimate is below 2^52 where it can be right).
    floor_near(libm::sqrt(crate::wide::to_f64(d) * inv_n) as i64 as u64, within)
}

/// The floor of a root from an estimate within one of it: the largest `s` of `estimate - 1`,
/// `estimate`, `estimate + 1` for which `within(s)` holds (`within` is true exactly up to the
/// floor). `None` when the floor is not among them, or where `within` cannot decide (`None`).
#[inline]
pub(super) fn floor_near(estimate: u64, within: impl Fn(u64) -> Option<bool>) -> Option<u64> {
    if within(estimate)? {
        let up = estimate.checked_add(1)?;
        if !within(up)? {
            Some(estimate)
        } else if !within(up.checked_add(1)?)? {
            Some(up)
        } else {
            None
        }
    } else {
        let down = estimate.checked_sub(1)?;
        if within(down)? { Some(down) } else { None }
    }
}

/// Integer square root, in 64-bit arithmetic whenever `v` fits.
#[inline]
fn isqrt(v: u128) -> u128 {
    match u64::try_from(v) {
        Ok(v) => u128::from(crate::q16::isqrt(v)),
        // Without the compiler's u128 root (large on 32-bit cores); equal results.
        Err(_) => crate::wide::isqrt(v),
    }
}

impl<T: Fixed> Moments<T> for ExactMoments<T> {
    const EMPTY: Self = Self { n: 0, sum: 0, sum_sq: 0, sum_sq_hi: 0, _t: PhantomData };
    type Suffix = ();
    const NO_SUFFIX: () = ();

    #[inline]
    fn count(&self) -> u64 {
        self.n
    }

    #[inline]
    fn push(&mut self, x: T) {
        if self.n == u64::MAX {
            return;
        }
        self.n += 1;
        self.sum += i128::from(x.to_raw());
        self.set_q(self.q().wrapping_add(Self::square(x)));
    }

    fn merge(&mut self, other: &Self) {
        match self.n.checked_add(other.n) {
            Some(n) => {
                self.n = n;
                self.sum += other.sum;
                self.set_q(self.q().wrapping_add(other.q()));
            }
            // Beyond the count's limit: keep the larger part, like a saturated push.
            None if other.n > self.n => *self = *other,
            None => {}
        }
    }

    #[inline]
    fn mean(&self) -> T {
        if self.n == 0 {
            return T::ZERO;
        }
        T::from_raw(crate::wide::sdiv_round(self.sum, self.n))
    }

    #[inline]
    fn mean_of_mean_std(&self) -> T {
        // The same division and rounding as `mean_std` (tested).
        self.mean()
    }

    #[inline]
    fn variance(&self) -> T {
        // Raw units squared to raw units: drop FRAC_BITS, rounding down; saturate at MAX.
        T::from_raw((self.variance_raw() >> T::FRAC_BITS).min(i128::MAX as u128) as i128)
    }

    #[inline]
    fn std(&self) -> T {
        self.mean_std().1
    }

    #[inline]
    fn mean_std(&self) -> (T, T) {
        if self.n == 0 {
            return (T::ZERO, T::ZERO);
        }
        // One division of S by n serves both.
        let (m, r) = crate::wide::sdiv_rem_euclid(self.sum, self.n);
        let mean = if 2 * r >= i128::from(self.n) { m + 1 } else { m };
        (T::from_raw(mean), T::from_raw(self.std_raw_from((m, r)) as i128))
    }

    #[inline]
    fn is_saturated(&self) -> bool {
        self.n == u64::MAX
    }

    window_by_exact_removal!(T);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::moments::ExactMoments32;
    use fixed::types::I16F16;
    use proptest::prelude::*;

    /// `floor(sqrt(V))` by the division path: `floor(V)` from `D / n`, then the `u128` root.
    fn std_by_division(n: u64, d: u128, r: u64) -> u64 {
        let (q, s) = (d / u128::from(n), d % u128::from(n));
        let v = if s * u128::from(n) < u128::from(r) * u128::from(r) { q - 1 } else { q };
        v.isqrt() as u64
    }

    /// An `I32F32` state of `n` samples with sum `S` whose `W = n Q - S^2` lies within `n` of
    /// `(s n)^2 + k n`: `sqrt(W) / n` within `2^-60` of an integer, where a float root is most
    /// likely to floor wrong. `None` where `Q` would leave 128 bits or `W < 0`.
    fn near_square(n: u64, sum: i64, s: u64, k: i8) -> Option<ExactMoments<fixed::types::I32F32>> {
        let sn = u128::from(s) * u128::from(n);
        let base = sn.checked_mul(sn)?.checked_add_signed(i128::from(k) * i128::from(n))?;
        let q = base.checked_add(u128::from(sum.unsigned_abs()).pow(2))?.div_ceil(u128::from(n));
        let real = q.checked_mul(u128::from(n))? >= u128::from(sum.unsigned_abs()).pow(2);
        real.then_some(ExactMoments {
            n,
            sum: i128::from(sum),
            sum_sq: q,
            sum_sq_hi: 0,
            _t: PhantomData,
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]

        /// The division-free root (where it answers) equals the root of the exact variance,
        /// also where `sqrt(W) / n` is all but an integer; and it answers for every root below
        /// `2^40` with `n Q < 2^128`.
        #[test]
        fn root_equals_the_division_path(
            n in prop_oneof![1u64..4, 1u64..5000, 1u64..1 << 32, any::<u64>().prop_map(|n| n.max(1))],
            mean in any::<i32>(),
            offset in any::<u64>(),
            s in prop_oneof![0u64..4, 0u64..1 << 20, 0u64..1 << 40, any::<u64>()],
            k in -2i8..3,
        ) {
            let sum = i64::from(mean).checked_mul(n as i64).and_then(|m| m.checked_add((offset % n) as i64));
            let Some(m) = sum.and_then(|sum| near_square(n, sum, s, k)) else { return Ok(()) };
            let want = isqrt(m.variance_raw_from(crate::wide::sdiv_rem_euclid(m.sum, m.n)));
            match m.std_raw_root() {
                Some(got) => prop_assert_eq!(u128::from(got), want, "n {} S {} s {} k {}", n, m.sum, s, k),
                None => prop_assert!(want >= 1 << 40 || m.sum_sq.checked_mul(u128::from(n)).is_none(), "no root: n {} S {} s {} k {}", n, m.sum, s, k),
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]

        #[test]
        fn std_raw_float_equals_the_division_path(
            n in prop_oneof![1u64..4, 1u64..5000, 1u64..1 << 40, any::<u64>().prop_map(|n| n.max(1))],
            r_frac in 0.0f64..1.0,
            v in prop_oneof![any::<u64>().prop_map(u128::from), any::<u128>(), (any::<u64>(), 0u32..64).prop_map(|(x, s)| u128::from(x) << s)],
            near in any::<bool>(),
        ) {
            let r = ((n as f64 * r_frac) as u64).min(n - 1);
            // D from a variance (or from a perfect square, the root's edge) and the remainder's
            // term, kept at V >= 0 as for real samples; skipped where n D overflows.
            let v = if near { let s = v.isqrt(); s * s } else { v };
            let Some(d) = v.checked_mul(u128::from(n)).and_then(|nd| nd.checked_add((u128::from(r) * u128::from(r)).div_ceil(u128::from(n)))) else {
                return Ok(());
            };
            for d in [d, d.saturating_sub(1).max((u128::from(r) * u128::from(r)).div_ceil(u128::from(n))), d + 1] {
                if let Some(s) = std_raw_float(n, d, r) {
                    prop_assert_eq!(s, std_by_division(n, d, r), "n {} d {} r {}", n, d, r);
                }
            }
        }
    }

    fn samples() -> impl Strategy<Value = Vec<i64>> {
        let raw = prop_oneof![
            -(4i64 << 32)..4i64 << 32,
            Just(i64::from(i32::MAX)),
            Just(i64::from(i32::MIN)),
            any::<i32>().prop_map(i64::from),
            -3i64..3,
        ];
        proptest::collection::vec(raw, 1..300)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2_000))]

        /// Both accumulators' standard deviation (float root where the host has one) equals
        /// the root of their exact variance.
        #[test]
        fn std_equals_the_root_of_the_variance(raw in samples()) {
            use fixed::types::I32F32;
            let mut wide = ExactMoments::<I32F32>::EMPTY;
            let mut narrow = ExactMoments32::EMPTY;
            for &x in &raw {
                wide.push(I32F32::from_bits(x));
                narrow.push(I16F16::from_bits(x.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32));
                let want = wide.variance_raw().isqrt();
                prop_assert_eq!(u128::from(wide.std().to_bits() as u64), want.min(i64::MAX as u128));
                let want = narrow.variance_raw().isqrt();
                prop_assert_eq!(narrow.mean_std().1.to_bits() as u64, want.min(i32::MAX as u64));
            }
        }
    }

    #[test]
    fn std_raw_float_takes_the_common_case() {
        // A window of rewards of magnitude ~4 in I32F32: the float path answers.
        let (n, r) = (1000u64, 999u64);
        let d = 5u128 << 64 | 12_345;
        assert_eq!(
            std_raw_float(n, d * u128::from(n), r),
            Some(std_by_division(n, d * u128::from(n), r))
        );
    }
}
