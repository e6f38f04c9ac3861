//! What defines a run: [`TrainConfig`], its defaults, its checks, and its `config.toml` form.
use rrs_std::{BatchShaper, Variant};
use serde::{Deserialize, Serialize};

use super::arm::{Arm, ArmKind};
use super::shaping::Shaping;
use crate::algo::{AlgoName, Hyper};
use crate::{SimError, TaskName};

/// Default of `--rc-simple-step` (`beta_c` of `rc:simple`): 1e-3, a running average over about
/// the last thousand rewards. It settles within the 25,000 random steps, before learning starts,
/// and then follows the change of the average reward as the policy improves (tens of thousands of
/// steps) with an error of about `sqrt(beta_c / 2) = 2%` of the rewards' standard deviation.
pub const RC_SIMPLE_STEP: f64 = 1e-3;
/// Default of `--rc-value-step` (`eta * alpha_v` of `rc:value`): 3e-4, `eta = 1` times the
/// critics' learning rate (Naik et al. scale the average-reward step by the value step size);
/// the estimate moves about as fast as the critic it centers.
pub const RC_VALUE_STEP: f64 = 3e-4;

/// Hidden layers of a network at most (a cap on what a configuration file can ask for; the
/// papers' networks have two).
pub const MAX_LAYERS: usize = 64;
/// Width of a hidden layer at most (the papers' are 256 to 400).
pub const MAX_WIDTH: usize = 1 << 16;
/// Batch size at most (the papers' is 256).
pub const MAX_BATCH: usize = 1 << 20;

fn rc_simple_step() -> f64 {
    RC_SIMPLE_STEP
}
fn rc_value_step() -> f64 {
    RC_VALUE_STEP
}

/// Everything that defines a run (what `config.toml` records). Fields added after the first
/// study have serde defaults, so that older `config.toml` files still read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainConfig {
    /// The task's name.
    pub task: String,
    /// The learner.
    pub algo: AlgoName,
    /// The shaping arm.
    pub shaping: Shaping,
    /// `beta` of the reward noise (0: clean rewards).
    pub reward_noise: f64,
    /// The seed every random source derives from.
    pub seed: u64,
    /// Environment steps in all.
    pub steps: u64,
    /// Uniformly random actions (and no updates) for this many first steps.
    pub start_steps: u64,
    /// Steps between evaluations (and one at step 0).
    pub eval_every: u64,
    /// Deterministic episodes per evaluation.
    pub eval_episodes: u32,
    /// Steps between checkpoints (taken at the next episode boundary).
    pub checkpoint_every: u64,
    /// Replay buffer capacity.
    pub buffer_size: usize,
    /// Training rewards over which the logged reward standard deviation is taken.
    pub reward_std_window: usize,
    /// `rrs:auto`: steps per alpha update.
    pub rrs_window: u32,
    /// `rrs:auto`: lower bound of alpha.
    pub alpha_min: f32,
    /// `rrs:auto`: upper bound (and start) of alpha.
    pub alpha_max: f32,
    /// `rc:simple`: step size `beta_c` of the running average.
    #[serde(default = "rc_simple_step")]
    pub rc_simple_step: f64,
    /// `rc:value`: step size `eta * alpha_v` of the value-based estimate.
    #[serde(default = "rc_value_step")]
    pub rc_value_step: f64,
    /// The learner's hyperparameters.
    pub hyper: Hyper,
}

impl TrainConfig {
    /// The defaults of the issue and the papers for `task` and `algo`.
    pub fn new(task: TaskName, algo: AlgoName) -> Self {
        Self {
            task: task.name().to_owned(),
            algo,
            shaping: Shaping::None,
            reward_noise: 0.0,
            seed: 0,
            steps: 1_000_000,
            start_steps: 25_000,
            eval_every: 5_000,
            eval_episodes: 10,
            checkpoint_every: 50_000,
            buffer_size: 1_000_000,
            reward_std_window: 5_000,
            rrs_window: 100_000,
            alpha_min: 0.5,
            alpha_max: 1.0,
            rc_simple_step: RC_SIMPLE_STEP,
            rc_value_step: RC_VALUE_STEP,
            hyper: Hyper::defaults(algo),
        }
    }

