//! Sweeps: a plan of runs ([`plan`]), run on this machine ([`local`]) or as a Slurm job array
//! ([`slurm`]), each run in its own folder ([`layout`]), started or resumed by [`exec`].
//!
//! The runs are `rrs-sim train` processes (this binary's path, unless the plan names another
//! command), so nothing here depends on the learner's insides: only on the files that `train`
//! leaves in its `--out` folder ([`layout::train_files`]).
pub mod cluster;
pub mod exec;
pub mod layout;
pub mod local;
pub mod plan;
pub mod progress;
pub mod queue;
pub mod resources;
pub mod slurm;
pub mod status;
pub mod submit;
pub mod task;

use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::{Context, Result, bail};

use crate::train::lock::LockState;
use exec::RunRecord;
use layout::{Manifest, RunState, run_dir};
use plan::{Executor, Plan, Run};

/// Arguments of `rrs-sim sweep`.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// The plan file (TOML; see `rrs-sim/README.md`, "Sweeps").
    #[arg(value_name = "PLAN", required_unless_present_any = ["status", "run_one"])]
    pub plan: Option<PathBuf>,
    /// The sweep folder: one folder per run under DIR/runs/. Re-running the same command skips
    /// finished runs and resumes unfinished ones.
    #[arg(long, value_name = "DIR", required_unless_present = "status")]
    pub out: Option<PathBuf>,
    /// Where the runs execute (default: the plan's `executor`, else local).
    #[arg(long, value_enum)]
    pub executor: Option<Executor>,
    /// Local executor: this many worker processes (default: the plan's, else the CPU count).
    #[arg(long)]
    pub workers: Option<usize>,
    /// Slurm executor: write the job script, but do not submit it.
    #[arg(long)]
    pub no_submit: bool,
    /// Check the plan and print what would be run (local) or the job scripts (Slurm); write
    /// and submit nothing.
    #[arg(long, conflicts_with = "no_submit")]
    pub dry_run: bool,
    /// Slurm executor: one more `#SBATCH` option (`--sbatch-arg=--account=rl`), after the
    /// plan's `extra`; may be repeated.
    #[arg(long, value_name = "OPTION", allow_hyphen_values = true)]
    pub sbatch_arg: Vec<String>,
    /// Print the state of every run in the sweep folder DIR (and, for Slurm sweeps, the queue's).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["plan", "out", "run_one"])]
    pub status: Option<PathBuf>,
    /// Run the run ID of the sweep folder --out, in the foreground (what a Slurm array task does).
    #[arg(long, value_name = "ID", conflicts_with = "plan", hide = true)]
    pub run_one: Option<String>,
    /// With --run-one: requeue the job after the time limit's early warning at most this often.
    #[arg(long, default_value_t = 0, requires = "run_one", hide = true)]
    pub max_requeues: u32,
    /// With --run-one: keep the run's checkpoint when it finishes.
    #[arg(long, requires = "run_one", hide = true)]
    pub keep_checkpoint: bool,
}

/// The lock of a sweep folder while a sweep prepares it (or submits its runs).
pub const SWEEP_LOCK: &str = "sweep.lock";

/// The training command of runs whose plan names none: this binary's `train`.
///
/// # Errors
/// When the path of this executable cannot be found.
pub fn default_train() -> Result<Vec<String>> {
    let exe = std::env::current_exe().context("cannot find the path of this executable")?;
    Ok(vec![exe.display().to_string(), "train".into()])
}

