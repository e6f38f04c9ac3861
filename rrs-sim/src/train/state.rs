//! The whole state of a run at an episode boundary (what a checkpoint holds), and the seeds of
//! its random sources.
use std::collections::VecDeque;

use rand::SeedableRng;
use rand_pcg::Pcg64;
use rrs_std::{ReplayBuffer, RewardNoise};
use serde::{Deserialize, Serialize};

use super::arm::Arm;
use super::config::TrainConfig;
use super::provenance::Build;
use crate::algo::{Agent, UpdateStats};

/// What a checkpoint holds: the whole state of a run at an episode boundary.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrainState {
    /// The run's configuration.
    pub config: TrainConfig,
    /// Environment steps taken.
    pub step: u64,
    /// Training episodes started.
    pub episode: u64,
    /// The replay buffer (raw, or noisy, rewards) and its sampler.
    pub buffer: ReplayBuffer,
    /// The shaping arm and its state (alpha, centering estimate, frozen statistics, ...).
    pub arm: Arm,
    /// The reward noise, when `reward_noise > 0`.
    pub noise: Option<RewardNoise>,
    /// The learner.
    pub agent: Agent,
    /// The generator of the random start actions.
    pub rng: Pcg64,
    /// The last training rewards (for the logged standard deviation).
    pub recent: VecDeque<f32>,
    /// The last evaluation: step, mean, std.
    pub last_eval: Option<(u64, f64, f64)>,
    /// The best evaluation mean so far.
    pub best_eval: Option<f64>,
    /// What the last update saw (`None` before the first).
    pub last_update: Option<UpdateStats>,
    /// Mean and population std of the last update's shaped rewards.
    pub last_batch: Option<(f64, f64)>,
    /// Wall-clock seconds spent by earlier processes of this run.
    pub wall_s: f64,
    /// Steps of the learning phase timed so far, and their seconds (evaluation excluded).
    pub learn_steps: u64,
    /// Seconds of those steps.
    pub learn_s: f64,
    /// Where the next checkpoint is due.
    pub next_checkpoint: u64,
    /// The distinct builds (binaries) that have worked on this run, in order.
    pub builds: Vec<Build>,
}

/// splitmix64: independent seeds for each random source of a run.
pub(crate) fn derive_seed(seed: u64, stream: u64) -> u64 {
    let mut z = seed ^ stream.wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

pub(crate) const STREAM_AGENT: u64 = 1;
pub(crate) const STREAM_BUFFER: u64 = 2;
pub(crate) const STREAM_NOISE: u64 = 3;
pub(crate) const STREAM_ACTIONS: u64 = 4;
pub(crate) const STREAM_TRAIN_ENV: u64 = 5;
pub(crate) const STREAM_EVAL_ENV: u64 = 6;

impl TrainState {
    /// The state of a run before its first step.
    ///
    /// # Errors
    /// For an invalid configuration or a task that cannot be made.
    pub fn fresh(config: &TrainConfig, obs_dim: usize, act_dim: usize) -> Result<Self, String> {
        config.validate()?;
        let seed = config.seed;
        let buffer = ReplayBuffer::new(
            config.buffer_size,
            obs_dim,
            act_dim,
            derive_seed(seed, STREAM_BUFFER),
        )
        .map_err(|e| format!("--buffer-size: {e}"))?;
        let noise = if config.reward_noise > 0.0 {
            Some(RewardNoise::new(config.reward_noise, derive_seed(seed, STREAM_NOISE))?)
        } else {
            None
        };
        Ok(Self {
            config: config.clone(),
            step: 0,
            episode: 0,
            buffer,
            arm: config.arm()?,
            noise,
            agent: Agent::new(
                config.algo,
                &config.hyper,
                obs_dim,
                act_dim,
                derive_seed(seed, STREAM_AGENT),
            ),
            rng: Pcg64::seed_from_u64(derive_seed(seed, STREAM_ACTIONS)),
            // Grows to the window as rewards arrive: a huge window reserves nothing up front.
            recent: VecDeque::with_capacity(config.reward_std_window.min(1 << 16)),
            last_eval: None,
            best_eval: None,
            last_update: None,
            last_batch: None,
            wall_s: 0.0,
            learn_steps: 0,
            learn_s: 0.0,
            next_checkpoint: config.checkpoint_every,
            builds: Vec::new(),
        })
    }

    /// Checks a loaded state (a checkpoint whose checksum holds) against its own configuration
    /// and the task's dimensions, so that a state no run of this configuration can reach is a
    /// clear error rather than a panic or wrong numbers later: a valid configuration, a learner
    /// and a replay buffer of its shapes, its shaping arm, reward noise and windows, and counts
    /// and times a run can have.
    ///
    /// # Errors
    /// A message naming the first part that does not fit.
    pub fn check(&self, obs_dim: usize, act_dim: usize) -> Result<(), String> {
        let c = &self.config;
        c.validate()?;
        self.agent.check(c.algo, &c.hyper, obs_dim, act_dim)?;
        let b = &self.buffer;
        if (b.obs_dim(), b.act_dim(), b.capacity()) != (obs_dim, act_dim, c.buffer_size) {
            return Err(format!(
                "a replay buffer of {} transitions of {} observations and {} actions, not {} of \
                 {obs_dim} and {act_dim}",
                b.capacity(),
                b.obs_dim(),
                b.act_dim(),
                c.buffer_size
            ));
        }
        self.arm.check(&c.arm()?)?;
        match &self.noise {
            None if c.reward_noise == 0.0 => {}
            Some(n) if n.beta() == c.reward_noise => {}
            _ => return Err(format!("reward noise other than --reward-noise {}", c.reward_noise)),
        }
        let counts_fit = self.step <= c.steps
            && self.episode <= self.step
            && b.len() as u64 <= self.step
            && self.recent.len() <= c.reward_std_window
            && self.recent.len() as u64 <= self.step
            && self.recent.iter().all(|r| r.is_finite())
            && self.learn_steps <= self.step
            && self.last_eval.is_none_or(|(s, m, d)| s <= self.step && !m.is_nan() && !d.is_nan())
            && self.last_eval.is_some() == self.best_eval.is_some()
            && self
                .step
                .checked_add(c.checkpoint_every)
                .is_some_and(|limit| self.next_checkpoint <= limit);
        let times_fit = [self.wall_s, self.learn_s].iter().all(|t| t.is_finite() && *t >= 0.0);
        if !counts_fit || !times_fit {
            return Err(format!(
                "counts or times no run reaches (step {}, episode {}, {} transitions, {} recent \
                 rewards, {} learning steps, next checkpoint {}, last evaluation {:?})",
                self.step,
                self.episode,
                b.len(),
                self.recent.len(),
                self.learn_steps,
                self.next_checkpoint,
                self.last_eval
            ));
        }
        Ok(())
    }

    /// Population standard deviation of the recent training rewards.
    pub fn recent_reward_std(&self) -> f64 {
        let n = self.recent.len() as f64;
        if n == 0.0 {
            return f64::NAN;
        }
        let mean = self.recent.iter().map(|&r| f64::from(r)).sum::<f64>() / n;
        (self.recent.iter().map(|&r| (f64::from(r) - mean).powi(2)).sum::<f64>() / n).sqrt()
    }

    /// Records `build` as one that worked on this run (once).
    pub fn note_build(&mut self, build: &Build) {
        if !self.builds.contains(build) {
            self.builds.push(build.clone());
        }
    }
}
