//! The error type of rrs-sim.
use std::fmt;

/// What the set-up command is, for error messages that say how to fix a set-up problem.
pub const SETUP_FIX: &str = "run `bash scripts/setup` from the repository root";

/// Everything that can go wrong when making or stepping an environment.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum SimError {
    /// The MuJoCo library, the Python venv or Gymnasium's task models are missing or of the wrong
    /// version. The message names the fix, [`SETUP_FIX`].
    Setup(String),
    /// MuJoCo could not load a task model.
    Model(String),
    /// An unknown task name; the message lists the valid ones.
    UnknownTask(String),
    /// An action, `qpos` or `qvel` of the wrong length.
    Length {
        /// What had the wrong length: `"action"`, `"qpos"` or `"qvel"`.
        what: &'static str,
        /// The length the task needs.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// An action, `qpos` or `qvel` with a NaN or infinite element.
    NotFinite {
        /// What held the value: `"action"`, `"qpos"` or `"qvel"`.
        what: &'static str,
        /// Index of the first non-finite element.
        index: usize,
        /// The element.
        value: f64,
    },
    /// The simulation went unstable: MuJoCo found a NaN, infinite or huge (over 1e10) position,
    /// velocity or acceleration and reset its state. The episode is over; call a reset.
    Unstable {
        /// Which check fired (`"position"`, `"velocity"` or `"acceleration"`).
        quantity: &'static str,
        /// Simulation time of the step, seconds.
        time: f64,
    },
    /// `step` was called before the first reset, or after the episode ended (terminated,
    /// truncated or unstable) without a reset.
    NeedsReset,
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Setup(msg) => write!(f, "{msg}: {SETUP_FIX}"),
            Self::Model(msg) => write!(f, "cannot load the task model: {msg}"),
            Self::UnknownTask(name) => write!(
                f,
                "unknown task `{name}`; valid tasks: {}",
                crate::TaskName::ALL.map(|t| t.name()).join(", ")
            ),
            Self::Length { what, expected, got } => {
                write!(f, "{what} has length {got}, the task needs {expected}")
            }
            Self::NotFinite { what, index, value } => {
                write!(f, "{what}[{index}] is {value}, not a finite number")
            }
            Self::Unstable { quantity, time } => write!(
                f,
                "simulation unstable at t = {time} s: bad {quantity} (NaN, infinite or over 1e10); \
                 reset the environment"
            ),
            Self::NeedsReset => write!(f, "the episode is over (or never began): reset first"),
        }
    }
}

impl std::error::Error for SimError {}
