//! What Slurm says of a sweep's submitted array tasks: `sacct` where the cluster keeps
//! accounting (it knows finished tasks too: TIMEOUT, OUT_OF_MEMORY, NODE_FAIL, ...), else
//! `squeue` (queued and running tasks only), and an error, never an empty queue, when neither
//! answers.
//!
//! `DIR/slurm/jobs.tsv` lists every submitted task (job id, array index, run id), one a line,
//! appended at each submission; a run's task is its latest line.
use std::collections::HashMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};

/// The file of submitted tasks, in a sweep folder.
pub fn jobs_file(dir: &Path) -> PathBuf {
    dir.join("slurm").join("jobs.tsv")
}

/// One submitted array task.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Task {
    /// The array's job id.
    pub job: String,
    /// The task's index in it.
    pub index: usize,
}

impl Task {
    /// `JOB_INDEX`, as squeue and sacct name the task.
    pub fn name(&self) -> String {
        format!("{}_{}", self.job, self.index)
    }

    /// Its Slurm log (the script's `--output`).
    pub fn log(&self, dir: &Path) -> PathBuf {
        dir.join("slurm").join("logs").join(format!("{}.out", self.name()))
    }
}

/// Appends the tasks of job `job` (the `i`-th runs `ids[i]`) to `jobs.tsv`, in one write
/// (`O_APPEND`), so that two submissions never lose each other's lines.
///
/// # Errors
/// When the file cannot be written.
pub fn record(dir: &Path, job: &str, ids: &[String]) -> Result<()> {
    let mut lines = String::new();
    for (i, id) in ids.iter().enumerate() {
        let _ = writeln!(lines, "{job}\t{i}\t{id}");
    }
    let path = jobs_file(dir);
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .with_context(|| format!("cannot open {}", path.display()))?;
    f.write_all(lines.as_bytes()).with_context(|| format!("cannot write {}", path.display()))
}

/// The latest task of each run that has one, by run id.
pub fn latest_tasks(dir: &Path) -> HashMap<String, Task> {
    let text = std::fs::read_to_string(jobs_file(dir)).unwrap_or_default();
    let mut tasks = HashMap::new();
    for line in text.lines() {
        let mut f = line.split('\t');
        if let (Some(job), Some(Ok(index)), Some(id)) =
            (f.next(), f.next().map(str::parse), f.next())
        {
            tasks.insert(id.to_string(), Task { job: job.to_string(), index });
        }
    }
    tasks
}

/// Where the states came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// Accounting: every task, finished ones included.
    Sacct,
    /// The queue: only tasks still queued or running.
    Squeue,
}

/// What Slurm says of a sweep's tasks.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct QueueView {
    /// Which command answered.
    pub source: Source,
    /// Why `sacct` did not answer, when squeue did.
    pub note: Option<String>,
    /// The state of each run's latest task (`PENDING`, `RUNNING`, `TIMEOUT`, ...; with
    /// `sacct`, its exit code after a space), by run id. With squeue, a task that left the
    /// queue has none.
    pub states: HashMap<String, String>,
}

/// Whether a Slurm state is of a task that is queued or running (it will still do something).
pub fn is_active(state: &str) -> bool {
    let word = state.split_whitespace().next().unwrap_or("");
    matches!(
        word,
        "PENDING"
            | "RUNNING"
            | "REQUEUED"
            | "REQUEUE_HOLD"
            | "REQUEUE_FED"
            | "CONFIGURING"
            | "COMPLETING"
            | "SUSPENDED"
            | "RESIZING"
            | "SIGNALING"
            | "STAGE_OUT"
            | "STOPPED"
            | "RESV_DEL_HOLD"
    )
}

/// The task names of a JobID field: `12_3`, or a pending range `12_[0-2,5%4]`.
fn expand(field: &str) -> Vec<String> {
    let Some((job, rest)) = field.split_once('_') else { return vec![field.to_string()] };
    let Some(inner) = rest.strip_prefix('[').and_then(|r| r.strip_suffix(']')) else {
        return vec![field.to_string()];
    };
    let inner = inner.split('%').next().unwrap_or("");
    let mut out = Vec::new();
    for part in inner.split(',') {
        let (a, b) = part.split_once('-').unwrap_or((part, part));
        if let (Ok(a), Ok(b)) = (a.parse::<usize>(), b.parse::<usize>()) {
            out.extend((a..=b).map(|i| format!("{job}_{i}")));
        }
    }
    out
}

