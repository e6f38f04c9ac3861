//! Submitting a Slurm sweep: which runs (not the finished, queued or running ones; at most the
//! plan's `max-submit` and the cluster's submit limits, [`super::cluster`]), in how many job
//! arrays (one per distinct time and memory, [`super::resources`], each of at most the cluster's
//! `MaxArraySize` tasks), with which binary (a copy in the sweep folder, named by its hash), and
//! where (never under /tmp, which compute nodes do not share).
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

use super::layout::{Manifest, write_atomic};
use super::plan::{Plan, Run};
use super::slurm::{Task, script, submit, write_script};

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
    let config = super::cluster::show_config();
    let mut limits: Vec<super::cluster::SubmitLimit> = plan
        .slurm
        .max_submit
        .map(|n| super::cluster::SubmitLimit { jobs: n, why: "the plan's max-submit".into() })
        .into_iter()
        .collect();
    limits.extend(super::cluster::submit_limits(&config));
    if let Some(limit) = limits.iter().min_by_key(|l| l.jobs)
        && todo.len() > limit.jobs
    {
        if limit.jobs == 0 {
            eprintln!(
                "rrs-sim sweep: submitting none of {} runs ({}); run `rrs-sim sweep` again when \
                 jobs have left the queue",
                todo.len(),
                limit.why
            );
            return Ok(());
        }
        eprintln!(
            "rrs-sim sweep: submitting {} of {} runs ({}); the next `rrs-sim sweep` submits more",
            limit.jobs,
            todo.len(),
            limit.why
        );
        todo.truncate(limit.jobs);
    }
    let mut cfg = plan.slurm.clone();
    cfg.extra.extend(opts.sbatch_args.iter().cloned());
    let exe = std::env::current_exe().context("cannot find the path of this executable")?;
    let (bin, hash) = stage_binary(&dir, &exe, !opts.dry_run)?;
    let by_id: std::collections::HashMap<&str, &Run> =
        manifest.runs.iter().map(|r| (r.id.as_str(), r)).collect();
    let runs: Vec<&Run> = todo.iter().filter_map(|id| by_id.get(id.as_str()).copied()).collect();
    let groups = super::resources::groups(plan, &runs);
    let size = super::cluster::max_array_size(&config).max(1);
    let arrays: Vec<(&super::resources::Group, &[String])> =
        groups.iter().flat_map(|g| g.ids.chunks(size).map(move |ids| (g, ids))).collect();
    for (k, (group, ids)) in arrays.iter().enumerate() {
        let name = if arrays.len() == 1 { plan.name.clone() } else { format!("{}-{k}", plan.name) };
        let res = &group.resources;
        let task =
            Task { exe: &bin, cfg: &cfg, resources: res, keep_checkpoint: plan.keep_checkpoints };
        let what = format!(
            "{} array tasks, --time={} --mem={} (memory: {})",
            ids.len(),
            res.time,
            res.mem,
            group.why.join("; ")
        );
        if opts.dry_run {
            println!(
                "# {name}.sbatch (dry run: not written; binary {} = hash {hash}): {what}",
                exe.display()
            );
            print!("{}", script(&name, &dir, ids, task));
            continue;
        }
        let path = write_script(&name, &dir, ids, task)?;
        if opts.no_submit {
            eprintln!("rrs-sim sweep: wrote {} (not submitted): {what}", path.display());
            continue;
        }
        let job = submit(&dir, &path, ids)?;
        eprintln!(
            "rrs-sim sweep: submitted job {job} ({what}; {}; binary {hash}); `rrs-sim sweep --status {}` tells how far it got",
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
    fn tmp_is_refused() {
        let err = check_shared(Path::new("/tmp/sweep")).unwrap_err().to_string();
        assert!(err.contains("/tmp/sweep") && err.contains("share"), "{err}");
        assert!(check_shared(Path::new("/shared/sweep")).is_ok());
    }
}
