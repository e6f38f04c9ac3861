//! `rrs-sim train`: collect, update, evaluate, log, checkpoint.
//!
//! One environment step, then (after the random start) one gradient step on a batch sampled
//! from the replay buffer, whose raw rewards are shaped by the run's arm ([`arm`]) with the
//! buffer's statistics of that moment; the alpha rule of `rrs:auto` is stepped once per
//! environment step (one new reward). Training rewards get the seeded noise of docs/algorithm.md
//! §9 before they are stored; evaluation returns are always clean. The untrained policy is
//! evaluated at step 0, then every `--eval-every` steps and at the end.
//!
//! Files in the run's folder (names in [`files`]): `config.toml` (written first, with the build
//! that started the run), `config.bin` (what `--resume` reads), `metrics.csv` (one row per
//! evaluation, columns [`files::METRICS_COLUMNS`]), `checkpoint.bin` (rrs-std's checksummed
//! format, written atomically) and, when the run is complete, `summary.toml`.
//!
//! Checkpoints are taken at episode boundaries only (the first boundary at or after each
//! `--checkpoint-every` steps, and after Ctrl-C, which lets the current episode finish: at most
//! 1000 steps). A boundary needs no simulator state, since every training episode starts from
//! `reset(seed of that episode)`; so a resumed run computes exactly what the uninterrupted run
//! computes, bit for bit.
//!
//! Modules: [`config`] (what defines a run), [`shaping`] (the arms' names), [`arm`] (what the
//! arms compute), [`state`] (a checkpoint), [`driver`] (the loop), [`eval`] (evaluation and
//! the metrics row), [`summary`], [`progress`] (time left), [`provenance`] (the build), [`lock`]
//! (one writer per folder), [`signals`] (stopping), [`args`] (the command line).
pub mod args;
pub mod arm;
pub mod config;
pub mod driver;
pub mod eval;
pub mod files;
pub mod lock;
pub mod progress;
pub mod provenance;
pub mod shaping;
pub mod signals;
pub mod state;
pub mod summary;

pub use args::TrainArgs;
pub use arm::Arm;
pub use config::TrainConfig;
pub use driver::{Outcome, RunOptions, resume, start};
pub use eval::evaluate;
pub use shaping::{SHAPING_VALUES, Shaping};
pub use state::TrainState;
pub use summary::Summary;
