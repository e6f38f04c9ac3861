#![cfg_attr(not(any(test, feature = "std")), no_std)]
#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]

pub mod activation;
pub mod alpha;
mod coefficients;
#[cfg(feature = "defmt")]
mod defmt;
mod error;
#[cfg(feature = "fixed")]
mod knuth;
pub mod normalize;
pub mod num;
#[cfg(feature = "fixed")]
mod q16;
mod shaper;
pub mod stats;
#[cfg(feature = "fixed")]
mod wide;

pub use activation::{Activation, f_alpha};
pub use alpha::{Adaptive, AlphaRule, AlphaState};
pub use error::{ConfigError, Error};
pub use normalize::Scale;
pub use num::Real;
pub use shaper::{Config, Shaper, State};
pub use stats::{RunningStats, Statistics, Summary, WindowStats};

#[cfg(feature = "fixed")]
pub use fixed;
