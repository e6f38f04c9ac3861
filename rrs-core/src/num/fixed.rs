//! [`Real`] and [`Fixed`] for `I16F16` and `I32F32`: saturating arithmetic, exact integer
//! moments and sums, and the integer activation kernels of `q16.rs`.

use crate::activation::kind::Activation;
use crate::coefficients::{EXP2_NEG, LOG1P_RATIO};
use crate::num::sealed::Sealed;
use crate::num::{Fixed, Real};
use crate::stats::moments::{ExactMoments, ExactMoments32};
use crate::stats::sum::{ExactSum, ExactSum64};
use fixed::types::{I16F16, I32F32};

macro_rules! impl_fixed {
    (
        $t:ident, $bits:ty, $frac:expr, $work:ty, $round_half:expr, $conv:ident,
        $moments:ty, $sum:ty
    ) => {
        /// Compile-time conversion of a coefficient, rounding to nearest.
        const fn $conv(x: f64) -> $t {
            let y = x * (1u64 << $frac) as f64;
            let y = if y >= 0.0 { y + 0.5 } else { y - 0.5 };
            $t::from_bits(y as $bits)
        }

        impl Sealed for $t {}

        impl Fixed for $t {
            const FRAC_BITS: u32 = $frac;
            #[inline]
            fn to_raw(self) -> i64 {
                self.to_bits() as i64
            }
            #[inline]
            fn from_raw(raw: i128) -> Self {
                let clamped = raw.clamp(<$bits>::MIN as i128, <$bits>::MAX as i128);
                $t::from_bits(clamped as $bits)
            }
        }

        impl Real for $t {
            type Moments = $moments;
            type Sum = $sum;
            type Work = $work;

            const NAME: &'static str = stringify!($t);
            const ZERO: Self = $t::ZERO;
            const HALF: Self = $t::from_bits(1 << ($frac - 1));
            const ONE: Self = $t::ONE;
            const MAX: Self = $t::MAX;
            const MIN: Self = $t::MIN;
            const TINY: Self = $t::DELTA;
            const DEFAULT_EPS: Self = $t::DELTA;
            const HAS_EXACT: bool = false;
            const LOG2_E: Self = $t::LOG2_E;
            const EXP2_NEG: [Self; 7] = const_table!($conv, EXP2_NEG);
            const LOG1P_RATIO: [Self; 7] = const_table!($conv, LOG1P_RATIO);

            #[inline]
            fn from_f64(x: f64) -> Self {
                if x.is_nan() { $t::ZERO } else { $t::saturating_from_num(x) }
            }
            #[inline]
            fn to_f64(self) -> f64 {
                self.to_num::<f64>()
            }
            #[inline]
            fn from_count(n: u64) -> Self {
                $t::saturating_from_num(n)
            }
            #[inline]
            fn is_finite(self) -> bool {
                true
            }
            #[inline]
            fn sat_add(self, rhs: Self) -> Self {
                self.saturating_add(rhs)
            }
            #[inline]
            fn sat_sub(self, rhs: Self) -> Self {
                self.saturating_sub(rhs)
            }
            #[inline]
            fn sat_mul(self, rhs: Self) -> Self {
                if <$bits>::BITS == 64 {
                    // Same operation, out of line on 32-bit targets (code size).
                    let p =
                        crate::wide::sat_mul_i32f32(self.to_bits() as i64, rhs.to_bits() as i64);
                    $t::from_bits(p as $bits)
                } else {
                    self.saturating_mul(rhs)
                }
            }
            #[inline]
            fn sat_div(self, rhs: Self) -> Self {
                if rhs == $t::ZERO {
                    if self > $t::ZERO {
                        $t::MAX
                    } else if self < $t::ZERO {
                        $t::MIN
                    } else {
                        $t::ZERO
                    }
                } else if <$bits>::BITS == 32 {
                    // Without the compiler's 64-bit division: see `q16::sat_div`.
                    $t::from_bits(
                        crate::q16::sat_div(self.to_bits() as i32, rhs.to_bits() as i32) as $bits
                    )
                } else if <$bits>::BITS == 64 {
                    // Without the `fixed` crate's 128-bit division (large on 32-bit
                    // cores): same result, see `wide::sat_div_frac`.
                    $t::from_bits(crate::wide::sat_div_frac(
                        self.to_bits() as i64,
                        rhs.to_bits() as i64,
                        $frac,
                    ) as $bits)
                } else {
                    self.saturating_div(rhs)
                }
            }
            #[inline]
            fn abs(self) -> Self {
                self.saturating_abs()
            }
            #[inline]
            fn split_floor(self) -> (u32, Self) {
                let bits = self.to_bits();
                if bits < 0 {
                    return (0, $t::ZERO);
                }
                ((bits >> $frac) as u32, self.frac())
            }
            #[inline]
            fn mul_exp2_neg(self, k: u32) -> Self {
                if k >= <$bits>::BITS { $t::ZERO } else { $t::from_bits(self.to_bits() >> k) }
            }
            #[inline]
            fn mul_bounded(self, rhs: Self) -> Self {
                // |self|, |rhs| <= 2: the product cannot leave the range.
                if <$bits>::BITS == 64 {
                    let p = crate::wide::wrapping_mul_i32f32(
                        self.to_bits() as i64,
                        rhs.to_bits() as i64,
                    );
                    $t::from_bits(p as $bits)
                } else {
                    self.wrapping_mul(rhs)
                }
            }
            #[inline]
            fn recip_1_2(self) -> Self {
                // self = b / 2^F with b in [2^F, 2^(F+1)]: 1 / self = 2^(2F) / b, as
                // (2^(2F) - 1) / b, at most one LSB low; 2F <= 64 for both types.
                let b = self.to_bits().max(1) as u64;
                let num =
                    if 2 * $frac == 64 { u64::MAX } else { (1u64 << (2 * $frac).min(63)) - 1 };
                $t::from_bits((num / b).min(<$bits>::MAX as u64) as $bits)
            }
            #[inline]
            fn to_work(self) -> $work {
                <$work>::from_num(self)
            }
            #[inline]
            fn from_work(w: $work) -> Self {
                // Round to nearest: add half an LSB of this type, then truncate.
                $t::saturating_from_num(w.saturating_add(<$work>::from_bits($round_half)))
            }
            #[inline]
            fn g_exact(self) -> Self {
                Real::g_rational_kernel(self)
            }
            #[inline]
            fn inverse_work(self) -> $work {
                if <$bits>::BITS == 32 {
                    <$work>::from_bits(crate::q16::inverse(self.to_bits() as i32))
                } else {
                    <$work>::ONE.sat_div(self.to_work())
                }
            }
            #[inline]
            fn g_rational_kernel(self) -> Self {
                if <$bits>::BITS == 32 {
                    $t::from_bits(crate::q16::g(self.to_bits() as i32) as $bits)
                } else {
                    $t::from_bits(crate::q16::g_i32f32(self.to_bits() as i64) as $bits)
                }
            }
            #[inline]
            fn sigmoid_rational_kernel(self) -> Self {
                if <$bits>::BITS == 32 {
                    $t::from_bits(crate::q16::sigmoid(self.to_bits() as i32) as $bits)
                } else {
                    $t::from_bits(crate::q16::sigmoid_i32f32(self.to_bits() as i64) as $bits)
                }
            }
            #[inline]
            fn f_alpha_kernel(
                x: Self,
                alpha: Self,
                inv_alpha: $work,
                // Every evaluation is the rational one in fixed point.
                _activation: Activation,
            ) -> Self {
                if alpha <= $t::ZERO {
                    // Outside the domain (alpha > 0): the smallest value, as before.
                    return $t::DELTA;
                }
                let inv = inv_alpha.to_bits().max(0) as u64;
                if <$bits>::BITS == 32 {
                    let (x, a) = (x.to_bits() as i32, alpha.to_bits() as i32);
                    let u = i64::from(x) * i64::from(a);
                    $t::from_bits(crate::q16::f_alpha(x, u, inv) as $bits)
                } else {
                    // u = alpha x in Q32.32, saturated (|u| >= 64 is a tail either way).
                    let (x, a) = (x.to_bits() as i64, alpha.to_bits() as i64);
                    let u = (i128::from(x) * i128::from(a)) >> 32;
                    let u = u.clamp(i128::from(i64::MIN), i128::from(i64::MAX)) as i64;
                    $t::from_bits(crate::q16::f_alpha_i32f32(x, u, inv) as $bits)
                }
            }
            #[inline]
            fn sigmoid_exact(self) -> Self {
                Real::sigmoid_rational_kernel(self)
            }
        }
    };
}

impl_fixed!(I16F16, i32, 16, I32F32, 1 << 15, i16f16_const, ExactMoments32, ExactSum64);
impl_fixed!(I32F32, i64, 32, I32F32, 0, i32f32_const, ExactMoments<I32F32>, ExactSum<I32F32>);
