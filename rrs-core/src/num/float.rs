//! [`Real`] for `f32` and `f64`: IEEE arithmetic, Welford moments on compensated sums, the
//! libm closed form and the monotone exp/log-free activation of `activation/generic.rs`.

use num_traits::float::FloatCore;

use crate::activation::generic::{f_alpha_inv_float, g_rational_float, sigmoid_rational_generic};
use crate::activation::kind::Activation;
use crate::coefficients::{EXP2_NEG, LOG1P_RATIO};
use crate::num::Real;
use crate::num::sealed::Sealed;
use crate::stats::moments::Welford;
use crate::stats::sum::CompensatedSum;

macro_rules! impl_float {
    ($t:ident, $ubits:ty, $bias:expr, $mantissa:expr, $conv:ident, $ln_1p:path) => {
        /// Compile-time conversion of a coefficient.
        const fn $conv(x: f64) -> $t {
            x as $t
        }

        impl Sealed for $t {}

        impl Real for $t {
            type Moments = Welford<$t>;
            type Sum = CompensatedSum<$t>;
            type Work = $t;

            const NAME: &'static str = stringify!($t);
            const ZERO: Self = 0.0;
            const HALF: Self = 0.5;
            const ONE: Self = 1.0;
            const MAX: Self = $t::MAX;
            const MIN: Self = $t::MIN;
            const TINY: Self = $t::MIN_POSITIVE;
            const DEFAULT_EPS: Self = 1e-8;
            const HAS_EXACT: bool = true;
            const LOG2_E: Self = core::$t::consts::LOG2_E;
            const EXP2_NEG: [Self; 7] = const_table!($conv, EXP2_NEG);
            const LOG1P_RATIO: [Self; 7] = const_table!($conv, LOG1P_RATIO);

            #[inline]
            fn from_f64(x: f64) -> Self {
                if x.is_nan() { 0.0 } else { x as $t }
            }
            #[inline]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline]
            fn from_count(n: u64) -> Self {
                // Through i64: one signed conversion instruction on x86-64, where u64 to float
                // is a branchy sequence. Counts beyond 2^63 clamp (they never occur).
                n.min(i64::MAX as u64) as i64 as $t
            }
            #[inline]
            fn is_finite(self) -> bool {
                $t::is_finite(self)
            }
            #[inline]
            fn sat_add(self, rhs: Self) -> Self {
                self + rhs
            }
            #[inline]
            fn sat_sub(self, rhs: Self) -> Self {
                self - rhs
            }
            #[inline]
            fn sat_mul(self, rhs: Self) -> Self {
                self * rhs
            }
            #[inline]
            fn sat_div(self, rhs: Self) -> Self {
                self / rhs
            }
            #[inline]
            fn abs(self) -> Self {
                num_traits::float::FloatCore::abs(self)
            }
            #[inline]
            fn split_floor(self) -> (u32, Self) {
                // Floor by the magic-number trick: adding 2^MANTISSA rounds to an integer,
                // which then sits in the low bits; one below if it rounded up. The same
                // result as `self as u32`, but in operations with vector forms (a float to
                // unsigned cast has none in SSE2, so batch loops went scalar for it).
                const MAGIC: $t = (1u64 << $mantissa) as $t;
                if (0.0..65536.0).contains(&self) {
                    let b = self + MAGIC;
                    let r = b - MAGIC;
                    let up = r > self;
                    let k = (b.to_bits() - MAGIC.to_bits()) as u32 - u32::from(up);
                    (k, self - if up { r - 1.0 } else { r })
                } else if self < 0.0 {
                    (0, self)
                } else {
                    // 2^-65536 is zero in any float (and NaN stays out of the polynomial).
                    (u32::MAX, 0.0)
                }
            }
            #[inline]
            fn mul_exp2_neg(self, k: u32) -> Self {
                // 2^-k built from its exponent bits (0 below the smallest normal): branch-free,
                // no libm call, so batch loops over it vectorize.
                let k = k.min($bias) as $ubits;
                self * $t::from_bits(($bias - k) << $mantissa)
            }
            #[inline]
            fn mul_bounded(self, rhs: Self) -> Self {
                self * rhs
            }
            #[inline]
            fn recip_1_2(self) -> Self {
                1.0 / self
            }
            #[inline]
            fn to_work(self) -> Self {
                self
            }
            #[inline]
            fn from_work(w: Self) -> Self {
                w
            }
            #[inline]
            fn g_exact(self) -> Self {
                use num_traits::Float;
                let e = Float::exp(-FloatCore::abs(self));
                let softplus = FloatCore::max(self, 0.0) + $ln_1p(e);
                // For u < 0, 1 / (1 + 1 / e) rather than e / (1 + e): each operation is monotone
                // in e, so the product does not step back where the quotient's roundings would
                // (3 ulp at adjacent inputs near u = -1 in f32); 1 / 0 = inf gives 0.
                let sigmoid = if self >= 0.0 { 1.0 / (1.0 + e) } else { 1.0 / (1.0 + 1.0 / e) };
                sigmoid * softplus
            }
            #[inline]
            fn g_rational_kernel(self) -> Self {
                g_rational_float(self)
            }
            #[inline]
            fn sigmoid_rational_kernel(self) -> Self {
                sigmoid_rational_generic(self)
            }
            #[cfg_attr(not(target_pointer_width = "32"), inline(always))]
            #[cfg_attr(target_pointer_width = "32", inline)]
            fn f_alpha_kernel(
                x: Self,
                alpha: Self,
                inv_alpha: Self,
                activation: Activation,
            ) -> Self {
                f_alpha_inv_float(x, alpha, inv_alpha, activation)
            }
            #[inline]
            fn sigmoid_exact(self) -> Self {
                use num_traits::Float;
                let e = Float::exp(-FloatCore::abs(self));
                if self >= 0.0 { 1.0 / (1.0 + e) } else { e / (1.0 + e) }
            }
        }
    };
}