    /// The task.
    ///
    /// # Errors
    /// For an unknown name (a hand-edited config).
    pub fn task_name(&self) -> Result<TaskName, String> {
        self.task.parse().map_err(|e: SimError| e.to_string())
    }

    fn auto(&self) -> Variant<f32> {
        Variant::RrsAuto {
            window: self.rrs_window,
            alpha_min: self.alpha_min,
            alpha_max: self.alpha_max,
        }
    }

    /// The rrs-std variant of the arm (`None` for the arms computed in [`super::arm`]).
    pub fn variant(&self) -> Variant<f32> {
        match self.shaping {
            Shaping::None | Shaping::RcSimple | Shaping::RcValue | Shaping::Affine => Variant::None,
            Shaping::CenterBuffer => Variant::Centering,
            Shaping::Nrs => Variant::Normalize,
            Shaping::RrsFixed(alpha) | Shaping::RrsFixedFrozen(alpha) => {
                Variant::RrsFixed { alpha }
            }
            Shaping::RrsAuto | Shaping::RrsAutoFrozen => self.auto(),
        }
    }

    /// The arm's shaping state at the start of a run.
    ///
    /// # Errors
    /// For invalid shaping parameters, naming the flag.
    pub fn arm(&self) -> Result<Arm, String> {
        let kind = match self.shaping {
            Shaping::RcSimple => ArmKind::RcSimple(self.rc_simple_step),
            Shaping::RcValue => ArmKind::RcValue(self.rc_value_step),
            Shaping::Affine => ArmKind::Affine,
            Shaping::RrsFixedFrozen(_) | Shaping::RrsAutoFrozen => ArmKind::Frozen,
            _ => ArmKind::Plain,
        };
        Arm::new(self.variant(), kind).map_err(|e| format!("--shaping {}: {e}", self.shaping))
    }

    /// Checks the values that would fail later.
    ///
    /// # Errors
    /// A message naming the bad value.
    pub fn validate(&self) -> Result<(), String> {
        self.task_name()?;
        let h = &self.hyper;
        let finite = [h.gamma, h.tau, h.actor_lr, h.critic_lr, h.policy_noise, h.noise_clip]
            .into_iter()
            .chain([h.expl_noise, h.init_temperature, h.temperature_lr])
            .chain(h.target_entropy)
            .all(f32::is_finite);
        let checks: [(bool, &str); 13] = [
            (self.steps > 0, "--steps must be above 0"),
            (self.eval_every > 0, "--eval-every must be above 0"),
            (self.checkpoint_every > 0, "--checkpoint-every must be above 0"),
            (self.buffer_size > 0, "--buffer-size must be above 0"),
            (self.reward_std_window > 0, "--reward-std-window must be above 0"),
            (h.batch > 0, "--batch-size must be above 0"),
            (
                !h.hidden.is_empty() && h.hidden.iter().all(|&w| w > 0),
                "--hidden needs widths above 0",
            ),
            (
                self.reward_noise.is_finite() && self.reward_noise >= 0.0,
                "--reward-noise must be >= 0",
            ),
            (h.policy_delay > 0, "--policy-delay must be above 0"),
            (
                h.hidden.len() <= MAX_LAYERS && h.hidden.iter().all(|&w| w <= MAX_WIDTH),
                "--hidden takes at most 64 widths of at most 65536",
            ),
            (h.batch <= MAX_BATCH, "--batch-size must be at most 1048576"),
            (
                self.steps.checked_add(self.checkpoint_every).is_some(),
                "--steps plus --checkpoint-every must be below 2^64",
            ),
            (finite, "the learner's hyperparameters must be finite numbers"),
        ];
        if let Some((_, msg)) = checks.iter().find(|(ok, _)| !ok) {
            return Err((*msg).to_owned());
        }
        BatchShaper::new(self.variant()).map_err(|e| format!("--shaping {}: {e}", self.shaping))?;
        self.arm()?;
        Ok(())
    }

    /// The configuration as TOML (flat keys; the hyperparameters under `[hyper]`).
    ///
    /// # Errors
    /// When a value has no TOML form (a seed above `i64::MAX`).
    pub fn to_toml(&self) -> Result<String, String> {
        toml::to_string(self).map_err(|e| format!("config.toml: {e}"))
    }

