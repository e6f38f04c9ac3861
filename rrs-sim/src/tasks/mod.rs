//! The six locomotion tasks of Gymnasium v5, the [`Env`] trait they share, and [`make`].
//!
//! Each task lives in its own file and implements [`Task`] (its observation, reward terms and
//! termination rule); [`locomotion`] holds what they share: loading the model, reset noise,
//! frame skip, truncation, input checks and instability detection.
use std::fmt;
use std::str::FromStr;

use crate::SimError;

mod ant;
mod half_cheetah;
mod hopper;
mod humanoid;
mod humanoid_standup;
pub mod locomotion;
mod walker2d;

pub use ant::Ant;
pub use half_cheetah::HalfCheetah;
pub use hopper::Hopper;
pub use humanoid::Humanoid;
pub use humanoid_standup::HumanoidStandup;
pub use locomotion::{LocomotionEnv, ResetNoise, Sim, Task};
pub use walker2d::Walker2d;

/// Episodes are truncated after this many steps (Gymnasium's `max_episode_steps` for all six).
pub const MAX_EPISODE_STEPS: u32 = 1000;

/// One of the six tasks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TaskName {
    /// `Hopper-v5`: a one-legged hopper in a plane.
    Hopper,
    /// `HalfCheetah-v5`: a planar two-legged runner; never terminates.
    HalfCheetah,
    /// `Walker2d-v5`: a planar biped.
    Walker2d,
    /// `Ant-v5`: a four-legged robot in 3-D; contact forces are in the observation.
    Ant,
    /// `Humanoid-v5`: a 3-D humanoid that should walk forward.
    Humanoid,
    /// `HumanoidStandup-v5`: a humanoid lying down that should stand up; never terminates.
    HumanoidStandup,
}

impl TaskName {
    /// All six, in the order of the paper's tables.
    pub const ALL: [TaskName; 6] = [
        TaskName::Hopper,
        TaskName::HalfCheetah,
        TaskName::Walker2d,
        TaskName::Ant,
        TaskName::Humanoid,
        TaskName::HumanoidStandup,
    ];

    /// The short name, e.g. `"HalfCheetah"`.
    pub const fn name(self) -> &'static str {
        match self {
            TaskName::Hopper => "Hopper",
            TaskName::HalfCheetah => "HalfCheetah",
            TaskName::Walker2d => "Walker2d",
            TaskName::Ant => "Ant",
            TaskName::Humanoid => "Humanoid",
            TaskName::HumanoidStandup => "HumanoidStandup",
        }
    }

    /// The model file in Gymnasium's assets directory, e.g. `"half_cheetah.xml"`.
    pub const fn model_file(self) -> &'static str {
        match self {
            TaskName::Hopper => Hopper::MODEL_FILE,
            TaskName::HalfCheetah => HalfCheetah::MODEL_FILE,
            TaskName::Walker2d => Walker2d::MODEL_FILE,
            TaskName::Ant => Ant::MODEL_FILE,
            TaskName::Humanoid => Humanoid::MODEL_FILE,
            TaskName::HumanoidStandup => HumanoidStandup::MODEL_FILE,
        }
    }

    /// Physics steps per environment step.
    pub const fn frame_skip(self) -> usize {
        match self {
            TaskName::Hopper => Hopper::FRAME_SKIP,
            TaskName::HalfCheetah => HalfCheetah::FRAME_SKIP,
            TaskName::Walker2d => Walker2d::FRAME_SKIP,
            TaskName::Ant => Ant::FRAME_SKIP,
            TaskName::Humanoid => Humanoid::FRAME_SKIP,
            TaskName::HumanoidStandup => HumanoidStandup::FRAME_SKIP,
        }
    }

    /// The lengths of the observation and of the action, as Gymnasium v5's (and [`make`]'s
    /// environments', a test checks), known without loading the model: what a sweep sizes a
    /// run's memory from.
    pub const fn spaces(self) -> (usize, usize) {
        match self {
            TaskName::Hopper => (11, 3),
            TaskName::HalfCheetah | TaskName::Walker2d => (17, 6),
            TaskName::Ant => (105, 8),
            TaskName::Humanoid | TaskName::HumanoidStandup => (348, 17),
        }
    }

    /// Gymnasium's id, e.g. `"HalfCheetah-v5"`.
    pub fn gym_id(self) -> String {
        format!("{}-v5", self.name())
    }
}

impl fmt::Display for TaskName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for TaskName {
    type Err = SimError;

