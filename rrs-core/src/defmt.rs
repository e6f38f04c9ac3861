//! `defmt::Format` for the crate's types (feature `defmt`), so firmware can log them cheaply.

use defmt::{Format, Formatter, write};

use crate::activation::Activation;
use crate::alpha::{Adaptive, AlphaRule};
use crate::error::{ConfigError, Error};
use crate::normalize::Scale;
use crate::shaper::Config;
use crate::stats::Summary;

impl Format for Error {
    fn format(&self, f: Formatter<'_>) {
        match self {
            Self::NonFinite => write!(f, "reward is NaN or infinite"),
            Self::Empty => write!(f, "no reward statistics yet"),
            Self::InvalidConfig(e) => write!(f, "invalid configuration: {}", e),
        }
    }
}

impl Format for ConfigError {
    fn format(&self, f: Formatter<'_>) {
        let what = match self {
            Self::AlphaNotPositive => "alpha must be finite and > 0",
            Self::AlphaBoundsReversed => "alpha_min must not exceed alpha_max",
            Self::ZeroWindow => "the adaptive-alpha window must be at least 1",
            Self::EpsNotPositive => "eps must be finite and > 0",
            Self::ExactNeedsFloat => "the exact activation needs f32 or f64",
        };
        write!(f, "{=str}", what)
    }
}

impl Format for Scale {
    fn format(&self, f: Formatter<'_>) {
        match self {
            Self::Max => write!(f, "max"),
            Self::MaxAbs => write!(f, "max_abs"),
            Self::Std => write!(f, "std"),
        }
    }
}

impl Format for Activation {
    fn format(&self, f: Formatter<'_>) {
        match self {
            Self::Exact => write!(f, "exact"),
            Self::Rational => write!(f, "rational"),
        }
    }
}

impl<T: Format> Format for AlphaRule<T> {
    fn format(&self, f: Formatter<'_>) {
        match self {
            Self::Fixed(a) => write!(f, "alpha {}", a),
            Self::Adaptive(Adaptive { window, min, max }) => {
                write!(f, "adaptive alpha in [{}, {}] every {} steps", min, max, window)
            }
        }
    }
}

impl<T: Format> Format for Config<T> {
    fn format(&self, f: Formatter<'_>) {
        write!(f, "scale {} eps {} {} ({})", self.scale, self.eps, self.alpha, self.activation)
    }
}

impl<T: Format> Format for Summary<T> {
    fn format(&self, f: Formatter<'_>) {
        write!(
            f,
            "n {=u64} mean {} std {} min {} max {}",
            self.count, self.mean, self.std, self.min, self.max
        )
    }
}
