//! One attempt at one run: start `train` fresh, or `train --resume` where the run has started,
//! and read back what came of it. Shared by the local executor and the Slurm array tasks.
use std::fs::OpenOptions;
use std::io::Write as _;
use std::path::Path;
use std::process::{Command, ExitStatus, Stdio};
use std::time::{SystemTime, UNIX_EPOCH};

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};

use super::layout::{
    ATTEMPTS, ATTEMPTS_HEADER, FAILED, RUN_LOG, RUN_RECORD, RunState, train_files, write_atomic,
};
use super::plan::Run;
use crate::train::lock::{self, RunLock};

/// What a run's folder records about it: enough for an array task to start it alone.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize, Serialize)]
pub struct RunRecord {
    /// The training command that the flags are appended to.
    pub train: Vec<String>,
    /// The run.
    pub run: Run,
}

impl RunRecord {
    /// Reads `DIR/sweep-run.toml`.
    ///
    /// # Errors
    /// When it is missing or unreadable.
    pub fn load(run_dir: &Path) -> Result<Self> {
        let path = run_dir.join(RUN_RECORD);
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        toml::from_str(&text).with_context(|| format!("{} is not a run record", path.display()))
    }

    /// Writes `DIR/sweep-run.toml`, creating DIR.
    ///
    /// A record already there is replaced when it is of the same run: the same id and the same
    /// result-changing flags ([`Run::result_key`]); its output-only flags may differ.
    ///
    /// # Errors
    /// When it cannot be written, or DIR holds the record of another run.
    pub fn save(&self, run_dir: &Path) -> Result<()> {
        std::fs::create_dir_all(run_dir)
            .with_context(|| format!("cannot create {}", run_dir.display()))?;
        if let Ok(old) = Self::load(run_dir)
            && (old.run.id != self.run.id || old.run.result_key() != self.run.result_key())
        {
            bail!("{} holds another run's record", run_dir.display());
        }
        write_atomic(&run_dir.join(RUN_RECORD), &toml::to_string(self)?)
    }
}

/// How an attempt starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// `train FLAGS --out DIR`.
    Fresh,
    /// `train --resume DIR`: the run's folder has train's config.
    Resume,
}

/// The next attempt at a run: its command, how it starts, and the run folder's lock, held
/// until the attempt is over (the command works under it: [`lock::INHERIT_ENV`]).
#[derive(Debug)]
pub struct Attempt {
    /// The training command, its output appended to the run's log.
    pub cmd: Command,
    /// Fresh or resumed.
    pub start: Start,
    /// The run folder's lock.
    pub lock: RunLock,
}

/// The error of an attempt at a run whose folder another live process is writing (another
/// sweep's worker or array task, or a `train` started by hand): the lock's message.
#[derive(Debug)]
pub struct Busy(pub String);

impl std::fmt::Display for Busy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Busy {}

/// Takes the lock of the run in `run_dir` and makes the command of its next attempt.
///
/// # Errors
/// [`Busy`] when another process holds the run's lock; otherwise when the log cannot be
/// opened, or the training command is empty.
pub fn command(record: &RunRecord, run_dir: &Path) -> Result<Attempt> {
    let Some((program, pre)) = record.train.split_first() else {
        bail!("the training command is empty");
    };
    // First the lock: nothing of the folder (log, failure marker) is touched without it.
    let lock = RunLock::acquire(run_dir).map_err(Busy)?;
    let mut cmd = Command::new(program);
    cmd.env(lock::INHERIT_ENV, lock.text());
    cmd.args(pre);
    let start = if run_dir.join(train_files::CONFIG).exists() {
        cmd.arg("--resume").arg(run_dir);
        Start::Resume
    } else {
        cmd.args(record.run.argv()).arg("--out").arg(run_dir);
        Start::Fresh
    };
    let log_path = run_dir.join(RUN_LOG);
    let mut log = OpenOptions::new()
        .create(true)
        .append(true)
        .open(&log_path)
        .with_context(|| format!("cannot open {}", log_path.display()))?;
    let now = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs());
    // The command as `"program" "arg" ...` (without the lock's environment variable).
    let words: Vec<String> = std::iter::once(cmd.get_program())
        .chain(cmd.get_args())
        .map(|w| format!("{w:?}"))
        .collect();
    writeln!(log, "== rrs-sim sweep: attempt at unix time {now}: {}", words.join(" "))?;
    record_attempt(run_dir, now)?;
    cmd.stdin(Stdio::null()).stdout(log.try_clone()?).stderr(log);
    // A stale marker of an earlier attempt would make this one look failed.
    let _ = std::fs::remove_file(run_dir.join(FAILED));
    Ok(Attempt { cmd, start, lock })
}

