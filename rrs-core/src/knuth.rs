//! Knuth's algorithm D for a dividend of two words by a divisor of one word, with half-word
//! digits (Hacker's Delight, 2nd ed., `divlu`): the one long-division routine of the fixed-point
//! code, at 32 bits ([`q16`](crate::q16), cores with a 32-bit divide instruction) and at 64 bits
//! ([`wide`](crate::wide), 128-by-64-bit division on cores without a wider one).

use num_traits::{PrimInt, Unsigned, WrappingAdd, WrappingMul, WrappingSub};

/// `(u1 * 2^W + u0) / v` and the remainder for the word width `W` of `T`, for `u1 < v` (so that
/// the quotient fits in one word; `v > 0` follows): two half-word quotient digits, each from
/// one word division and at most two corrections.
#[inline]
pub(crate) fn div_2by1<T>(u1: T, u0: T, v: T) -> (T, T)
where
    T: PrimInt + Unsigned + WrappingAdd + WrappingMul + WrappingSub,
{
    let half = (T::zero().count_zeros() / 2) as usize;
    let (one, b) = (T::one(), T::one() << half);
    debug_assert!(u1 < v);
    let s = v.leading_zeros() as usize;
    let v = v << s;
    let (vn1, vn0) = (v >> half, v & (b - one));
    let un32 = if s == 0 { u1 } else { (u1 << s) | (u0 >> (2 * half - s)) };
    let un10 = u0 << s;
    let (un1, un0) = (un10 >> half, un10 & (b - one));

    let digit = |un: T, low: T| -> T {
        let mut q = un / vn1;
        let mut rhat = un - q * vn1;
        // At most two corrections; `q < b` is checked first, so `q * vn0` cannot overflow.
        while q >= b || q * vn0 > (rhat << half) + low {
            q = q - one;
            rhat = rhat + vn1;
            if rhat >= b {
                break;
            }
        }
        q
    };
    let q1 = digit(un32, un1);
    let un21 = (un32 << half).wrapping_add(&un1).wrapping_sub(&q1.wrapping_mul(&v));
    let q0 = digit(un21, un0);
    let r = (un21 << half).wrapping_add(&un0).wrapping_sub(&q0.wrapping_mul(&v)) >> s;
    ((q1 << half) | q0, r)
}
