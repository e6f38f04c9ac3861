//! The folders of a sweep, the files that `rrs-sim train` leaves in a run's folder, and the state
//! of a run read back from them.
//!
//! ```text
//! OUT/sweep.toml            the manifest: name, training command, every run's id and flags
//! OUT/plan.toml             the plan as given
//! OUT/runs/ID/              one run: `train --out` points here
//!     sweep-run.toml        the run's id and flags (the manifest's, repeated for the run alone)
//!     train.log             the training command's stdout and stderr, appended per attempt
//!     sweep-failed          present after a failed attempt: its exit status
//!     attempts.tsv          one line per attempt: when, host, CPU model, Slurm task, requeues
//!     run.lock              present while a process writes the run (`crate::train::lock`)
//!     (train's files)       metrics CSV, config, summary, checkpoints
//! OUT/slurm/NAME.sbatch     the job-array script (Slurm executor)
//! OUT/slurm/jobs.tsv        the submitted tasks: job id, array index, run id, one a line
//! OUT/slurm/logs/           the array tasks' output
//! ```
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};

use super::plan::Run;

/// What `rrs-sim train --out DIR` writes into DIR (`crate::train::files` names the same files;
/// a test checks that they agree); the only place this module spells these names.
pub mod train_files {
    /// The learning curve, one row per evaluation, with the columns below.
    pub const METRICS_CSV: &str = "metrics.csv";
    /// The run's configuration in binary form, written first: its presence means `--resume`
    /// works.
    pub const CONFIG: &str = "config.bin";
    /// The latest checkpoint (deleted when the run finishes, unless the plan keeps it).
    pub const CHECKPOINT: &str = "checkpoint.bin";
    /// The final summary, written when the run is complete: its presence means finished.
    pub const SUMMARY: &str = "summary.toml";
    /// Environment steps so far.
    pub const STEP: &str = "step";
    /// Mean return of the evaluation episodes.
    pub const EVAL_MEAN: &str = "eval_mean";
    /// Standard deviation of the evaluation returns.
    pub const EVAL_STD: &str = "eval_std";
    /// Alpha of the RRS activation (empty for the other variants).
    pub const ALPHA: &str = "alpha";
    /// Standard deviation of the last training rewards (5,000 by default).
    pub const REWARD_STD: &str = "reward_std";
    /// Wall-clock seconds since the run started (summed over resumed attempts).
    pub const WALL_S: &str = "wall_s";
    // Since issue 14 (older files lack these columns; read them by name, missing = NaN).
    /// Mean of the replay buffer's rewards (`D`); empty at step 0.
    pub const MEAN_D: &str = "mean_D";
    /// Largest reward in the buffer.
    pub const MAX_D: &str = "max_D";
    /// Smallest reward in the buffer.
    pub const MIN_D: &str = "min_D";
    /// Population standard deviation of the buffer's rewards.
    pub const STD_D: &str = "std_D";
    /// Mean of the last update's shaped rewards; empty before the first update.
    pub const BATCH_MEAN: &str = "batch_mean";
    /// Population standard deviation of the last update's shaped rewards.
    pub const BATCH_STD: &str = "batch_std";
    /// The last update's batch mean of `Q(s, a)` (first critic).
    pub const Q_MEAN: &str = "q_mean";
    /// The last update's critic mean squared error (mean of the critics).
    pub const CRITIC_LOSS: &str = "critic_loss";
    /// The latest policy loss.
    pub const ACTOR_LOSS: &str = "actor_loss";
    /// SAC's entropy temperature (empty for TD3 and DDPG).
    pub const TEMPERATURE: &str = "temperature";
    /// The centering estimate of `rc:simple` and `rc:value` (empty for the other arms).
    pub const RBAR: &str = "rbar";
    /// Seconds the evaluation took.
    pub const EVAL_S: &str = "eval_s";
    /// Every column, in the order `train` writes them.
    pub const ALL: [&str; 18] = [
        STEP,
        EVAL_MEAN,
        EVAL_STD,
        ALPHA,
        REWARD_STD,
        WALL_S,
        MEAN_D,
        MAX_D,
        MIN_D,
        STD_D,
        BATCH_MEAN,
        BATCH_STD,
        Q_MEAN,
        CRITIC_LOSS,
        ACTOR_LOSS,
        TEMPERATURE,
        RBAR,
        EVAL_S,
    ];
}

/// The manifest file of a sweep folder.
pub const MANIFEST: &str = "sweep.toml";
/// A run's own record, inside its folder.
pub const RUN_RECORD: &str = "sweep-run.toml";
/// A run's log, inside its folder.
pub const RUN_LOG: &str = "train.log";
/// The marker of a failed attempt, inside a run's folder.
pub const FAILED: &str = "sweep-failed";
/// Where each attempt at a run ran, inside its folder ([`Attempt`]).
pub const ATTEMPTS: &str = "attempts.tsv";
/// The header of [`ATTEMPTS`].
pub const ATTEMPTS_HEADER: &str = "unix_time\thost\tcpu\tslurm_task\tslurm_restarts";