    /// Reads a `config.toml`, of this version or an earlier one (an old `rc` reads as
    /// `center:buffer`, what it computed; keys added later take their defaults; unknown tables
    /// such as `[build]` are ignored).
    ///
    /// # Errors
    /// When the text is not such a configuration.
    pub fn from_toml(text: &str) -> Result<Self, String> {
        toml::from_str(text).map_err(|e| e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn config_toml_round_trips() {
        let mut c = TrainConfig::new(TaskName::Hopper, AlgoName::Sac);
        c.shaping = Shaping::RrsFixedFrozen(0.5);
        c.seed = 7;
        c.reward_noise = 0.01;
        c.rc_value_step = 1e-4;
        c.hyper.target_entropy = Some(-2.5);
        c.hyper.hidden = vec![64, 32];
        let text = c.to_toml().unwrap();
        assert!(text.contains("algo = \"sac\"") && text.contains("shaping = \"rrs:0.5:frozen\""));
        assert!(text.contains("[hyper]") && text.contains("hidden = [64, 32]"), "{text}");
        assert_eq!(TrainConfig::from_toml(&text).unwrap(), c);
        // The [build] table that `train` appends is ignored by the reader.
        let with_build = format!("{text}\n[build]\ngit_commit = \"abc\"\n");
        assert_eq!(TrainConfig::from_toml(&with_build).unwrap(), c);
    }

    /// The first study's files, as the earlier `writeln!` code wrote them.
    #[test]
    fn the_first_studys_config_files_still_read() {
        let runs = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../results/first-study/sweep/runs");
        let mut n = 0;
        for entry in std::fs::read_dir(&runs).unwrap() {
            let path = entry.unwrap().path().join("config.toml");
            let text = std::fs::read_to_string(&path).unwrap();
            let c = TrainConfig::from_toml(&text).unwrap_or_else(|e| panic!("{path:?}: {e}"));
            // Keys the files lack take today's defaults; the others are the files' values.
            assert_eq!((c.steps, c.start_steps, c.rrs_window), (60_000, 10_000, 6_000));
            assert_eq!((c.rc_simple_step, c.rc_value_step), (RC_SIMPLE_STEP, RC_VALUE_STEP));
            assert_eq!(c.hyper.hidden, [256, 256]);
            assert!(text.contains(&format!("shaping = \"{}\"", c.shaping)), "{text}");
            n += 1;
        }
        assert_eq!(n, 18);
    }

    #[test]
    fn an_old_rc_run_reads_as_center_buffer() {
        let old = "task = \"Hopper\"\nalgo = \"ddpg\"\nshaping = \"rc\"\nreward_noise = 0.0\n\
                   seed = 3\nsteps = 1000\nstart_steps = 100\neval_every = 100\n\
                   eval_episodes = 1\ncheckpoint_every = 500\nbuffer_size = 1000\n\
                   reward_std_window = 50\nrrs_window = 20\nalpha_min = 0.5\nalpha_max = 1.0\n\n\
                   [hyper]\nhidden = [400, 300]\nbatch = 256\ngamma = 0.99\ntau = 0.005\n\
                   actor_lr = 0.0003\ncritic_lr = 0.0003\npolicy_noise = 0.2\nnoise_clip = 0.5\n\
                   policy_delay = 2\nexpl_noise = 0.1\ninit_temperature = 1.0\n\
                   temperature_lr = 0.0003\n";
        let c = TrainConfig::from_toml(old).unwrap();
        assert_eq!((c.shaping, c.algo, c.seed), (Shaping::CenterBuffer, AlgoName::Ddpg, 3));
        assert_eq!(c.hyper.hidden, [400, 300]);
        assert_eq!(c.hyper.actor_lr, 3e-4);
    }

    #[test]
    fn ddpg_defaults_are_the_current_ourddpg_and_the_preset_the_old_one() {
        let h = TrainConfig::new(TaskName::Hopper, AlgoName::Ddpg).hyper;
        assert_eq!(
            (h.hidden.as_slice(), h.actor_lr, h.critic_lr, h.batch),
            (&[256, 256][..], 3e-4, 3e-4, 256)
        );
        let old = h.ddpg_pre2021();
        assert_eq!(
            (old.hidden.as_slice(), old.actor_lr, old.critic_lr),
            (&[400, 300][..], 1e-3, 1e-3)
        );
        assert_eq!(old.batch, 256);
    }
}
