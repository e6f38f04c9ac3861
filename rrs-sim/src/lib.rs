#![doc = include_str!("../README.md")]

mod error;
pub mod setup;
pub mod tasks;

pub use error::{SETUP_FIX, SimError};
pub use tasks::{Env, Step, TaskName, make};