/// Where one attempt at a run ran: a line of its `attempts.tsv`. A run requeued onto another
/// node has one line per node, so a run that mixed CPU types shows (gemm's kernels, and so the
/// run's numbers, depend on the CPU type).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Attempt {
    /// Unix time of the start.
    pub unix_time: u64,
    /// The host.
    pub host: String,
    /// Its CPU model.
    pub cpu: String,
    /// The Slurm array task (`JOB_INDEX`), `-` outside Slurm.
    pub slurm_task: String,
    /// Slurm's `SLURM_RESTART_COUNT`, `-` outside Slurm.
    pub slurm_restarts: String,
}

impl Attempt {
    /// Its line, without the newline.
    pub fn line(&self) -> String {
        format!(
            "{}\t{}\t{}\t{}\t{}",
            self.unix_time, self.host, self.cpu, self.slurm_task, self.slurm_restarts
        )
    }
}

/// The attempts recorded in the run folder `dir` (none for a folder made before they were).
pub fn attempts(dir: &Path) -> Vec<Attempt> {
    let text = std::fs::read_to_string(dir.join(ATTEMPTS)).unwrap_or_default();
    text.lines()
        .filter(|l| *l != ATTEMPTS_HEADER)
        .filter_map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            let [t, host, cpu, task, restarts] = f[..] else { return None };
            Some(Attempt {
                unix_time: t.parse().ok()?,
                host: host.to_string(),
                cpu: cpu.to_string(),
                slurm_task: task.to_string(),
                slurm_restarts: restarts.to_string(),
            })
        })
        .collect()
}

/// What a sweep folder holds about its runs.
#[derive(Debug, Clone, Deserialize, Serialize)]
pub struct Manifest {
    /// The plan's name.
    pub name: String,
    /// The training command that each run's flags are appended to.
    pub train: Vec<String>,
    /// The runs, in plan order (the Slurm array index is the position here).
    pub runs: Vec<Run>,
}

impl Manifest {
    /// Reads `DIR/sweep.toml`.
    ///
    /// # Errors
    /// When it is missing or unreadable.
    pub fn load(dir: &Path) -> Result<Self> {
        let path = dir.join(MANIFEST);
        let text = std::fs::read_to_string(&path).with_context(|| {
            format!("cannot read {} (is {} a sweep folder?)", path.display(), dir.display())
        })?;
        toml::from_str(&text).with_context(|| format!("{} is not a sweep manifest", path.display()))
    }

    /// Writes `DIR/sweep.toml` (through a temporary file, so that a reader never sees half).
    ///
    /// # Errors
    /// When it cannot be written.
    pub fn save(&self, dir: &Path) -> Result<()> {
        write_atomic(&dir.join(MANIFEST), &toml::to_string(self)?)
    }
}

/// Writes a file through a uniquely named temporary file beside it and a rename (train's
/// atomic write, which two concurrent writers can share).
///
/// # Errors
/// When either step fails.
pub fn write_atomic(path: &Path, text: &str) -> Result<()> {
    crate::train::files::write_atomic(path, text.as_bytes()).map_err(anyhow::Error::msg)
}

/// The folder of run `id` in sweep folder `dir`.
pub fn run_dir(dir: &Path, id: &str) -> PathBuf {
    dir.join("runs").join(id)
}

/// Where a run stands, read from its folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RunState {
    /// Nothing started yet.
    Pending,
    /// Started and not finished: `train --resume` continues it. The step of its last
    /// evaluation, when it has one.
    Partial(Option<u64>),
    /// The last attempt failed; the text is what `sweep-failed` says.
    Failed(String),
    /// The summary is there.
    Finished,
}

impl RunState {
    /// Reads the state of the run whose folder is `dir`.
    pub fn of(dir: &Path) -> Self {
        if dir.join(train_files::SUMMARY).exists() {
            return Self::Finished;
        }
        if let Ok(why) = std::fs::read_to_string(dir.join(FAILED)) {
            return Self::Failed(why.trim().to_string());
        }
        if dir.join(train_files::CONFIG).exists() || dir.join(train_files::METRICS_CSV).exists() {
            return Self::Partial(last_step(dir));
        }
        Self::Pending
    }

    /// A short word for tables.
    pub fn word(&self) -> &'static str {
        match self {
            Self::Pending => "pending",
            Self::Partial(_) => "partial",
            Self::Failed(_) => "failed",
            Self::Finished => "finished",
        }
    }
}

/// The step of the last row of a run's metrics CSV.
pub fn last_step(dir: &Path) -> Option<u64> {
    let text = std::fs::read_to_string(dir.join(train_files::METRICS_CSV)).ok()?;
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = lines.next()?;
    let col = header.split(',').position(|h| h.trim() == train_files::STEP)?;
    let last = lines.next_back()?;
    last.split(',').nth(col)?.trim().parse::<f64>().ok().map(|s| s as u64)
}

#[cfg(test)]
mod tests {
    use super::train_files as tf;
    use crate::train::files;

    /// The sweep and the report read the files that `train` writes, under the same names.
    #[test]
    fn the_contract_matches_train() {
        assert_eq!(tf::METRICS_CSV, files::METRICS_CSV);
        assert_eq!(tf::CONFIG, files::CONFIG_BIN);
        assert_eq!(tf::SUMMARY, files::SUMMARY);
        assert_eq!(tf::CHECKPOINT, files::CHECKPOINT);
        assert_eq!(tf::ALL, files::METRICS_COLUMNS);
        assert_eq!(files::metrics_header().split(',').collect::<Vec<_>>(), tf::ALL);
    }
}
