//! Submitting a Slurm sweep: which runs (not the finished, queued or running ones; at most the
//! plan's `max-submit`), in how many job arrays (at most the cluster's `MaxArraySize` tasks
//! each), with which binary (a copy in the sweep folder, named by its hash), and where (never
//! under /tmp, which compute nodes do not share).
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};

use super::layout::{Manifest, write_atomic};
use super::plan::Plan;
use super::slurm::{Task, script, submit, write_script};

/// Slurm's default `MaxArraySize`: array indices 0 to 1000.
pub const DEFAULT_MAX_ARRAY_SIZE: usize = 1001;

/// How `rrs-sim sweep` submits.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// Write the scripts, submit nothing.
    pub no_submit: bool,
    /// Write nothing, submit nothing: print the scripts.
    pub dry_run: bool,
    /// More `#SBATCH` options from the command line (after the plan's `extra`).
    pub sbatch_args: Vec<String>,
}

/// `MaxArraySize` from the text of `scontrol show config`, if it is there.
pub fn parse_max_array_size(config: &str) -> Option<usize> {
    config.lines().find_map(|l| {
        let (key, value) = l.split_once('=')?;
        (key.trim() == "MaxArraySize").then(|| value.trim().parse().ok())?
    })
}

/// The cluster's `MaxArraySize` (`scontrol show config`), else Slurm's default, with a line.
fn max_array_size() -> usize {
    let o = Command::new("scontrol").args(["show", "config"]).output();
    match o.ok().filter(|o| o.status.success()) {
        Some(o) => parse_max_array_size(&String::from_utf8_lossy(&o.stdout))
            .unwrap_or(DEFAULT_MAX_ARRAY_SIZE),
        None => {
            eprintln!(
                "rrs-sim sweep: `scontrol show config` did not answer; arrays of at most \
                 {DEFAULT_MAX_ARRAY_SIZE} tasks (Slurm's default MaxArraySize)"
            );
            DEFAULT_MAX_ARRAY_SIZE
        }
    }
}

/// Set to `1` on a single-node cluster, whose `/tmp` its only node shares: the check below then
/// lets a sweep folder under `/tmp` pass (the repository's own Slurm tests run there).
pub const SHARED_TMP_ENV: &str = "RRS_SIM_SHARED_TMP";

/// Refuses a sweep folder that the compute nodes cannot see: one under /tmp (or `$TMPDIR`),
/// unless [`SHARED_TMP_ENV`] is `1`.
///
/// # Errors
/// Naming the folder.
pub fn check_shared(dir: &Path) -> Result<()> {
    if std::env::var(SHARED_TMP_ENV).is_ok_and(|v| v == "1") {
        return Ok(());
    }
    let tmp = std::env::temp_dir();
    for t in [Path::new("/tmp"), tmp.as_path()] {
        if dir.starts_with(t) {
            bail!(
                "{} is under {}, which is each node's own: a Slurm sweep's folder must be on a \
                 file system that the compute nodes share (choose another --out; on a single-node \
                 cluster set RRS_SIM_SHARED_TMP=1)",
                dir.display(),
                t.display()
            );
        }
    }
    Ok(())
}

/// The binary's copy in the sweep folder, `DIR/slurm/bin/rrs-sim-HASH` (its fingerprint, the
/// `binary_hash` that runs' summaries record), made when missing (a hard link where it can be,
/// so that a rebuild leaves the running sweep's binary alone), and its hash; recorded in
/// `DIR/slurm/binary.tsv`.
///
/// # Errors
/// When the binary cannot be read or copied.
fn stage_binary(dir: &Path, exe: &Path, write: bool) -> Result<(PathBuf, String)> {
    let hash = crate::train::provenance::current().binary_hash.clone();
    if hash == "unknown" {
        bail!("cannot read {}", exe.display());
    }
    let bin = dir.join("slurm").join("bin");
    let copy = bin.join(format!("rrs-sim-{hash}"));
    if write && !copy.exists() {
        std::fs::create_dir_all(&bin)
            .with_context(|| format!("cannot create {}", bin.display()))?;
        if std::fs::hard_link(exe, &copy).is_err() {
            let tmp = bin.join(format!(".rrs-sim-{hash}.{}.tmp", std::process::id()));
            std::fs::copy(exe, &tmp).with_context(|| format!("cannot copy {}", exe.display()))?;
            std::fs::rename(&tmp, &copy)
                .with_context(|| format!("cannot write {}", copy.display()))?;
        }
        let record = dir.join("slurm").join("binary.tsv");
        let mut lines = std::fs::read_to_string(&record).unwrap_or_default();
        lines.push_str(&format!("{hash}\t{}\t{}\n", copy.display(), exe.display()));
        write_atomic(&record, &lines)?;
    }
    Ok((copy, hash))
}