/// The runs of `plan` in a sweep folder whose manifest is `earlier` (if it has one).
///
/// A run whose result-changing flags ([`Run::result_key`]) equal those of a run of `earlier`
/// keeps that run's id, and so its folder: it is the same computation, whatever its
/// output-only flags. Those come from the plan, and reach `train` at the run's next fresh
/// start (a run that has started resumes with `train --resume`, which keeps the configuration
/// it started with). This is also how a folder made before ids left out the output-only flags
/// (such as `results/first-study/sweep`, whose plan sets `quiet`) keeps its runs: their ids
/// hash `quiet` too, and stay as they are. Runs of `earlier` that the plan no longer has drop
/// out of the manifest; their folders stay, and `report` ignores them.
///
/// # Errors
/// When the plan cannot be expanded, or two of its runs would get the same id.
pub fn runs_in_folder(plan: &Plan, earlier: Option<&Manifest>) -> Result<Vec<Run>> {
    let mut runs = plan.runs()?;
    if let Some(earlier) = earlier {
        let ids: HashMap<String, &str> =
            earlier.runs.iter().rev().map(|r| (r.result_key(), r.id.as_str())).collect();
        for run in &mut runs {
            if let Some(id) = ids.get(&run.result_key()) {
                run.id = (*id).to_string();
            }
        }
    }
    let mut seen = HashSet::new();
    for run in &runs {
        if !seen.insert(run.id.as_str()) {
            bail!("two runs of the plan would share the folder of run {}", run.id);
        }
    }
    Ok(runs)
}

/// Checks a run's flags as `train` would read them (unknown flags, values no flag takes such as
/// `shaping = "rrs:autoo"`, an invalid configuration), so that a bad plan stops here and not
/// on a compute node after the queue's wait. Only for the default training command (this
/// binary's `train`); a wrapper's flags are its own.
///
/// # Errors
/// Naming the run and what `train` says.
pub fn check_train_flags(run: &Run) -> Result<()> {
    if let Some(config) = train_config(run)? {
        config.validate().map_err(|e| anyhow::anyhow!("run {}: {e}", run.id))?;
    }
    Ok(())
}

/// The configuration that `train` would make of a run's flags (`None` for a run that only
/// resumes a folder).
///
/// # Errors
/// When `train` would refuse the flags (naming the run).
pub fn train_config(run: &Run) -> Result<Option<crate::train::config::TrainConfig>> {
    #[derive(clap::Parser)]
    #[command(name = "rrs-sim train", no_binary_name = true)]
    struct Probe {
        #[command(flatten)]
        args: crate::train::TrainArgs,
    }
    let mut argv = run.argv();
    if run.get("out").is_none() && run.get("resume").is_none() {
        argv.extend(["--out".to_string(), "unused".to_string()]);
    }
    let probe = <Probe as clap::Parser>::try_parse_from(&argv).map_err(|e| {
        anyhow::anyhow!("run {}: `train` would refuse its flags: {}", run.id, e.to_string().trim())
    })?;
    Ok(probe.args.config())
}

/// Makes the sweep folder for `plan`: the manifest, the plan's copy, and each run's folder and
/// record. Returns the manifest and the folder's lock ([`SWEEP_LOCK`]), held until dropped (a
/// Slurm sweep holds it until it has submitted). In a folder that has a manifest already, the
/// runs keep the ids that it gives them ([`runs_in_folder`]).
///
/// # Errors
/// When another sweep holds the folder's lock, the folder's manifest is of another plan whose
/// runs are queued or running ([`live_runs`]), a file cannot be written, the manifest cannot be
/// read, a run's folder holds another run, or (for this binary's `train`) a run's flags are
/// invalid ([`check_train_flags`]).
pub fn prepare(
    plan: &Plan,
    plan_text: &str,
    dir: &Path,
) -> Result<(Manifest, crate::train::lock::RunLock)> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    // One sweep at a time rewrites the folder's manifest and records (and submits).
    let lock = crate::train::lock::RunLock::acquire_file(dir, SWEEP_LOCK)
        .map_err(|e| anyhow::anyhow!("another `rrs-sim sweep` is preparing this folder: {e}"))?;
    let manifest = manifest_for(plan, dir)?;
    for run in &manifest.runs {
        RunRecord { train: manifest.train.clone(), run: run.clone() }
            .save(&run_dir(dir, &run.id))?;
    }
    layout::write_atomic(&dir.join("plan.toml"), plan_text)?;
    manifest.save(dir)?;
    Ok((manifest, lock))
}