    /// Parses `"Hopper"` or `"Hopper-v5"`, in any letter case.
    fn from_str(s: &str) -> Result<Self, SimError> {
        let base = s.strip_suffix("-v5").unwrap_or(s);
        TaskName::ALL
            .into_iter()
            .find(|t| t.name().eq_ignore_ascii_case(base))
            .ok_or_else(|| SimError::UnknownTask(s.to_owned()))
    }
}

/// The result of one [`Env::step`]; the slices borrow the environment's buffers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step<'a> {
    /// The observation after the step (layout as Gymnasium v5's, see each task).
    pub observation: &'a [f64],
    /// The reward, computed as Gymnasium computes it from the terms.
    pub reward: f64,
    /// The reward terms, named by [`Env::reward_terms`], signed as Gymnasium's `info`
    /// (`reward_ctrl` is the negated control cost).
    pub reward_terms: &'a [f64],
    /// The task's termination rule fired (e.g. the hopper fell).
    pub terminated: bool,
    /// The episode reached [`MAX_EPISODE_STEPS`] steps.
    pub truncated: bool,
}

/// A reinforcement-learning environment: reset, then step until terminated or truncated.
pub trait Env {
    /// Which task this is.
    fn task(&self) -> TaskName;
    /// Length of the observation.
    fn observation_dim(&self) -> usize;
    /// Length of the action.
    fn action_dim(&self) -> usize;
    /// Per action element, its `(low, high)` bounds (the actuators' control range).
    fn action_bounds(&self) -> &[(f64, f64)];
    /// Names of the reward terms, as in Gymnasium's `info` (e.g. `"reward_forward"`).
    fn reward_terms(&self) -> &'static [&'static str];
    /// Number of generalized coordinates (`qpos` length).
    fn nq(&self) -> usize;
    /// Number of degrees of freedom (`qvel` length).
    fn nv(&self) -> usize;
    /// Seconds of simulated time per step (timestep x frame skip).
    fn dt(&self) -> f64;
    /// The current generalized positions.
    fn qpos(&self) -> &[f64];
    /// The current generalized velocities.
    fn qvel(&self) -> &[f64];

    /// Starts an episode from the initial pose plus the task's reset noise, and returns the
    /// observation. `Some(seed)` reseeds the noise generator first; `None` continues its
    /// stream (as Gymnasium's `reset(seed=None)` does).
    ///
    /// # Errors
    /// [`SimError::Unstable`] if the noisy pose is unstable (not seen with the default noise).
    fn reset(&mut self, seed: Option<u64>) -> Result<&[f64], SimError>;

    /// Starts an episode from the given state (as Gymnasium's `reset` followed by `set_state`)
    /// and returns the observation.
    ///
    /// # Errors
    /// [`SimError::Length`] or [`SimError::NotFinite`] for a bad `qpos` or `qvel`.
    fn reset_to_state(&mut self, qpos: &[f64], qvel: &[f64]) -> Result<&[f64], SimError>;

    /// Applies `action` for one step (frame skip physics steps).
    ///
    /// Like Gymnasium, the action is not clipped: MuJoCo clamps the controls to
    /// [`Env::action_bounds`], and the control cost uses the action as given.
    ///
    /// # Errors
    /// [`SimError::Length`] or [`SimError::NotFinite`] for a bad action (nothing is stepped);
    /// [`SimError::NeedsReset`] before a reset or after the episode ended;
    /// [`SimError::Unstable`] when the simulation diverged (the episode is then over).
    fn step(&mut self, action: &[f64]) -> Result<Step<'_>, SimError>;
}

/// Makes the environment of a task, with Gymnasium v5's default parameters.
///
/// # Errors
/// [`SimError::Setup`] when the MuJoCo library or the task models are missing or of the wrong
/// version; [`SimError::Model`] when MuJoCo rejects a model.
pub fn make(task: TaskName) -> Result<Box<dyn Env + Send>, SimError> {
    Ok(match task {
        TaskName::Hopper => Box::new(LocomotionEnv::<Hopper>::new()?),
        TaskName::HalfCheetah => Box::new(LocomotionEnv::<HalfCheetah>::new()?),
        TaskName::Walker2d => Box::new(LocomotionEnv::<Walker2d>::new()?),
        TaskName::Ant => Box::new(LocomotionEnv::<Ant>::new()?),
        TaskName::Humanoid => Box::new(LocomotionEnv::<Humanoid>::new()?),
        TaskName::HumanoidStandup => Box::new(LocomotionEnv::<HumanoidStandup>::new()?),
    })
}
