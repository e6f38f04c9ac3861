//! Sweep plans: a TOML file whose grid expands into runs, each with a stable id.
//!
//! ```toml
//! name = "first-study"          # the sweep's name (the Slurm job name)
//! executor = "local"            # or "slurm"; `--executor` overrides it
//! keep-checkpoints = false      # optional: keep a finished run's checkpoint
//!
//! [grid]                        # one run per combination; each key is a `train` flag
//! task = ["hopper", "halfcheetah"]
//! algo = ["td3"]
//! shaping = ["none", "rrs:auto", "rrs:1"]
//! seed = [0, 1, 2]
//!
//! [fixed]                       # the same for every run; also `train` flags
//! steps = 100000
//!
//! [order]                       # optional: the order runs are listed and started in
//! rounds = "seed"               # one round per value of this axis, in the axis's order
//! shuffle-seed = 7              # a fixed shuffle within each round
//!
//! [local]
//! workers = 2                   # worker processes (`--workers` overrides it)
//!
//! [slurm]                       # resources of each array task
//! time = "02:00:00"
//! cpus-per-task = 1
//! mem = "4G"                    # optional: by default each run's, from its task and replay
//! partition = "debug"           # optional
//! max-parallel = 8              # optional: at most this many array tasks at once
//! extra = ["--account=rl"]      # optional: more `#SBATCH` options, as written
//! signal-margin = 300           # optional: seconds of warning before the time limit
//! max-requeues = 10             # optional: requeues of a task after that warning
//! prologue = ["module load gcc"] # optional: shell lines before the run
//! max-submit = 500              # optional: at most this many runs per `rrs-sim sweep`
//!
//! [[slurm.override]]            # optional, repeatable: resources of a group of runs
//! match = { task = "humanoid" }  # grid or fixed keys: a value, or a list of values
//! time = "12:00:00"
//! mem = "10G"
//! ```
//!
//! Every key of `[grid]` and `[fixed]` becomes `--key value` on the `train` command line
//! (underscores in keys become hyphens), so any hyperparameter that `train` takes can be swept.
//! A `true` boolean becomes a bare `--key`, a `false` one is left out. Values are strings,
//! integers, floats or booleans.
//!
//! A run's id depends only on the flags that can change its results: the
//! [`OUTPUT_ONLY_FLAGS`] (`checkpoint-every`, `quiet`, `stop-after`, ...) are passed to `train`
//! but enter neither the id's slug nor its hash. So changing one of them and running the same
//! sweep again continues the same runs instead of starting them all again under new ids.
mod config;
mod order;
mod runs;

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context, Result, bail};
pub use config::{Executor, LocalConfig, OrderConfig, Override, SlurmConfig, is_slurm_size};
pub use runs::{Flag, MAX_RUNS, OUTPUT_ONLY_FLAGS, Run, is_output_only};
use runs::{flag_name, flag_value};
use serde::{Deserialize, Serialize};

/// A parsed plan file. See the [module docs](self) for the format.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    /// The sweep's name (letters, digits, `-`, `_`, `.`).
    pub name: String,
    /// The default executor.
    #[serde(default)]
    pub executor: Executor,
    /// The axes: flag name to its values; the runs are the cartesian product.
    pub grid: BTreeMap<String, Vec<toml::Value>>,
    /// Flags given to every run.
    #[serde(default)]
    pub fixed: BTreeMap<String, toml::Value>,
    /// The training command that the flags are appended to (default: this binary's `train`).
    /// For wrappers, or another build of `rrs-sim`.
    pub train: Option<Vec<String>>,
    /// The order of the runs.
    #[serde(default)]
    pub order: OrderConfig,
    /// Settings of the local executor.
    #[serde(default)]
    pub local: LocalConfig,
    /// Settings of the Slurm executor.
    #[serde(default)]
    pub slurm: SlurmConfig,
    /// Keep each run's checkpoint when it finishes (by default it is deleted: the replay
    /// buffer, up to gigabytes, is needed only to resume).
    #[serde(default, rename = "keep-checkpoints")]
    pub keep_checkpoints: bool,
}