/// The manifest that [`prepare`] would write for `plan` in `dir`, checked as it checks it;
/// writes nothing (`--dry-run`).
///
/// # Errors
/// As [`prepare`], but for writing.
pub fn manifest_for(plan: &Plan, dir: &Path) -> Result<Manifest> {
    let train = match &plan.train {
        Some(t) if !t.is_empty() => t.clone(),
        Some(_) => bail!("the plan's `train` command is empty"),
        None => default_train()?,
    };
    let earlier =
        if dir.join(layout::MANIFEST).exists() { Some(Manifest::load(dir)?) } else { None };
    let runs = runs_in_folder(plan, earlier.as_ref())?;
    if let Some(earlier) = &earlier {
        let keys = |runs: &[Run]| runs.iter().map(Run::result_key).collect::<HashSet<_>>();
        if keys(&earlier.runs) != keys(&runs) {
            let live = live_runs(dir, earlier)
                .with_context(|| format!("{} holds another plan's runs, and", dir.display()))?;
            if let Some((id, why)) = live.iter().next() {
                bail!(
                    "{} belongs to another plan (its copy: {}) whose runs are not done: {id} is \
                     {why}{}; two sweeps with different plans cannot share a folder: wait for \
                     them, or choose another --out",
                    dir.display(),
                    dir.join("plan.toml").display(),
                    if live.len() > 1 {
                        format!(", and {} more", live.len() - 1)
                    } else {
                        String::new()
                    }
                );
            }
        }
    }
    if plan.train.is_none() {
        for run in &runs {
            check_train_flags(run)?;
        }
    }
    if let Some(earlier) = &earlier {
        let now: HashSet<&str> = runs.iter().map(|r| r.id.as_str()).collect();
        let gone = earlier.runs.iter().filter(|r| !now.contains(r.id.as_str())).count();
        if gone > 0 {
            eprintln!(
                "rrs-sim sweep: {gone} run(s) of the earlier {} are not in this plan; their \
                 folders stay, and `rrs-sim report` ignores them",
                layout::MANIFEST
            );
        }
    }
    Ok(Manifest { name: plan.name.clone(), train, runs })
}

/// The runs of `manifest` that something is doing now, with what: queued or running in Slurm
/// (the latest task of the run, [`queue::query`]), or written by a live process (its lock).
///
/// # Errors
/// When runs were submitted from `dir` and Slurm cannot be asked about them.
pub fn live_runs(dir: &Path, manifest: &Manifest) -> Result<BTreeMap<String, String>> {
    let queue = queue::query(dir)?;
    let mut live = BTreeMap::new();
    for r in &manifest.runs {
        if let Some(state) = queue.as_ref().and_then(|q| q.states.get(&r.id))
            && queue::is_active(state)
        {
            live.insert(r.id.clone(), format!("in Slurm's queue ({state})"));
        } else if let LockState::Live(h) = crate::train::lock::state(&run_dir(dir, &r.id)) {
            live.insert(r.id.clone(), format!("being written by {}", h.describe()));
        }
    }
    Ok(live)
}

/// `rrs-sim sweep`.
///
/// # Errors
/// When the plan is invalid, a run failed or was interrupted, or Slurm refused the job.
pub fn main(args: &SweepArgs) -> Result<()> {
    if let Some(dir) = &args.status {
        print!("{}", status::status_text(dir)?);
        return Ok(());
    }
    let dir = args.out.as_deref().context("--out DIR is needed")?;
    if let Some(id) = &args.run_one {
        return task::run_one(dir, id, args.max_requeues, args.keep_checkpoint);
    }
    let plan_path = args.plan.as_deref().context("a PLAN file is needed")?;
    let plan = Plan::load(plan_path)?;
    let text = std::fs::read_to_string(plan_path)?;
    let executor = args.executor.unwrap_or(plan.executor);
    let (manifest, folder_lock) = if args.dry_run {
        (manifest_for(&plan, dir)?, None)
    } else {
        let (m, lock) = prepare(&plan, &text, dir)?;
        (m, Some(lock))
    };
    let todo: Vec<String> = manifest
        .runs
        .iter()
        .filter(|r| RunState::of(&run_dir(dir, &r.id)) != RunState::Finished)
        .map(|r| r.id.clone())
        .collect();
    let n = manifest.runs.len();
    eprintln!("rrs-sim sweep: {n} runs in {}, {} to do", dir.display(), todo.len());
    match executor {
        Executor::Local if args.dry_run => {
            for id in &todo {
                println!("{id}");
            }
            eprintln!("rrs-sim sweep: dry run: would run the {} run(s) above", todo.len());
            Ok(())
        }
        Executor::Local => {
            drop(folder_lock);
            let workers = args
                .workers
                .or(plan.local.workers)
                .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
            local_main(dir, &manifest, workers, plan.keep_checkpoints)
        }
        Executor::Slurm => {
            if todo.is_empty() {
                eprintln!("rrs-sim sweep: every run has finished; nothing to submit");
                return Ok(());
            }
            let opts = submit::Options {
                no_submit: args.no_submit,
                dry_run: args.dry_run,
                sbatch_args: args.sbatch_arg.clone(),
            };
            let done = submit::run(dir, &plan, &manifest, todo, &opts);
            drop(folder_lock);
            done
        }
    }
}