/// `ln(1 + e)` for `e = e^-|u|` in `[0, 1]`, in `f32`. With the `std` feature on hosts with
/// hardware `f64` (the build script's `rrs_hard_f64`: x86 with SSE2, AArch64), by way of
/// `f64`'s `ln(1 + e)`: `1 + e` is exact in `f64` for `e >= 2^-29`, and `ln` is faster than
/// `log1p` in `f32` (glibc's `log1pf` was 43% of a windowed exact step); below `2^-20`,
/// `e (1 - e / 2)` (relative error under `e^2 / 3 < 2^-41`). Otherwise libm's `log1pf`, the
/// firmware's, so that a host build without `std` (the C API's) gives the firmware's bits.
#[inline]
fn ln_1p_f32(e: f32) -> f32 {
    use num_traits::Float;
    if !cfg!(all(feature = "std", rrs_hard_f64)) {
        Float::ln_1p(e)
    } else if e < 1.0 / (1u32 << 20) as f32 {
        e * (1.0 - 0.5 * e)
    } else {
        Float::ln(1.0 + f64::from(e)) as f32
    }
}

/// `ln(1 + e)` for `e = e^-|u|` in `[0, 1]`, in `f64`. With the `std` feature on hosts with
/// hardware `f64` (as [`ln_1p_f32`]), `ln(w) + c / w` for `w = 1 + e` rounded and `c = e - (w -
/// 1)` its exact rounding error (Fast2Sum, since `e <= 1`): `ln(1 + e) = ln(w) + ln(1 + c / w)`
/// and `|c / w| <= 2^-53`, so the dropped term is below `2^-107`, and the result is within
/// about one ulp (`ln` within one, the sum rounded once); `w = 1` gives `e` itself. glibc's
/// `log1p` was a third of a windowed `f64` exact step, its `log` takes less than half as long.
/// Otherwise libm's `log1p`, as in the firmware.
#[inline]
fn ln_1p_f64(e: f64) -> f64 {
    use num_traits::Float;
    if !cfg!(all(feature = "std", rrs_hard_f64)) {
        Float::ln_1p(e)
    } else {
        let w = 1.0 + e;
        let c = e - (w - 1.0);
        Float::ln(w) + c / w
    }
}

