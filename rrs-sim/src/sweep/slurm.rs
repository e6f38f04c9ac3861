//! The Slurm executor: `sbatch` job arrays (one per distinct time and memory, [`super::resources`]),
//! one array task per unfinished run.
//!
//! The script lists the runs' ids; array task `i` runs `rrs-sim sweep --run-one ID --out DIR` for
//! the `i`-th, which starts or resumes that run exactly as a local worker would. So this binary
//! and the sweep folder must be on a file system that the compute nodes share. `squeue` tells
//! what is queued or running ([`super::queue`]); the run folders tell what finished
//! ([`super::status`]).
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};

use super::layout::write_atomic;
use super::plan::SlurmConfig;
use super::resources::Resources;

/// `'text'` for bash, with any `'` inside escaped.
fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// How the array tasks run: the binary, the Slurm settings, the tasks' time and memory, and
/// whether a finished run keeps its checkpoint.
#[derive(Debug, Clone, Copy)]
pub struct Task<'a> {
    /// The `rrs-sim` binary that the tasks run.
    pub exe: &'a Path,
    /// Options (the time and memory of `resources` replace the plan's).
    pub cfg: &'a SlurmConfig,
    /// The time limit and memory of every task of the array.
    pub resources: &'a Resources,
    /// Keep a finished run's checkpoint.
    pub keep_checkpoint: bool,
}

/// The job-array script that runs `ids` of the sweep folder `dir` as `task` says.
pub fn script(name: &str, dir: &Path, ids: &[String], task: Task<'_>) -> String {
    let Task { exe, cfg, resources, keep_checkpoint } = task;
    let logs = dir.join("slurm").join("logs");
    let mut s = String::from("#!/bin/bash\n");
    let mut opt = |line: String| {
        let _ = writeln!(s, "#SBATCH {line}");
    };
    opt(format!("--job-name={name}"));
    let limit = cfg.max_parallel.map_or(String::new(), |n| format!("%{n}"));
    opt(format!("--array=0-{}{limit}", ids.len().saturating_sub(1)));
    opt(format!("--output={}", logs.join("%A_%a.out").display()));
    opt(format!("--time={}", resources.time));
    opt("--ntasks=1".into());
    opt(format!("--cpus-per-task={}", cfg.cpus_per_task));
    opt(format!("--mem={}", resources.mem));
    if let Some(p) = &cfg.partition {
        opt(format!("--partition={p}"));
    }
    // The early warning goes to this script's process (B:), which `exec` makes the task's
    // `rrs-sim sweep --run-one`: it stops train cleanly and requeues the job (`--requeue`; the
    // log is appended to across attempts).
    opt(format!("--signal=B:USR1@{}", cfg.signal_margin));
    opt("--requeue".into());
    opt("--open-mode=append".into());
    for extra in &cfg.extra {
        opt(extra.clone());
    }
    s.push_str("# Written by `rrs-sim sweep`: one array task per run that had not finished.\n");
    s.push_str("set -euo pipefail\n");
    for line in &cfg.prologue {
        let _ = writeln!(s, "{line}");
    }
    s.push_str("IDS=(\n");
    for id in ids {
        let _ = writeln!(s, "  {}", quote(id));
    }
    s.push_str(")\n");
    let _ = writeln!(
        s,
        "exec {} sweep --run-one \"${{IDS[$SLURM_ARRAY_TASK_ID]}}\" --out {} --max-requeues {}{}",
        quote(&exe.display().to_string()),
        quote(&dir.display().to_string()),
        cfg.max_requeues,
        if keep_checkpoint { " --keep-checkpoint" } else { "" }
    );
    s
}

/// Writes the script to `DIR/slurm/NAME.sbatch` (and makes `DIR/slurm/logs/`).
///
/// # Errors
/// When the files cannot be written, or there is no run.
pub fn write_script(name: &str, dir: &Path, ids: &[String], task: Task<'_>) -> Result<PathBuf> {
    if ids.is_empty() {
        bail!("no run to submit");
    }
    let slurm = dir.join("slurm");
    std::fs::create_dir_all(slurm.join("logs"))
        .with_context(|| format!("cannot create {}", slurm.display()))?;
    let path = slurm.join(format!("{name}.sbatch"));
    write_atomic(&path, &script(name, dir, ids, task))?;
    Ok(path)
}

/// Submits the script with `sbatch --parsable`, records the job id and its runs in
/// `DIR/slurm/jobs.tsv` (job id, array index, run id) and returns the job id.
///
/// # Errors
/// When `sbatch` is missing or refuses the script.
pub fn submit(dir: &Path, script: &Path, ids: &[String]) -> Result<String> {
    let out = Command::new("sbatch").arg("--parsable").arg(script).output().with_context(
        || "cannot run `sbatch` (is Slurm installed? Debian: apt-get install slurm-client)",
    )?;
    if !out.status.success() {
        bail!(
            "sbatch {}: {}: {}",
            script.display(),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    // `--parsable` prints "jobid" or "jobid;cluster".
    let text = String::from_utf8_lossy(&out.stdout);
    let job = text.trim().split(';').next().unwrap_or("").to_string();
    if job.is_empty() || !job.chars().all(|c| c.is_ascii_digit()) {
        bail!("sbatch printed {text:?}, not a job id");
    }
    super::queue::record(dir, &job, ids)?;
    Ok(job)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn script_has_the_resources_and_one_task_per_run() {
        let cfg = SlurmConfig {
            time: "04:00:00".into(),
            cpus_per_task: 2,
            mem: Some("4G".into()),
            partition: Some("gpu".into()),
            max_parallel: Some(4),
            extra: vec!["--account=rl".into()],
            signal_margin: 420,
            max_requeues: 2,
            prologue: vec!["module load gcc".into()],
            max_submit: None,
            overrides: Vec::new(),
        };
        let resources = Resources { time: "01:30:00".into(), mem: "3G".into() };
        let ids = vec!["a-1".to_string(), "b'2".to_string(), "c".to_string()];
        let task = Task {
            exe: Path::new("/bin/rrs sim"),
            cfg: &cfg,
            resources: &resources,
            keep_checkpoint: false,
        };
        let s = script("study", Path::new("/sw/out"), &ids, task);
        for line in [
            "#SBATCH --job-name=study",
            "#SBATCH --array=0-2%4",
            "#SBATCH --output=/sw/out/slurm/logs/%A_%a.out",
            "#SBATCH --time=01:30:00",
            "#SBATCH --cpus-per-task=2",
            "#SBATCH --mem=3G",
            "#SBATCH --partition=gpu",
            "#SBATCH --account=rl",
            "#SBATCH --signal=B:USR1@420",
            "#SBATCH --requeue",
            "#SBATCH --open-mode=append",
            "module load gcc",
            "  'b'\\''2'",
            "exec '/bin/rrs sim' sweep --run-one \"${IDS[$SLURM_ARRAY_TASK_ID]}\" --out '/sw/out' --max-requeues 2",
        ] {
            assert!(s.lines().any(|l| l == line), "missing {line:?} in\n{s}");
        }
        // Every #SBATCH line comes before the first command, as sbatch requires.
        let first_cmd = s.lines().position(|l| l.starts_with("set ")).unwrap();
        assert!(s.lines().skip(first_cmd).all(|l| !l.starts_with("#SBATCH")));
        let keep =
            script("study", Path::new("/sw/out"), &ids, Task { keep_checkpoint: true, ..task });
        assert!(keep.lines().last().unwrap().ends_with("--max-requeues 2 --keep-checkpoint"));
    }
}
