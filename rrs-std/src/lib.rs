#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]

pub mod checkpoint;
pub mod cli;
mod error;
pub mod noise;
pub mod replay;
pub mod replay_stats;
pub mod shaping;

pub use error::ReplayError;
pub use noise::RewardNoise;
pub use replay::{Batch, ReplayBuffer, Transition};
pub use replay_stats::{ReplayStats, Reward};
pub use shaping::{BatchShaper, Variant};

pub use rrs_core;
