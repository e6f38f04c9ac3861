//! The figures of a finished run: [`Summary`], written as `summary.toml`.
use serde::{Deserialize, Serialize};

use super::state::TrainState;

/// The figures of a finished run (what `summary.toml` records). Optional keys are left out of
/// the file when they do not apply.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Steps taken.
    pub steps: u64,
    /// The last evaluation's mean return.
    pub final_eval_mean: f64,
    /// Its standard deviation over episodes.
    pub final_eval_std: f64,
    /// The best evaluation mean (step 0's included).
    pub best_eval_mean: f64,
    /// The final alpha (arms with RRS's activation).
    pub alpha: Option<f32>,
    /// SAC's final temperature.
    pub temperature: Option<f32>,
    /// `rc:simple`, `rc:value`: the final centering estimate.
    pub rbar: Option<f64>,
    /// `affine`: the slope fixed at the end of the random phase.
    pub affine_a: Option<f32>,
    /// `affine`: the offset.
    pub affine_b: Option<f32>,
    /// `rrs:V:frozen`: the frozen summary's mean of `D`.
    pub frozen_mean: Option<f32>,
    /// Its population std.
    pub frozen_std: Option<f32>,
    /// Its minimum.
    pub frozen_min: Option<f32>,
    /// Its maximum.
    pub frozen_max: Option<f32>,
    /// Wall-clock seconds of the run, all processes.
    pub wall_s: f64,
    /// Gradient steps taken.
    pub learn_steps: u64,
    /// Environment steps per second of the learning phase (one gradient step each), without
    /// evaluation.
    pub learn_steps_per_s: f64,
    /// GEMM work per second of those steps, GFLOP/s (2 FLOP per multiply-add).
    pub gflops_per_s: f64,
    /// The git commit of the binary that finished the run (`unknown` when git could not tell).
    pub git_commit: String,
    /// Whether that checkout had uncommitted changes.
    pub git_dirty: bool,
    /// The fingerprint of the binary that finished the run.
    pub binary_hash: String,
    /// The fingerprints of every distinct binary that worked on the run (more than one when it
    /// was resumed by another build: its numbers mix builds).
    pub binary_hashes: Vec<String>,
    /// The host that finished the run (output only: not part of its configuration or id).
    #[serde(default)]
    pub host: String,
    /// Its CPU model ([`super::provenance::cpu_model`]): results are bit-identical per CPU type.
    #[serde(default)]
    pub cpu: String,
}

impl Summary {
    /// The summary of the finished run in `st`, `wall_s` seconds long.
    pub fn of(st: &TrainState, wall_s: f64) -> Self {
        let (_, mean, std) = st.last_eval.unwrap_or((st.step, f64::NAN, f64::NAN));
        let learn_steps_per_s = st.learn_steps as f64 / st.learn_s.max(1e-12);
        let build = super::provenance::current();
        let frozen = st.arm.frozen();
        Self {
            steps: st.step,
            final_eval_mean: mean,
            final_eval_std: std,
            best_eval_mean: st.best_eval.unwrap_or(f64::NAN),
            alpha: st.arm.alpha(),
            temperature: st.agent.temperature(),
            rbar: st.arm.rbar(),
            affine_a: st.arm.affine().map(|c| c.0),
            affine_b: st.arm.affine().map(|c| c.1),
            frozen_mean: frozen.map(|f| f.mean),
            frozen_std: frozen.map(|f| f.std),
            frozen_min: frozen.map(|f| f.min),
            frozen_max: frozen.map(|f| f.max),
            wall_s,
            learn_steps: st.learn_steps,
            learn_steps_per_s,
            gflops_per_s: st.agent.macs_per_update(st.config.hyper.batch)
                * 2.0
                * learn_steps_per_s
                * 1e-9,
            git_commit: build.git_commit.clone(),
            git_dirty: build.git_dirty,
            binary_hash: build.binary_hash.clone(),
            binary_hashes: st.builds.iter().map(|b| b.binary_hash.clone()).collect(),
            host: super::lock::host_name(),
            cpu: super::provenance::cpu_model(),
        }
    }

    /// As TOML.
    ///
    /// # Errors
    /// When a value has no TOML form (a step count above `i64::MAX`).
    pub fn to_toml(&self) -> Result<String, String> {
        toml::to_string(self).map_err(|e| format!("summary.toml: {e}"))
    }
}