impl Plan {
    /// Reads and checks a plan file.
    ///
    /// # Errors
    /// When the file cannot be read or is not a valid plan.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        Self::parse(&text).with_context(|| format!("{} is not a valid plan", path.display()))
    }

    /// Parses and checks a plan.
    ///
    /// # Errors
    /// When the text is not TOML, has unknown keys, an empty axis, a flag both in `[grid]` and
    /// in `[fixed]`, a value no flag can take, or a bad name.
    pub fn parse(text: &str) -> Result<Self> {
        let plan: Plan = toml::from_str(text)?;
        if plan.name.is_empty()
            || !plan.name.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
        {
            bail!("name {:?}: use letters, digits, '-', '_' and '.'", plan.name);
        }
        if plan.grid.is_empty() {
            bail!("[grid] has no axis");
        }
        for (k, values) in &plan.grid {
            if values.is_empty() {
                bail!("[grid] `{k}` has no value");
            }
            if plan.fixed.keys().any(|f| flag_name(f) == flag_name(k)) {
                bail!("`{k}` is both in [grid] and in [fixed]");
            }
        }
        if plan.local.workers == Some(0) {
            bail!("[local] workers must be at least 1");
        }
        if let Some(axis) = &plan.order.rounds
            && !plan.grid.keys().any(|k| flag_name(k) == flag_name(axis))
        {
            bail!("[order] rounds = {axis:?} is not an axis of [grid]");
        }
        let runs = plan.runs()?;
        plan.check_slurm(&runs)?;
        Ok(plan)
    }

    /// Checks `[slurm]`: sizes that `sbatch --mem` takes, and overrides that set something,
    /// match on keys of `[grid]` or `[fixed]` only, and match at least one of `runs`.
    fn check_slurm(&self, runs: &[Run]) -> Result<()> {
        let size = |what: &str, mem: &str| {
            if !is_slurm_size(mem) {
                bail!(
                    "{what} mem = {mem:?} is not a size that `sbatch --mem` takes: digits and \
                     an optional unit K, M, G or T (\"8G\", \"6912M\")"
                );
            }
            Ok(())
        };
        if let Some(mem) = &self.slurm.mem {
            size("[slurm]", mem)?;
        }
        let keys: Vec<&String> = self.grid.keys().chain(self.fixed.keys()).collect();
        for (i, o) in self.slurm.overrides.iter().enumerate() {
            let what = format!("[[slurm.override]] number {}", i + 1);
            if o.matches.is_empty() {
                bail!("{what} has no `match` (`match = {{ task = \"humanoid\" }}`)");
            }
            if o.time.is_none() && o.mem.is_none() {
                bail!("{what} sets neither `time` nor `mem`");
            }
            if let Some(mem) = &o.mem {
                size(&what, mem)?;
            }
            for (k, v) in &o.matches {
                if !keys.iter().any(|g| flag_name(g) == flag_name(k)) {
                    bail!(
                        "{what} matches on `{k}`, which is not a key of [grid] or [fixed] ({})",
                        keys.iter().map(|k| k.as_str()).collect::<Vec<_>>().join(", ")
                    );
                }
                let values = match v {
                    toml::Value::Array(vs) if vs.is_empty() => bail!("{what}: `{k}` is empty"),
                    toml::Value::Array(vs) => vs.clone(),
                    v => vec![v.clone()],
                };
                for v in &values {
                    flag_value(k, v).with_context(|| what.clone())?;
                }
            }
            if !runs.iter().any(|r| o.matches(r)) {
                let shown: Vec<String> =
                    o.matches.iter().map(|(k, v)| format!("{k} = {v}")).collect();
                bail!(
                    "{what} ({}) matches no run of the plan (values are compared as written in \
                     [grid] and [fixed])",
                    shown.join(", ")
                );
            }
        }
        Ok(())
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    pub(super) const PLAN: &str = r#"
name = "t"
[grid]
seed = [0, 1]
shaping = ["none", "rrs:auto"]
task = ["hopper"]
noise = [0.0, 0.01]
[fixed]
steps = 1000
eval_every = 500
deterministic = true
quiet = false
"#;

    #[test]
    fn rejects_bad_plans() {
        for (bad, why) in [
            ("name = \"t\"\n[grid]\n", "no axis"),
            ("name = \"t\"\n[grid]\nseed = []\n", "no value"),
            ("name = \"t\"\n[grid]\nseed = [0]\n[fixed]\nseed = 1\n", "both"),
            ("name = \"t\"\n[grid]\nseed = [0, 0]\n", "two runs have the id"),
            ("name = \"t\"\n[grid]\nseed = [0]\nquiet = [true, false]\n", "change no result"),
            ("name = \"a b\"\n[grid]\nseed = [0]\n", "name"),
            ("name = \"t\"\n[grid]\nseed = [[1]]\n", "cannot be a flag"),
            ("name = \"t\"\nsteps = 3\n[grid]\nseed = [0]\n", "unknown field"),
        ] {
            let err = format!("{:#}", Plan::parse(bad).unwrap_err());
            assert!(err.contains(why), "{bad:?}: {err}");
        }
    }

    /// Issue 19: overrides and sizes are checked when the plan is read, not on the cluster.
    #[test]
    fn rejects_bad_slurm_tables() {
        let with = |slurm: &str| format!("{PLAN}[slurm]\n{slurm}\n");
        let o = |body: &str| with(&format!("[[slurm.override]]\n{body}"));
        for (bad, why) in [
            (with("mem = \"8GB\""), "not a size that `sbatch --mem` takes"),
            (with("mem = \"\""), "not a size"),
            (o("match = { task = \"hopper\" }\nmem = \"1.5G\""), "number 1 mem = \"1.5G\""),
            (o("match = { task = \"hopper\" }\ncpus = 2"), "unknown field `cpus`"),
            (o("match = { task = \"hopper\" }"), "sets neither `time` nor `mem`"),
            (o("time = \"1:00:00\""), "has no `match`"),
            (o("match = { tsak = \"hopper\" }\ntime = \"1:00:00\""), "`tsak`, which is not a key"),
            (o("match = { task = \"Hopper\" }\ntime = \"1:00:00\""), "matches no run"),
            (o("match = { seed = [2, 3] }\ntime = \"1:00:00\""), "matches no run"),
            (o("match = { seed = [] }\ntime = \"1:00:00\""), "`seed` is empty"),
        ] {
            let err = format!("{:#}", Plan::parse(&bad).unwrap_err());
            assert!(err.contains(why), "{bad:?}: {err}");
        }
    }
}
