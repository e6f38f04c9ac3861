#![doc = include_str!("../README.md")]

pub mod algo;
mod error;
pub mod nn;
pub mod report;
pub mod rollout;
pub mod setup;
pub mod sweep;
pub mod tasks;
pub mod train;

pub use error::{SETUP_FIX, SimError};
pub use tasks::{Env, Step, TaskName, make};