/// Submits the runs `todo` of the sweep folder `dir` (already prepared): see the module docs.
///
/// # Errors
/// When the folder is not shared, Slurm cannot be asked which runs are queued, the binary
/// cannot be staged, or `sbatch` refuses a script.
pub fn run(
    dir: &Path,
    plan: &Plan,
    manifest: &Manifest,
    todo: Vec<String>,
    opts: &Options,
) -> Result<()> {
    let dir = std::path::absolute(dir)?;
    check_shared(&dir)?;
    let live = super::live_runs(&dir, manifest).context(
        "cannot tell which runs are queued or running; nothing submitted, lest they run twice",
    )?;
    let mut todo: Vec<String> = todo.into_iter().filter(|id| !live.contains_key(id)).collect();
    for (id, why) in &live {
        eprintln!("rrs-sim sweep: {id} is {why}: not submitted again");
    }
    if todo.is_empty() {
        eprintln!("rrs-sim sweep: every unfinished run is queued or running; nothing to submit");
        return Ok(());
    }
    if let Some(cap) = plan.slurm.max_submit
        && todo.len() > cap
    {
        eprintln!(
            "rrs-sim sweep: submitting {cap} of {} runs (the plan's max-submit); the next \
             `rrs-sim sweep` submits more",
            todo.len()
        );
        todo.truncate(cap);
    }
    let mut cfg = plan.slurm.clone();
    cfg.extra.extend(opts.sbatch_args.iter().cloned());
    let exe = std::env::current_exe().context("cannot find the path of this executable")?;
    let (bin, hash) = stage_binary(&dir, &exe, !opts.dry_run)?;
    let task = Task { exe: &bin, cfg: &cfg, keep_checkpoint: plan.keep_checkpoints };
    let size = max_array_size().max(1);
    let chunks: Vec<&[String]> = todo.chunks(size).collect();
    for (k, ids) in chunks.iter().enumerate() {
        let name = if chunks.len() == 1 { plan.name.clone() } else { format!("{}-{k}", plan.name) };
        if opts.dry_run {
            println!(
                "# {name}.sbatch (dry run: not written; binary {} = hash {hash})",
                exe.display()
            );
            print!("{}", script(&name, &dir, ids, task));
            continue;
        }
        let path = write_script(&name, &dir, ids, task)?;
        if opts.no_submit {
            eprintln!("rrs-sim sweep: wrote {} (not submitted)", path.display());
            continue;
        }
        let job = submit(&dir, &path, ids)?;
        eprintln!(
            "rrs-sim sweep: submitted job {job} ({} array tasks, {}; binary {hash}); `rrs-sim sweep --status {}` tells how far it got",
            ids.len(),
            path.display(),
            dir.display()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn max_array_size_from_the_config() {
        let config = "Configuration data as of 2026-12-17T21:00:00\nMaxArraySize            = 3\nMaxJobCount = 10000\n";
        assert_eq!(parse_max_array_size(config), Some(3));
        assert_eq!(parse_max_array_size("MaxJobCount = 10\n"), None);
    }

    #[test]
    fn tmp_is_refused() {
        let err = check_shared(Path::new("/tmp/sweep")).unwrap_err().to_string();
        assert!(err.contains("/tmp/sweep") && err.contains("share"), "{err}");
        assert!(check_shared(Path::new("/shared/sweep")).is_ok());
    }
}