/// Reads `JOBID|STATE[|EXIT]` lines into states by task name (the first word of the state:
/// `CANCELLED by 0` is `CANCELLED`), with the exit code after a space when there is one.
pub fn parse_states(text: &str) -> HashMap<String, String> {
    let mut states = HashMap::new();
    for line in text.lines() {
        let mut f = line.trim().split('|');
        let (Some(id), Some(state)) = (f.next(), f.next()) else { continue };
        let word = state.split_whitespace().next().unwrap_or("");
        if word.is_empty() {
            continue;
        }
        let value = match f.next().filter(|e| !e.is_empty()) {
            Some(exit) => format!("{word} {exit}"),
            None => word.to_string(),
        };
        for task in expand(id) {
            states.insert(task, value.clone());
        }
    }
    states
}

fn run(program: &str, args: &[String]) -> Result<std::process::Output, String> {
    Command::new(program).args(args).output().map_err(|e| format!("cannot run `{program}`: {e}"))
}

fn failure(program: &str, o: &std::process::Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr);
    let line = err.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("").trim();
    format!("`{program}` {}: {line}", o.status)
}

/// Asks Slurm about the latest task of every run of the sweep folder `dir`; `None` when
/// nothing was submitted from it.
///
/// # Errors
/// When neither `sacct` nor `squeue` answers: the text says what each said.
pub fn query(dir: &Path) -> Result<Option<QueueView>> {
    let tasks = latest_tasks(dir);
    if tasks.is_empty() {
        return Ok(None);
    }
    let mut jobs: Vec<&str> = tasks.values().map(|t| t.job.as_str()).collect();
    jobs.sort_unstable();
    jobs.dedup();
    let jobs = jobs.join(",");
    let by_run = |states: HashMap<String, String>| {
        tasks
            .iter()
            .filter_map(|(id, t)| states.get(&t.name()).map(|s| (id.clone(), s.clone())))
            .collect::<HashMap<_, _>>()
    };
    let sacct_args: Vec<String> =
        ["-n", "-P", "-X", "-o", "JobID,State,ExitCode", "-j", &jobs].map(String::from).to_vec();
    let note = match run("sacct", &sacct_args) {
        Ok(o) if o.status.success() => {
            let states = parse_states(&String::from_utf8_lossy(&o.stdout));
            return Ok(Some(QueueView {
                source: Source::Sacct,
                note: None,
                states: by_run(states),
            }));
        }
        Ok(o) => failure("sacct", &o),
        Err(e) => e,
    };
    let squeue_args: Vec<String> =
        ["-h", "-r", "-o", "%i|%T", "-j", &jobs].map(String::from).to_vec();
    let o = run("squeue", &squeue_args).map_err(|e| anyhow::anyhow!("{note}; {e}"))?;
    let out = String::from_utf8_lossy(&o.stdout);
    if !o.status.success() {
        // squeue refuses job ids that it no longer knows: then none of them is queued.
        let err = String::from_utf8_lossy(&o.stderr);
        if !err.contains("Invalid job id") {
            bail!("{note}; {}", failure("squeue", &o));
        }
    }
    Ok(Some(QueueView {
        source: Source::Squeue,
        note: Some(note),
        states: by_run(parse_states(&out)),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn states_of_tasks_ranges_and_exit_codes() {
        let s = parse_states(
            "12_0|COMPLETED|0:0\n12_1|TIMEOUT|0:0\n12_2|CANCELLED by 0|0:15\n12_[3-4,6%2]|PENDING|0:0\n13_0|OUT_OF_MEMORY|0:125\n",
        );
        assert_eq!(s["12_0"], "COMPLETED 0:0");
        assert_eq!(s["12_1"], "TIMEOUT 0:0");
        assert_eq!(s["12_2"], "CANCELLED 0:15");
        for t in ["12_3", "12_4", "12_6"] {
            assert_eq!(s[t], "PENDING 0:0");
        }
        assert!(!s.contains_key("12_5"));
        assert_eq!(s["13_0"], "OUT_OF_MEMORY 0:125");
        let q = parse_states("12_0|RUNNING\n");
        assert_eq!(q["12_0"], "RUNNING");
        assert!(is_active("PENDING 0:0") && is_active("RUNNING") && is_active("REQUEUED"));
        assert!(!is_active("TIMEOUT 0:0") && !is_active("NODE_FAIL") && !is_active("COMPLETED"));
    }
}
