//! `rrs-sim sweep --status DIR`: where each run stands, from its folder (files, lock, log) and,
//! for a Slurm sweep, from Slurm ([`super::queue`]): one line per run with its state, last
//! step, attempts, Slurm's word for its latest task and the last error line of its log, after
//! a line of rounds done and time left ([`super::progress`]).
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;

use super::layout::{self, Manifest, RUN_LOG, RunState, last_step, run_dir};
use super::queue::{self, QueueView, Source, Task};
use crate::train::lock::{self, LockState};

/// One run's line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunStatus {
    /// The run's id.
    pub id: String,
    /// `finished`, `running`, `queued`, `partial`, `failed`, `died` or `pending`.
    pub word: &'static str,
    /// The step of its last evaluation.
    pub step: Option<u64>,
    /// Attempts at it so far (the blocks of its log).
    pub attempts: usize,
    /// The hosts its attempts ran on, each once, in order (from `attempts.tsv`).
    pub hosts: Vec<String>,
    /// Their CPU models, each once, in order: more than one, and the run mixed CPU types.
    pub cpus: Vec<String>,
    /// Slurm's state of its latest task, when Slurm knows it.
    pub slurm: Option<String>,
    /// What went wrong, when something did.
    pub why: Option<String>,
}

/// The last line of `path` that says something went wrong (`error`, `panicked`, `fatal`,
/// `killed`, `No such file`, case-insensitive).
fn last_error_line(path: &Path) -> Option<String> {
    let text = std::fs::read_to_string(path).ok()?;
    text.lines()
        .rev()
        .find(|l| {
            let l = l.to_ascii_lowercase();
            ["error", "panicked", "fatal", "killed", "no such file"].iter().any(|w| l.contains(w))
        })
        .map(|l| l.trim().to_string())
}

/// The state of run `id` (folder `rd`), given Slurm's view of the sweep (if any).
fn of_run(dir: &Path, id: &str, task: Option<&Task>, queue: Option<&QueueView>) -> RunStatus {
    let rd = run_dir(dir, id);
    let files = RunState::of(&rd);
    let log = rd.join(RUN_LOG);
    let attempts = std::fs::read_to_string(&log)
        .map_or(0, |t| t.lines().filter(|l| l.starts_with("== rrs-sim sweep: attempt")).count());
    let slurm = queue.and_then(|q| q.states.get(id).cloned());
    let active = slurm.as_deref().is_some_and(queue::is_active);
    // With sacct, a task that Slurm does not list is unknown; with squeue, it has left the queue.
    let left_queue = task.is_some() && !active && queue.is_some();
    let task_log_error = task.and_then(|t| last_error_line(&t.log(dir)));
    let mut why = last_error_line(&log);
    let word = match (&files, lock::state(&rd)) {
        (RunState::Finished, _) => "finished",
        _ if active => {
            if slurm.as_deref().is_some_and(|s| s.starts_with("RUNNING")) {
                "running"
            } else {
                "queued"
            }
        }
        (RunState::Failed(w), _) => {
            why = Some(w.clone());
            "failed"
        }
        (_, LockState::Live(h)) if !left_queue || h.host == lock::host_name() => "running",
        (_, LockState::Live(h)) => {
            why = Some(format!("its task left the queue, but its lock names {}", h.describe()));
            "died"
        }
        (_, LockState::Stale(h, gone)) => {
            why = Some(format!(
                "stopped without a word: {} held it and {gone} (killed, or its node failed?)",
                h.describe()
            ));
            "died"
        }
        _ if slurm.as_deref().is_some_and(|s| !s.starts_with("COMPLETED")) => "failed",
        (RunState::Pending, _) if left_queue && task_log_error.is_some() => {
            why = task_log_error.clone().map(|e| format!("its Slurm task ended before train: {e}"));
            "failed"
        }
        (RunState::Partial(_), _) => "partial",
        _ => "pending",
    };
    if why.is_none() && word != "finished" {
        why = task_log_error;
    }
    let (mut hosts, mut cpus) = (Vec::new(), Vec::new());
    for a in layout::attempts(&rd) {
        if !hosts.contains(&a.host) {
            hosts.push(a.host);
        }
        if !cpus.contains(&a.cpu) {
            cpus.push(a.cpu);
        }
    }
    RunStatus { id: id.to_string(), word, step: last_step(&rd), attempts, hosts, cpus, slurm, why }
}

/// Every run of the sweep folder `dir`, in plan order, and Slurm's view (or why there is none).
///
/// # Errors
/// When `dir` has no manifest.
pub fn status(dir: &Path) -> Result<(Vec<RunStatus>, Result<Option<QueueView>>)> {
    let manifest = Manifest::load(dir)?;
    let queue = queue::query(dir);
    let tasks = queue::latest_tasks(dir);
    let view = queue.as_ref().ok().and_then(Option::as_ref);
    let runs = manifest.runs.iter().map(|r| of_run(dir, &r.id, tasks.get(&r.id), view)).collect();
    Ok((runs, queue))
}

/// The text of `--status`: what Slurm said (or why it could not), one line per run, the counts.
///
/// # Errors
/// When `dir` has no manifest.
pub fn status_text(dir: &Path) -> Result<String> {
    let (runs, queue) = status(dir)?;
    let mut s = String::new();
    if let Some(line) = super::progress::line(dir) {
        let _ = writeln!(s, "{line}");
    }
    match &queue {
        Ok(None) => {}
        Ok(Some(q)) => {
            if let (Source::Squeue, Some(note)) = (q.source, &q.note) {
                let _ = writeln!(
                    s,
                    "slurm: from squeue only ({note}): finished tasks are not listed, so \
                     TIMEOUT, OUT_OF_MEMORY and NODE_FAIL cannot be told apart"
                );
            }
        }
        Err(e) => {
            let _ = writeln!(s, "slurm: UNKNOWN, neither sacct nor squeue answered: {e:#}");
        }
    }
    let mut counts = BTreeMap::new();
    for r in &runs {
        *counts.entry(r.word).or_insert(0) += 1;
        let step = r.step.map_or(String::new(), |n| format!(" at step {n}"));
        let mut attempts =
            if r.attempts > 0 { format!(", {} attempt(s)", r.attempts) } else { String::new() };
        if !r.hosts.is_empty() {
            let _ = write!(attempts, " on {}", r.hosts.join(", "));
        }
        if r.cpus.len() > 1 {
            let _ = write!(attempts, " (mixed CPU types: {})", r.cpus.join("; "));
        }
        let slurm = r.slurm.as_ref().map_or(String::new(), |q| format!(" [slurm: {q}]"));
        let why = r.why.as_ref().map_or(String::new(), |w| format!(": {w}"));
        let _ = writeln!(s, "{:<9} {}{step}{attempts}{slurm}{why}", r.word, r.id);
    }
    let counts: Vec<String> = counts.iter().map(|(w, n)| format!("{n} {w}")).collect();
    let _ = writeln!(s, "{} runs: {}", runs.len(), counts.join(", "));
    Ok(s)
}
