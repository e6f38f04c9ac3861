//! One array task of a Slurm sweep (`rrs-sim sweep --run-one ID --out DIR`): one attempt at one
//! run in the foreground, the job's signals passed on, and a requeue when the time runs out.
//!
//! The job script asks Slurm for an early warning, `--signal=B:USR1@MARGIN`: SIGUSR1 to this
//! process (the batch shell's `exec`), MARGIN seconds before the time limit. The task passes it
//! on to `train` as SIGTERM (one clean stop: finish the episode, checkpoint, exit 130) and,
//! once `train` has stopped, requeues its own job (`scontrol requeue`), which resumes the run
//! from the checkpoint: at most `max_requeues` times (Slurm's `SLURM_RESTART_COUNT` counts
//! them). SIGTERM, SIGINT or SIGHUP (`scancel`, a preemption, the time limit itself) are passed
//! on too, but requeue nothing: a cancelled run stays cancelled, a preempted one is requeued by
//! Slurm (the script says `--requeue`), and the next `rrs-sim sweep` resubmits the others.
use std::path::Path;
use std::process::Command;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result, bail};
use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;
use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM, SIGUSR1};

use super::exec::{self, Attempt, Outcome, RunRecord};
use super::layout::{RUN_LOG, RunState, run_dir};

/// Whether the task requeues its job: the run stopped after the time limit's early warning,
/// and the job has been requeued fewer than `max` times.
pub fn should_requeue(warned: bool, outcome: &Outcome, restarts: u32, max: u32) -> bool {
    warned && *outcome == Outcome::Interrupted && restarts < max
}

/// Runs one attempt at run `id` of the sweep folder `dir` (deleting its checkpoint when it
/// finishes, unless `keep_checkpoint`); see the [module docs](self).
///
/// # Errors
/// When the run failed, was stopped, is being written by another process, or cannot start.
pub fn run_one(dir: &Path, id: &str, max_requeues: u32, keep_checkpoint: bool) -> Result<()> {
    let rd = run_dir(dir, id);
    if RunState::of(&rd) == RunState::Finished {
        eprintln!("rrs-sim sweep: {id} has finished already");
        return Ok(());
    }
    let record = RunRecord::load(&rd)?;
    let Attempt { mut cmd, start, lock } = exec::command(&record, &rd)?;
    let mut signals = signal_hook::iterator::Signals::new([SIGTERM, SIGINT, SIGHUP, SIGUSR1])
        .context("cannot install the signal handlers")?;
    let mut child = cmd.spawn().with_context(|| format!("cannot start {:?}", record.train))?;
    eprintln!("rrs-sim sweep: {id}: {start:?}, log {}", rd.join(RUN_LOG).display());
    let (warned, stopped) = (Arc::new(AtomicBool::new(false)), Arc::new(AtomicBool::new(false)));
    let handle = signals.handle();
    let pid = Pid::from_raw(child.id() as i32);
    let thread = {
        let (warned, stopped) = (warned.clone(), stopped.clone());
        std::thread::spawn(move || {
            for signal in signals.forever() {
                if signal == SIGUSR1 {
                    warned.store(true, Ordering::SeqCst);
                }
                // One SIGTERM is one clean stop; train reads any more as the same stop.
                if !stopped.swap(true, Ordering::SeqCst) {
                    eprintln!("rrs-sim sweep: signal {signal}: SIGTERM to train");
                    let _ = kill(pid, Signal::SIGTERM);
                }
            }
        })
    };
    let status = child.wait()?;
    handle.close();
    let _ = thread.join();
    let outcome = exec::conclude(&rd, status, stopped.load(Ordering::SeqCst), keep_checkpoint)?;
    drop(lock);
    let restarts = std::env::var("SLURM_RESTART_COUNT").ok().and_then(|s| s.parse().ok());
    let job = std::env::var("SLURM_JOB_ID").ok();
    if let Some(job) = &job
        && should_requeue(
            warned.load(Ordering::SeqCst),
            &outcome,
            restarts.unwrap_or(0),
            max_requeues,
        )
    {
        eprintln!(
            "rrs-sim sweep: {id} stopped before the time limit; requeueing job {job} \
             (requeue {} of at most {max_requeues})",
            restarts.unwrap_or(0) + 1
        );
        let o = Command::new("scontrol").args(["requeue", job]).output();
        match o {
            Ok(o) if o.status.success() => return Ok(()),
            Ok(o) => eprintln!(
                "rrs-sim sweep: scontrol requeue {job}: {}; the next `rrs-sim sweep` resubmits {id}",
                String::from_utf8_lossy(&o.stderr).trim()
            ),
            Err(e) => eprintln!("rrs-sim sweep: cannot run scontrol: {e}"),
        }
    }
    match outcome {
        Outcome::Finished => Ok(()),
        Outcome::Interrupted => bail!("{id} was stopped; it resumes at the next attempt"),
        Outcome::Failed(why) => bail!("{id} failed: {why}"),
        Outcome::Busy(why) => bail!("{id}: {why}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_a_warned_stop_under_the_cap_requeues() {
        assert!(should_requeue(true, &Outcome::Interrupted, 0, 3));
        assert!(should_requeue(true, &Outcome::Interrupted, 2, 3));
        assert!(!should_requeue(true, &Outcome::Interrupted, 3, 3), "the cap");
        assert!(!should_requeue(false, &Outcome::Interrupted, 0, 3), "scancel: no requeue");
        assert!(!should_requeue(true, &Outcome::Finished, 0, 3));
        assert!(!should_requeue(true, &Outcome::Failed("x".into()), 0, 3));
    }
}
