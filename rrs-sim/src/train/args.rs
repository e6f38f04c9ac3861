//! The command line of `rrs-sim train`: [`TrainArgs`], and the configuration its flags describe.
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use super::config::{RC_SIMPLE_STEP, RC_VALUE_STEP, TrainConfig};
use super::driver::{Outcome, RunOptions, resume, start};
use super::shaping::Shaping;
use crate::TaskName;
use crate::algo::AlgoName;

/// Arguments of `rrs-sim train` (every hyperparameter can be set; unset ones take the paper's
/// defaults for the chosen algorithm).
#[derive(Debug, Clone, clap::Args)]
pub struct TrainArgs {
    /// The task: Hopper, HalfCheetah, Walker2d, Ant, Humanoid or HumanoidStandup (any case,
    /// "-v5" optional).
    #[arg(long, required_unless_present = "resume")]
    pub task: Option<TaskName>,
    /// The learner: td3, sac or ddpg.
    #[arg(long, default_value = "td3")]
    pub algo: AlgoName,
    /// Reward shaping arm: none; rc:simple, rc:value (Reward Centering, Naik et al. 2024: the
    /// simple and the value-based estimator of the average reward); center:buffer (r - mean_D
    /// over the buffer, this project's ablation, called `rc` before); nrs (normalization only,
    /// an ablation, not in the paper); affine (a fixed a*r+b matched to RRS(1) at the end of the
    /// random phase); rrs:VALUE (fixed alpha), rrs:auto; rrs:VALUE:frozen, rrs:auto:frozen (RRS
    /// with the buffer statistics frozen at the end of the random phase).
    #[arg(long, default_value = "none")]
    pub shaping: Shaping,
    /// Relative noise of the training rewards, beta of docs/algorithm.md §9 (the paper: 0.01).
    #[arg(long, alias = "noise", default_value_t = 0.0, value_name = "BETA")]
    pub reward_noise: f64,
    /// Seed of every random source of the run.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Environment steps in all.
    #[arg(long, default_value_t = 1_000_000)]
    pub steps: u64,
    /// The run's folder (config.toml, metrics.csv, checkpoint.bin, summary.toml).
    #[arg(long, value_name = "DIR", required_unless_present = "resume")]
    pub out: Option<PathBuf>,
    /// Continue the run in DIR from its last checkpoint (its config is used; other run flags
    /// are ignored).
    #[arg(long, value_name = "DIR", conflicts_with = "out")]
    pub resume: Option<PathBuf>,
    /// Random actions, and no updates, for this many first steps.
    #[arg(long, default_value_t = 25_000)]
    pub start_steps: u64,
    /// Steps between evaluations.
    #[arg(long, default_value_t = 5_000)]
    pub eval_every: u64,
    /// Deterministic episodes per evaluation (on an environment seeded apart).
    #[arg(long, default_value_t = 10)]
    pub eval_episodes: u32,
    /// Steps between checkpoints (each taken at the next episode boundary).
    #[arg(long, default_value_t = 50_000)]
    pub checkpoint_every: u64,
    /// Replay buffer capacity.
    #[arg(long, default_value_t = 1_000_000)]
    pub buffer_size: usize,
    /// Training rewards over which metrics.csv's reward_std is taken.
    #[arg(long, default_value_t = 5_000)]
    pub reward_std_window: usize,
    /// rrs:auto: steps per alpha update.
    #[arg(long, default_value_t = 100_000)]
    pub rrs_window: u32,
    /// rrs:auto: lower bound of alpha.
    #[arg(long, default_value_t = 0.5)]
    pub alpha_min: f32,
    /// rrs:auto: upper bound and start of alpha.
    #[arg(long, default_value_t = 1.0)]
    pub alpha_max: f32,
    /// rc:simple: step size beta_c of the running average of the rewards (see the README for
    /// the choice).
    #[arg(long, default_value_t = RC_SIMPLE_STEP)]
    pub rc_simple_step: f64,
    /// rc:value: step size eta * alpha_v of the value-based average-reward estimate (eta = 1
    /// times the critics' learning rate 3e-4).
    #[arg(long, default_value_t = RC_VALUE_STEP)]
    pub rc_value_step: f64,
    /// DDPG as the TD3 reference code's "OurDDPG" before its 2021 revision: 400-300 networks
    /// and Adam 1e-3 for actor and critic (the default is the current one: 256-256, 3e-4, batch
    /// 256). --hidden, --actor-lr and --critic-lr still override.
    #[arg(long)]
    pub ddpg_pre2021: bool,
    /// Hidden layer widths, comma-separated [default: 256,256; 400,300 with --ddpg-pre2021].
    #[arg(long, value_delimiter = ',')]
    pub hidden: Option<Vec<usize>>,
    /// Minibatch size.
    #[arg(long, default_value_t = 256)]
    pub batch_size: usize,
    /// Discount.
    #[arg(long, default_value_t = 0.99)]
    pub gamma: f32,
    /// Polyak coefficient of the target networks.
    #[arg(long, default_value_t = 0.005)]
    pub tau: f32,
    /// Adam learning rate of the policy [default: 3e-4; 1e-3 with --ddpg-pre2021].
    #[arg(long)]
    pub actor_lr: Option<f32>,
    /// Adam learning rate of the critics [default: 3e-4; 1e-3 with --ddpg-pre2021].
    #[arg(long)]
    pub critic_lr: Option<f32>,
    /// TD3: standard deviation of the target policy smoothing noise.
    #[arg(long, default_value_t = 0.2)]
    pub policy_noise: f32,
    /// TD3: clip of the smoothing noise.
    #[arg(long, default_value_t = 0.5)]
    pub noise_clip: f32,
    /// TD3: critic updates per policy update.
    #[arg(long, default_value_t = 2)]
    pub policy_delay: u32,
    /// TD3, DDPG: standard deviation of the exploration noise.
    #[arg(long, default_value_t = 0.1)]
    pub expl_noise: f32,
    /// SAC: initial temperature.
    #[arg(long, default_value_t = 1.0)]
    pub init_temperature: f32,
    /// SAC: learning rate of the log temperature.
    #[arg(long, default_value_t = 3e-4)]
    pub temperature_lr: f32,
    /// SAC: target entropy [default: -dim(A)].
    #[arg(long, allow_hyphen_values = true)]
    pub target_entropy: Option<f32>,
    /// No log lines.
    #[arg(long)]
    pub quiet: bool,
    /// Stop with a checkpoint at the first episode boundary at or after this step (as Ctrl-C
    /// would); for testing --resume.
    #[arg(long, hide = true)]
    pub stop_after: Option<u64>,
}

