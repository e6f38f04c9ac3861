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
            Self::InvalidConfig(e) => write!(f, "{=str}: {}", self.message(), e),
            _ => write!(f, "{=str}", self.message()),
        }
    }
}

impl Format for ConfigError {
    fn format(&self, f: Formatter<'_>) {
        write!(f, "{=str}", self.message())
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
