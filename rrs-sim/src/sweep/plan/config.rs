//! The tables of a plan that configure how its runs execute, not what they compute: the
//! executor, `[local]`, `[slurm]` with its `[[slurm.override]]` groups, and `[order]`. None of
//! them enters a run's id.
use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::runs::{Run, flag_name, value_is};

/// Where a sweep's runs are executed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Executor {
    /// Worker processes on this machine.
    #[default]
    Local,
    /// Slurm job arrays, submitted with `sbatch`.
    Slurm,
}

/// Settings of the local executor.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct LocalConfig {
    /// Worker processes (default: the number of CPUs).
    pub workers: Option<usize>,
}

/// Resources of each array task of the Slurm executor; a key left out takes its default.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct SlurmConfig {
    /// Wall-clock limit of one run, in a form `sbatch --time` takes (`"HH:MM:SS"`, `"D-HH"`).
    pub time: String,
    /// CPUs of one run.
    pub cpus_per_task: u32,
    /// Memory of every run (`sbatch --mem`: `"4G"`). Left out, each run's is computed from its
    /// task and replay size (`sweep::resources`).
    pub mem: Option<String>,
    /// The partition (default: the cluster's default partition).
    pub partition: Option<String>,
    /// At most this many array tasks at once (`--array=...%N`), per array.
    pub max_parallel: Option<u32>,
    /// More `#SBATCH` options, each as written after `#SBATCH ` (`"--account=rl"`).
    pub extra: Vec<String>,
    /// Seconds before the time limit at which Slurm warns the task (`--signal=B:USR1@N`), for
    /// `train` to finish its episode and write its checkpoint; then the task requeues itself.
    /// See the README's cluster section for sizing it from a measured checkpoint.
    pub signal_margin: u32,
    /// At most this many requeues of one array task after the early warning.
    pub max_requeues: u32,
    /// Shell lines run before the run starts (`"module load gcc"`), in the job script.
    pub prologue: Vec<String>,
    /// At most this many runs submitted by one `rrs-sim sweep` (the cluster's submit limit,
    /// when `sacctmgr` cannot tell it); the next call submits more.
    pub max_submit: Option<usize>,
    /// Time and memory of groups of runs (`[[slurm.override]]`), over the defaults above.
    #[serde(rename = "override")]
    pub overrides: Vec<Override>,
}

impl Default for SlurmConfig {
    fn default() -> Self {
        Self {
            time: "04:00:00".into(),
            cpus_per_task: 1,
            mem: None,
            partition: None,
            max_parallel: None,
            extra: Vec::new(),
            signal_margin: 300,
            max_requeues: 10,
            prologue: Vec::new(),
            max_submit: None,
            overrides: Vec::new(),
        }
    }
}

/// The resources of a group of runs: `[[slurm.override]]`.
///
/// ```toml
/// [[slurm.override]]
/// match = { task = ["humanoid", "humanoidstandup"], seed = 0 }
/// time = "12:00:00"
/// mem = "10G"
/// ```
///
/// A run belongs to the group when, for every key of `match` (a key of `[grid]` or `[fixed]`),
/// its value is the one given or one of the list. Where several overrides match a run, the
/// last one that sets a key wins.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Override {
    /// Flag to the value (or list of values) that the group's runs have.
    #[serde(default, rename = "match")]
    pub matches: BTreeMap<String, toml::Value>,
    /// The group's time limit (`sbatch --time`).
    pub time: Option<String>,
    /// The group's memory (`sbatch --mem`).
    pub mem: Option<String>,
}

impl Override {
    /// Whether `run` is in the group.
    pub fn matches(&self, run: &Run) -> bool {
        self.matches.iter().all(|(k, v)| {
            let key = flag_name(k);
            match v {
                toml::Value::Array(vs) => vs.iter().any(|v| value_is(&key, v, run)),
                v => value_is(&key, v, run),
            }
        })
    }
}

/// The order of a plan's runs (`[order]`): by default the grid's, the last axis fastest.
///
/// A long study that is stopped and resumed many times should run in rounds of one seed
/// (every task and arm for seed 0, then seed 1, ...), shuffled within a round: stopped at any
/// moment, it has complete rounds plus a part of one that favours no task or arm.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct OrderConfig {
    /// The axis whose values make the rounds (usually `seed`), in the order the plan lists
    /// them; within a round, the grid's order or the shuffle.
    pub rounds: Option<String>,
    /// Shuffles the runs of each round by a fixed permutation drawn from this seed (the same
    /// plan always gives the same order).
    pub shuffle_seed: Option<u64>,
}

/// Whether `mem` is a size that `sbatch --mem` takes: digits and an optional unit `K`, `M`,
/// `G` or `T` (megabytes without one).
pub fn is_slurm_size(mem: &str) -> bool {
    let digits = mem.strip_suffix(['K', 'M', 'G', 'T']).unwrap_or(mem);
    !digits.is_empty() && digits.chars().all(|c| c.is_ascii_digit())
}