/// Appends this attempt's line to the run's `attempts.tsv` (its header first in a new file), in
/// one write: where it runs, for a run that Slurm requeues onto other nodes.
///
/// # Errors
/// When the file cannot be written.
fn record_attempt(run_dir: &Path, now: u64) -> Result<()> {
    let env = |k: &str| std::env::var(k).ok().filter(|v| !v.is_empty());
    let slurm_task = match (env("SLURM_ARRAY_JOB_ID"), env("SLURM_ARRAY_TASK_ID")) {
        (Some(job), Some(i)) => format!("{job}_{i}"),
        _ => env("SLURM_JOB_ID").unwrap_or_else(|| "-".into()),
    };
    let attempt = super::layout::Attempt {
        unix_time: now,
        host: lock::host_name(),
        cpu: crate::train::provenance::cpu_model().replace('\t', " "),
        slurm_task,
        slurm_restarts: env("SLURM_RESTART_COUNT").unwrap_or_else(|| "-".into()),
    };
    let path = run_dir.join(ATTEMPTS);
    let mut text = String::new();
    if !path.exists() {
        text.push_str(ATTEMPTS_HEADER);
        text.push('\n');
    }
    text.push_str(&attempt.line());
    text.push('\n');
    let mut f = OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .with_context(|| format!("cannot open {}", path.display()))?;
    f.write_all(text.as_bytes()).with_context(|| format!("cannot write {}", path.display()))
}

/// How an attempt ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    /// Exited 0 and wrote its summary.
    Finished,
    /// Stopped on request (Ctrl-C); resumable.
    Interrupted,
    /// Anything else; the text says what, and is in the run's `sweep-failed` too.
    Failed(String),
    /// Not attempted: another live process holds the run's lock (the text says which).
    Busy(String),
}

/// The exit status of `rrs-sim train` when it stopped early with a checkpoint (Ctrl-C, or its
/// `--stop-after`): resumable, not failed.
pub const TRAIN_STOPPED: i32 = 130;

/// Reads what came of an attempt that exited with `status`; `stopped` says whether it was asked
/// to stop. Exit status 130 ([`TRAIN_STOPPED`]) counts as stopped. Writes `sweep-failed` for a
/// failure; deletes the checkpoint of a finished run unless `keep_checkpoint`.
///
/// # Errors
/// When the failure marker cannot be written.
pub fn conclude(
    run_dir: &Path,
    status: ExitStatus,
    stopped: bool,
    keep_checkpoint: bool,
) -> Result<Outcome> {
    let state = RunState::of(run_dir);
    if state == RunState::Finished && !keep_checkpoint {
        let _ = std::fs::remove_file(run_dir.join(train_files::CHECKPOINT));
    }
    let outcome = if state == RunState::Finished {
        Outcome::Finished
    } else if stopped || status.code() == Some(TRAIN_STOPPED) {
        Outcome::Interrupted
    } else if status.success() {
        Outcome::Failed(format!("exited 0 without writing {}", train_files::SUMMARY))
    } else {
        Outcome::Failed(format!("{status}"))
    };
    if let Outcome::Failed(why) = &outcome {
        write_atomic(
            &run_dir.join(FAILED),
            &format!("{why} (log: {})\n", run_dir.join(RUN_LOG).display()),
        )?;
    }
    Ok(outcome)
}

#[cfg(test)]
mod tests {
    use std::os::unix::process::ExitStatusExt as _;

    use super::*;

    #[test]
    fn a_finished_runs_checkpoint_goes_unless_kept() {
        let d = std::env::temp_dir().join(format!("rrs-conclude-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join(train_files::SUMMARY), "steps = 1\n").unwrap();
        for keep in [true, false] {
            std::fs::write(d.join(train_files::CHECKPOINT), "state").unwrap();
            let outcome = conclude(&d, ExitStatus::from_raw(0), false, keep).unwrap();
            assert_eq!(outcome, Outcome::Finished);
            assert_eq!(d.join(train_files::CHECKPOINT).exists(), keep);
        }
        // An unfinished run keeps it: it resumes from it.
        std::fs::remove_file(d.join(train_files::SUMMARY)).unwrap();
        std::fs::write(d.join(train_files::CHECKPOINT), "state").unwrap();
        let outcome = conclude(&d, ExitStatus::from_raw(130 << 8), false, false).unwrap();
        assert_eq!(outcome, Outcome::Interrupted);
        assert!(d.join(train_files::CHECKPOINT).exists());
        let _ = std::fs::remove_dir_all(&d);
    }
}
