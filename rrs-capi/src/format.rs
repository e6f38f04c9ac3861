//! The two number formats of the C API and how their values are kept in state memory: as raw
//! 32-bit words (every bit pattern is a value of either format).

use rrs_core::fixed::types::I16F16;
use rrs_core::{Real, Summary};

/// A number format of the C API: `float` or Q16.16.
pub(crate) trait Format: Real {
    /// The first word of an initialized state of this format.
    const MAGIC: u32;
    /// The raw bits.
    fn to_word(self) -> u32;
    /// The value of raw bits (any bit pattern).
    fn from_word(word: u32) -> Self;
    /// Whether statistics are within the format's range: finite, and a standard deviation no
    /// smaller than the population's spread allows.
    fn in_range(s: &Summary<Self>) -> bool;
}

impl Format for f32 {
    const MAGIC: u32 = u32::from_le_bytes(*b"RRSf");
    fn to_word(self) -> u32 {
        self.to_bits()
    }
    fn from_word(word: u32) -> Self {
        f32::from_bits(word)
    }
    /// rrs-core's `f32` statistics (Welford) keep `M2`, the sum of squared deviations, in an
    /// `f32`; when it overflows (rewards 2e38 and -2e38) the standard deviation comes out as 0,
    /// or infinite. Any population has `sum (x - mean)^2 >= (max - min)^2 / 2`, that is
    /// `std >= (max - min) / sqrt(2 n)`; a standard deviation below half of that, that is
    /// `8 n std^2 < (max - min)^2` (in `f64`, where none of it overflows), is such a failure, as
    /// is a non-finite mean or std.
    fn in_range(s: &Summary<Self>) -> bool {
        let spread = f64::from(s.max) - f64::from(s.min);
        let std = f64::from(s.std);
        s.mean.is_finite()
            && s.std.is_finite()
            && 8.0 * s.count as f64 * std * std >= spread * spread
    }
}

impl Format for I16F16 {
    const MAGIC: u32 = u32::from_le_bytes(*b"RRSq");
    fn to_word(self) -> u32 {
        self.to_bits().cast_unsigned()
    }
    fn from_word(word: u32) -> Self {
        I16F16::from_bits(word.cast_signed())
    }
    /// rrs-core's Q16.16 statistics are exact integer sums, and every value is finite.
    fn in_range(_: &Summary<Self>) -> bool {
        true
    }
}
