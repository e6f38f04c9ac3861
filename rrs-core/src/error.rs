//! What can go wrong, as values: the core never panics on bad input.

use core::fmt;

/// An error from observing or shaping a reward.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Error {
    /// A reward was NaN or infinite; it was rejected and no state changed.
    NonFinite,
    /// Shaping needs statistics, and none have been observed yet.
    Empty,
    /// A finite reward that would take the float statistics' sums beyond the type's range
    /// (their mean or standard deviation could no longer be represented): rejected, and no
    /// state changed. Running statistics refuse exactly the rewards whose sums would overflow;
    /// a window of `N` refuses `|r| > sqrt(MAX / (8 N))` (`f32`, `N = 1024`: `2.0e17`), which
    /// keeps every partial sum and merge of its block scheme finite. Fixed point never:
    /// its sums are exact and its results saturate (see the crate README).
    OutOfRange,
    /// The configuration is invalid.
    InvalidConfig(ConfigError),
    /// A running state that this configuration cannot have produced was given to
    /// [`Shaper::from_state`](crate::Shaper::from_state): an alpha other than the fixed one, or
    /// for the adaptive rule an alpha that is not finite and `> 0` or a step count past the
    /// window (a checkpoint resumed with another configuration, for example).
    StateMismatch,
}

/// Why a [`Config`](crate::Config) was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ConfigError {
    /// A fixed alpha, `alpha_min` or `alpha_max` was not strictly positive (or not finite).
    AlphaNotPositive,
    /// `alpha_min > alpha_max`.
    AlphaBoundsReversed,
    /// The adaptive-alpha window was 0.
    ZeroWindow,
    /// The scale floor `eps` was not strictly positive (or not finite).
    EpsNotPositive,
    /// [`Activation::Exact`](crate::Activation::Exact) was asked of a fixed-point type.
    ExactNeedsFloat,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidConfig(e) => write!(f, "{}: {e}", self.message()),
            _ => f.write_str(self.message()),
        }
    }
}

impl ConfigError {
    /// What is wrong, in one line (also the `Display` text).
    pub const fn message(&self) -> &'static str {
        match self {
            Self::AlphaNotPositive => "alpha must be finite and > 0",
            Self::AlphaBoundsReversed => "alpha_min must not exceed alpha_max",
            Self::ZeroWindow => "the adaptive-alpha window must be at least 1",
            Self::EpsNotPositive => "eps must be finite and > 0",
            Self::ExactNeedsFloat => "the exact activation needs f32 or f64; use Rational",
        }
    }
}

impl Error {
    /// What went wrong, in one line, without the configuration detail.
    pub const fn message(&self) -> &'static str {
        match self {
            Self::NonFinite => "reward is NaN or infinite",
            Self::Empty => "no reward statistics yet: observe a reward before shaping",
            Self::OutOfRange => "reward too large for the statistics' float range",
            Self::InvalidConfig(_) => "invalid configuration",
            Self::StateMismatch => "the running state does not fit the configuration",
        }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.message())
    }
}

impl core::error::Error for Error {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            Self::InvalidConfig(e) => Some(e),
            _ => None,
        }
    }
}

impl core::error::Error for ConfigError {}

impl From<ConfigError> for Error {
    fn from(e: ConfigError) -> Self {
        Self::InvalidConfig(e)
    }
}