/// The local executor's sweep, its summary on stderr.
fn local_main(dir: &Path, manifest: &Manifest, workers: usize, keep: bool) -> Result<()> {
    let stop = Arc::new(AtomicUsize::new(0));
    let flag = stop.clone();
    ctrlc::set_handler(move || {
        flag.fetch_add(1, Ordering::SeqCst);
    })
    .context("cannot install the Ctrl-C handler")?;
    let s = local::run(dir, manifest, workers, &stop, local::Progress::auto(), keep)?;
    eprintln!(
        "rrs-sim sweep: {} finished now, {} before; {} failed, {} interrupted, {} not started",
        s.finished.len(),
        s.skipped,
        s.failed.len(),
        s.interrupted.len(),
        s.not_started
    );
    for (id, why) in &s.failed {
        eprintln!("rrs-sim sweep: FAILED {id}: {why}");
    }
    for (id, why) in &s.busy {
        eprintln!("rrs-sim sweep: BUSY {id}: {why}");
    }
    if !s.interrupted.is_empty() || s.not_started > 0 {
        bail!("stopped; run the same command again to resume");
    }
    if !s.failed.is_empty() {
        bail!("{} run(s) failed; run the same command again to retry them", s.failed.len());
    }
    if !s.busy.is_empty() {
        bail!(
            "{} run(s) are being written by other processes (left to them); run the same \
             command again after they end",
            s.busy.len()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const PLAN: &str = "name = \"t\"\n[grid]\nseed = [0, 1]\n[fixed]\nsteps = 10\nquiet = true\n";

    #[test]
    fn runs_keep_the_ids_of_the_folders_manifest() {
        let plan = Plan::parse(PLAN).unwrap();
        // A manifest whose ids came from elsewhere (an older id scheme): seed 0 with another
        // output-only flag, seed 1 with another result-changing one (so not the same run).
        let mut earlier = plan.runs().unwrap();
        earlier[0].id = "old-s0".into();
        earlier[0].args.retain(|f| f.flag != "quiet");
        earlier[1].id = "old-s1".into();
        earlier[1].args.iter_mut().find(|f| f.flag == "steps").unwrap().value = Some("20".into());
        let earlier = Manifest { name: "t".into(), train: vec!["x".into()], runs: earlier };
        let bigger = Plan::parse(&PLAN.replace("[0, 1]", "[0, 1, 2]")).unwrap();
        let fresh = bigger.runs().unwrap();
        let runs = runs_in_folder(&bigger, Some(&earlier)).unwrap();
        let ids: Vec<&str> = runs.iter().map(|r| r.id.as_str()).collect();
        assert_eq!(ids, ["old-s0", fresh[1].id.as_str(), fresh[2].id.as_str()]);
        // The flags are the plan's, output-only ones included.
        assert_eq!(runs[0].args, fresh[0].args);
        assert_eq!(runs_in_folder(&bigger, None).unwrap(), fresh);
    }
}
