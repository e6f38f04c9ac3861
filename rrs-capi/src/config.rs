//! The configuration as it is kept in state memory: validated integer codes and raw value
//! words, never Rust enums, so that no bit pattern of the memory is an invalid value. The codes
//! are checked again, with the same rules, every time a state is used.

use rrs_core::{Activation, Config, Scale};

use crate::format::Format;
use crate::{
    RRS_ACTIVATION_DEFAULT, RRS_ACTIVATION_EXACT, RRS_ACTIVATION_RATIONAL, RRS_ALPHA_ADAPTIVE,
    RRS_ALPHA_FIXED, RRS_ALPHA_HIGHEST, RRS_ALPHA_LOWEST, RRS_EPS_HIGHEST, RRS_SCALE_MAX,
    RRS_SCALE_MAX_ABS, RRS_SCALE_STD, RrsConfig,
};

/// The configuration in state memory: `RRS_*` codes (the activation resolved: never
/// `RRS_ACTIVATION_DEFAULT`) and the values as raw words of the number format (eps resolved).
/// The unused values of the fixed rule (bounds, window) are 0.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Codes {
    pub scale: u32,
    pub alpha_mode: u32,
    pub activation: u32,
    pub window: u32,
    pub alpha: u32,
    pub alpha_min: u32,
    pub alpha_max: u32,
    pub eps: u32,
}

impl Codes {
    /// The words, in order (for the checksum).
    pub fn words(&self) -> [u32; 8] {
        [
            self.scale,
            self.alpha_mode,
            self.activation,
            self.window,
            self.alpha,
            self.alpha_min,
            self.alpha_max,
            self.eps,
        ]
    }
}

/// An alpha value in the accepted range (NaN is not).
fn alpha_ok(a: f32) -> bool {
    (RRS_ALPHA_LOWEST..=RRS_ALPHA_HIGHEST).contains(&a)
}

/// A C configuration checked as `float`s (the same rules for both formats) and rounded to the
/// format `T`; `None` if invalid.
pub(crate) fn encode<T: Format>(c: &RrsConfig) -> Option<Codes> {
    let activation = match c.activation {
        RRS_ACTIVATION_DEFAULT if T::HAS_EXACT => RRS_ACTIVATION_EXACT,
        RRS_ACTIVATION_DEFAULT => RRS_ACTIVATION_RATIONAL,
        a => a,
    };
    let word = |x: f32| T::from_f64(f64::from(x)).to_word();
    let eps = if c.eps == 0.0 {
        T::DEFAULT_EPS.to_word()
    } else if c.eps > 0.0 && c.eps <= RRS_EPS_HIGHEST {
        word(c.eps)
    } else {
        return None;
    };
    let (alpha, alpha_min, alpha_max, window) = match c.alpha_mode {
        RRS_ALPHA_FIXED if alpha_ok(c.alpha) => (word(c.alpha), 0, 0, 0),
        RRS_ALPHA_ADAPTIVE if alpha_ok(c.alpha_min) && alpha_ok(c.alpha_max) => {
            (word(c.alpha_max), word(c.alpha_min), word(c.alpha_max), c.window)
        }
        _ => return None,
    };
    let codes = Codes {
        scale: c.scale,
        alpha_mode: c.alpha_mode,
        activation,
        window,
        alpha,
        alpha_min,
        alpha_max,
        eps,
    };
    decode::<T>(&codes).map(|_| codes)
}

/// An alpha value of the format in the accepted range.
pub(crate) fn alpha_in_range<T: Format>(a: T) -> bool {
    let lowest = T::from_f64(f64::from(RRS_ALPHA_LOWEST));
    let highest = T::from_f64(f64::from(RRS_ALPHA_HIGHEST));
    a >= lowest && a <= highest
}

/// The rrs-core configuration of stored codes, checked with the rules of [`encode`] (in the
/// format, after rounding); `None` for any code or value that `encode` cannot produce.
pub(crate) fn decode<T: Format>(c: &Codes) -> Option<Config<T>> {
    let scale = match c.scale {
        RRS_SCALE_MAX => Scale::Max,
        RRS_SCALE_MAX_ABS => Scale::MaxAbs,
        RRS_SCALE_STD => Scale::Std,
        _ => return None,
    };
    let activation = match c.activation {
        RRS_ACTIVATION_EXACT if T::HAS_EXACT => Activation::Exact,
        RRS_ACTIVATION_RATIONAL => Activation::Rational,
        _ => return None,
    };
    let eps = T::from_word(c.eps);
    let eps_highest = T::from_f64(f64::from(RRS_EPS_HIGHEST));
    if !(eps > T::ZERO && eps <= eps_highest) {
        return None;
    }
    let config = Config::<T>::new().with_scale(scale).with_eps(eps).with_activation(activation);
    let (alpha, min, max) =
        (T::from_word(c.alpha), T::from_word(c.alpha_min), T::from_word(c.alpha_max));
    let config = match c.alpha_mode {
        RRS_ALPHA_FIXED
            if alpha_in_range(alpha) && c.alpha_min == 0 && c.alpha_max == 0 && c.window == 0 =>
        {
            config.with_fixed_alpha(alpha)
        }
        RRS_ALPHA_ADAPTIVE
            if alpha_in_range(min)
                && alpha_in_range(max)
                && min <= max
                && c.window > 0
                && c.alpha == c.alpha_max =>
        {
            config.with_adaptive_alpha(c.window, min, max)
        }
        _ => return None,
    };
    config.validate().ok().map(|()| config)
}