impl_float!(f32, u32, 127, 23, f32_const, ln_1p_f32);
impl_float!(f64, u64, 1023, 52, f64_const, ln_1p_f64);

#[cfg(test)]
mod tests {
    use crate::num::Real;

    /// `ln(1 + e)` in both float types against libm's `log1p` (musl's algorithm, independent
    /// of glibc's `log` that the `std` path takes) over `[0, 1]`: every power of two and its
    /// neighbours, where `1 + e` rounds, and a dense grid: within 2 ulp (libm's own error
    /// included; measured at most 1).
    #[test]
    fn ln_1p_within_two_ulp_of_libm() {
        let mut es: Vec<f64> = (0..=1074).map(|k| libm::ldexp(1.0, -k)).collect();
        for k in 0..60 {
            let p = libm::ldexp(1.0, -k);
            es.extend([
                p * (1.0 + f64::EPSILON),
                p * (1.0 - f64::EPSILON / 2.0),
                p * 1.5,
                p * 1.25,
            ]);
        }
        es.extend((0..200_000).map(|i| f64::from(i) / 200_000.0));
        es.extend((1..100_000).map(|i| f64::from(i) * 1e-9 + 1e-12 * f64::from(i % 7)));
        let mut worst = (0u64, 0u64);
        for &e in es.iter().filter(|e| (0.0..=1.0).contains(*e)) {
            let (got, want) = (super::ln_1p_f64(e), libm::log1p(e));
            let d64 = (got.to_bits() as i64 - want.to_bits() as i64).unsigned_abs();
            let e32 = e as f32;
            let (got, want) = (super::ln_1p_f32(e32), libm::log1pf(e32));
            let d32 = (got.to_bits() as i64 - want.to_bits() as i64).unsigned_abs();
            assert!(d64 <= 2 && d32 <= 2, "e = {e:e}: f64 {d64} ulp, f32 {d32} ulp");
            worst = (worst.0.max(d64), worst.1.max(d32));
        }
        std::println!("ln_1p worst: f64 {} ulp, f32 {} ulp", worst.0, worst.1);
    }

    /// The former definition, by a saturating cast.
    fn split_by_cast<T: Real + num_traits::Float>(x: T) -> (u32, T) {
        if x < T::from_f64(65536.0) {
            let k = x.to_f64() as u32;
            (k, x - T::from_count(u64::from(k)))
        } else {
            (u32::MAX, T::ZERO)
        }
    }

    fn check<T: Real + num_traits::Float + core::fmt::Debug>(x: T) {
        let (k, f) = x.split_floor();
        let (k0, f0) = split_by_cast(x);
        assert_eq!(k, k0, "{x:?}");
        assert!(f == f0 || (f.is_nan() && f0.is_nan()), "{x:?}: {f:?} vs {f0:?}");
    }

    #[test]
    fn split_floor_equals_the_cast() {
        let edges = [0.0, -0.0, 0.5, 1.0, 1.5, 2.5, 65535.0, 65536.0, 1e30, -1.0, -0.25];
        for &x in &edges {
            check(x as f32);
            check(x);
        }
        for x in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, f32::MIN_POSITIVE, 65535.996] {
            check(x);
        }
        check(f64::NAN);
        check(65_535.999_999_999_99_f64);
        // Every f32 in [0, 64) at a stride, the neighbours of each integer up to 2^16, and
        // random f64 values.
        let mut bits = 0u32;
        while f32::from_bits(bits) < 64.0 {
            check(f32::from_bits(bits));
            bits += 97;
        }
        for n in 0..65536u32 {
            let x = n as f32;
            check(x);
            check(f32::from_bits(x.to_bits().wrapping_sub(1)));
            check(f32::from_bits(x.to_bits() + 1));
            let y = f64::from(n);
            check(f64::from_bits(y.to_bits().wrapping_sub(1)));
            check(f64::from_bits(y.to_bits() + 1));
        }
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..200_000 {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            check((state >> 11) as f64 / (1u64 << 53) as f64 * 70_000.0);
        }
    }
}