impl TrainArgs {
    /// The configuration these flags describe (`None` with `--resume`).
    pub fn config(&self) -> Option<TrainConfig> {
        let task: TaskName = self.task?;
        let mut c = TrainConfig::new(task, self.algo);
        c.shaping = self.shaping;
        c.reward_noise = self.reward_noise;
        c.seed = self.seed;
        c.steps = self.steps;
        c.start_steps = self.start_steps;
        c.eval_every = self.eval_every;
        c.eval_episodes = self.eval_episodes;
        c.checkpoint_every = self.checkpoint_every;
        c.buffer_size = self.buffer_size;
        c.reward_std_window = self.reward_std_window;
        c.rrs_window = self.rrs_window;
        c.alpha_min = self.alpha_min;
        c.alpha_max = self.alpha_max;
        c.rc_simple_step = self.rc_simple_step;
        c.rc_value_step = self.rc_value_step;
        if self.ddpg_pre2021 {
            c.hyper = c.hyper.ddpg_pre2021();
        }
        let h = &mut c.hyper;
        if let Some(hidden) = &self.hidden {
            h.hidden.clone_from(hidden);
        }
        h.batch = self.batch_size;
        h.gamma = self.gamma;
        h.tau = self.tau;
        if let Some(lr) = self.actor_lr {
            h.actor_lr = lr;
        }
        if let Some(lr) = self.critic_lr {
            h.critic_lr = lr;
        }
        h.policy_noise = self.policy_noise;
        h.noise_clip = self.noise_clip;
        h.policy_delay = self.policy_delay;
        h.expl_noise = self.expl_noise;
        h.init_temperature = self.init_temperature;
        h.temperature_lr = self.temperature_lr;
        h.target_entropy = self.target_entropy;
        Some(c)
    }

    /// Runs `train` with these flags, holding the run folder's lock ([`super::lock`]) throughout.
    ///
    /// # Errors
    /// A message for the user; among them, that another process is writing the folder.
    pub fn run(&self, interrupt: Option<Arc<AtomicBool>>) -> Result<Outcome, String> {
        if self.ddpg_pre2021 && self.algo != AlgoName::Ddpg {
            return Err("--ddpg-pre2021 applies to --algo ddpg only".into());
        }
        let opts = RunOptions {
            interrupt,
            stop_after: self.stop_after,
            progress: !self.quiet && std::io::stderr().is_terminal(),
            quiet: self.quiet,
        };
        match (&self.resume, self.config(), &self.out) {
            (Some(dir), _, _) => {
                if !dir.is_dir() {
                    return Err(format!("{} holds no run (no such folder)", dir.display()));
                }
                let _lock = super::lock::RunLock::acquire(dir)?;
                resume(dir, &opts)
            }
            (None, Some(config), Some(dir)) => {
                config.validate()?;
                std::fs::create_dir_all(dir).map_err(super::files::io_err(dir))?;
                let _lock = super::lock::RunLock::acquire(dir)?;
                start(&config, dir, &opts)
            }
            _ => Err("give --task and --out, or --resume DIR".into()),
        }
    }
}
