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
//! mem = "4G"
//! partition = "debug"           # optional
//! max-parallel = 8              # optional: at most this many array tasks at once
//! extra = ["--account=rl"]      # optional: more `#SBATCH` options, as written
//! signal-margin = 300           # optional: seconds of warning before the time limit
//! max-requeues = 10             # optional: requeues of a task after that warning
//! prologue = ["module load gcc"] # optional: shell lines before the run
//! max-submit = 500              # optional: at most this many runs per `rrs-sim sweep`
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
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};

/// Where a sweep's runs are executed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Executor {
    /// Worker processes on this machine.
    #[default]
    Local,
    /// One Slurm job array, submitted with `sbatch`.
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
    /// Memory of one run (`sbatch --mem`: `"4G"`).
    pub mem: String,
    /// The partition (default: the cluster's default partition).
    pub partition: Option<String>,
    /// At most this many array tasks at once (`--array=...%N`).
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
    /// At most this many runs submitted by one `rrs-sim sweep` (the cluster's submit limit);
    /// the next call submits more.
    pub max_submit: Option<usize>,
}

impl Default for SlurmConfig {
    fn default() -> Self {
        Self {
            time: "04:00:00".into(),
            cpus_per_task: 1,
            mem: "4G".into(),
            partition: None,
            max_parallel: None,
            extra: Vec::new(),
            signal_margin: 300,
            max_requeues: 10,
            prologue: Vec::new(),
            max_submit: None,
        }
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

/// One flag of a run's `train` command.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Deserialize, Serialize)]
pub struct Flag {
    /// The flag, without `--`.
    pub flag: String,
    /// Its value; `None` for a bare flag.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<String>,
}

/// Flags of `train` that change where and how a run reports or stops, never its results. They
/// are left out of run ids ([`Run::result_key`]) and do not separate runs into settings in the
/// report. The one list of them (a test checks that each is a flag of `train`).
pub const OUTPUT_ONLY_FLAGS: [&str; 5] =
    ["out", "resume", "checkpoint-every", "quiet", "stop-after"];

/// Whether `flag` (without `--`) is one of the [`OUTPUT_ONLY_FLAGS`].
pub fn is_output_only(flag: &str) -> bool {
    OUTPUT_ONLY_FLAGS.contains(&flag)
}

/// One run of a sweep: its id and the flags of its `train` command.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize, Serialize)]
pub struct Run {
    /// The stable id: a readable slug of the grid values and 8 hex digits of a hash of the flags
    /// that can change results (not the [`OUTPUT_ONLY_FLAGS`]). A sweep folder made before ids
    /// left those flags out keeps its ids: see `sweep::prepare`.
    pub id: String,
    /// The flags, sorted.
    pub args: Vec<Flag>,
}

impl Run {
    /// The value of flag `key` (`Some("")` for a bare flag), if the run has it.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.args.iter().find(|f| f.flag == key).map(|f| f.value.as_deref().unwrap_or(""))
    }

    /// The flags that can change the run's results, one `flag=value` line each (`flag=<flag>`
    /// for a bare flag), sorted: every flag but the [`OUTPUT_ONLY_FLAGS`]. Two runs with the same
    /// key compute the same thing; the id's hash is taken of it.
    pub fn result_key(&self) -> String {
        let mut flags: Vec<&Flag> = self.args.iter().filter(|f| !is_output_only(&f.flag)).collect();
        flags.sort();
        let mut key = String::new();
        for f in flags {
            let _ = writeln!(key, "{}={}", f.flag, f.value.as_deref().unwrap_or("<flag>"));
        }
        key
    }

    /// The flags as command-line arguments: `--key value` (or a bare `--key`).
    pub fn argv(&self) -> Vec<String> {
        let mut out = Vec::with_capacity(2 * self.args.len());
        for f in &self.args {
            out.push(format!("--{}", f.flag));
            if let Some(v) = &f.value {
                out.push(v.clone());
            }
        }
        out
    }
}

/// The axes that come first in a run id, in this order; `seed` comes last, the others between,
/// sorted.
const LEADING_AXES: [&str; 3] = ["task", "algo", "shaping"];

fn flag_name(key: &str) -> String {
    key.replace('_', "-")
}

/// A TOML value as a flag value: `None` for a bare flag, `Err` for what no flag can take.
fn flag_value(key: &str, v: &toml::Value) -> Result<Option<Option<String>>> {
    Ok(Some(Some(match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Integer(i) => i.to_string(),
        // `{:?}` keeps a decimal point (1.0, not 1) and round-trips.
        toml::Value::Float(f) => format!("{f:?}"),
        toml::Value::Boolean(true) => return Ok(Some(None)),
        toml::Value::Boolean(false) => return Ok(None),
        other => bail!("`{key}`: {} values cannot be a flag", other.type_str()),
    })))
}

/// FNV-1a, 64 bits: a hash that stays the same across Rust versions and platforms, unlike
/// `std`'s `DefaultHasher`.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// Lowercase letters, digits and `.`; anything else becomes `-`.
fn slug_part(s: &str) -> String {
    let s: String = s
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || c == '.' { c.to_ascii_lowercase() } else { '-' })
        .collect();
    s.trim_matches('-').to_string()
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
        plan.runs()?;
        Ok(plan)
    }

    /// The grid's axes in run-id order: `task`, `algo`, `shaping`, the others sorted, `seed`.
    fn axes(&self) -> Vec<(&String, &Vec<toml::Value>)> {
        let rank = |k: &str| match LEADING_AXES.iter().position(|a| *a == k) {
            Some(i) => (0, i),
            None if k == "seed" => (2, 0),
            None => (1, 0),
        };
        let mut axes: Vec<_> = self.grid.iter().collect();
        axes.sort_by(|a, b| rank(&flag_name(a.0)).cmp(&rank(&flag_name(b.0))).then(a.0.cmp(b.0)));
        axes
    }

    /// Expands the grid into its runs, the first axis outermost.
    ///
    /// # Errors
    /// When a value cannot be a flag, or two runs get the same id.
    pub fn runs(&self) -> Result<Vec<Run>> {
        let axes = self.axes();
        let mut fixed = Vec::new();
        for (k, v) in &self.fixed {
            if let Some(v) = flag_value(k, v)? {
                fixed.push(Flag { flag: flag_name(k), value: v });
            }
        }
        let total: usize = axes.iter().map(|(_, v)| v.len()).product();
        let mut runs = Vec::with_capacity(total);
        let mut seen = std::collections::HashSet::new();
        for n in 0..total {
            // Mixed-radix digits of n, the last axis fastest.
            let mut rest = n;
            let mut picks = vec![0; axes.len()];
            for (i, (_, values)) in axes.iter().enumerate().rev() {
                picks[i] = rest % values.len();
                rest /= values.len();
            }
            let mut args = fixed.clone();
            let mut slug = Vec::new();
            for ((k, values), &p) in axes.iter().zip(&picks) {
                let key = flag_name(k);
                let v = flag_value(k, &values[p])?;
                // Output-only axes stay out of the slug, as out of the hash.
                if !is_output_only(&key) {
                    let shown = match &v {
                        Some(Some(s)) => s.as_str(),
                        Some(None) => "on",
                        None => "off",
                    };
                    slug.push(match key.as_str() {
                        "task" | "algo" | "shaping" => slug_part(shown),
                        "seed" => format!("s{}", slug_part(shown)),
                        _ => format!("{}{}", slug_part(&key), slug_part(shown)),
                    });
                }
                if let Some(value) = v {
                    args.push(Flag { flag: key, value });
                }
            }
            args.sort();
            let mut run = Run { id: String::new(), args };
            let hash = fnv1a64(run.result_key().as_bytes()) & 0xffff_ffff;
            let slug = if slug.is_empty() { "run".to_string() } else { slug.join("-") };
            run.id = format!("{slug}-{hash:08x}");
            if !seen.insert(run.id.clone()) {
                bail!(
                    "two runs have the id {}: is a value repeated in [grid], or is an axis one of \
                     the flags that change no result ({})?",
                    run.id,
                    OUTPUT_ONLY_FLAGS.join(", ")
                );
            }
            runs.push(run);
        }
        self.order(&mut runs);
        Ok(runs)
    }

    /// Puts the runs in `[order]`'s order: grouped into rounds by the round axis's value (in
    /// the axis's order), each round shuffled when a seed is given.
    fn order(&self, runs: &mut [Run]) {
        let Some(axis) = &self.order.rounds else {
            return;
        };
        let key = flag_name(axis);
        let values = self.grid.iter().find(|(k, _)| flag_name(k) == key).map(|(_, v)| v);
        let rank = |run: &Run| -> usize {
            let shown = run.get(&key);
            values
                .and_then(|vs| {
                    vs.iter().position(|v| match flag_value(&key, v) {
                        Ok(Some(Some(s))) => Some(s.as_str()) == shown,
                        Ok(Some(None)) => shown == Some(""),
                        _ => shown.is_none(),
                    })
                })
                .unwrap_or(usize::MAX)
        };
        // Stable: within a round the grid's order, before any shuffle.
        runs.sort_by_key(|r| rank(r));
        let Some(seed) = self.order.shuffle_seed else {
            return;
        };
        let mut start = 0;
        while start < runs.len() {
            let round = rank(&runs[start]);
            let end = start + runs[start..].iter().take_while(|r| rank(r) == round).count();
            shuffle(
                &mut runs[start..end],
                seed ^ (round as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15),
            );
            start = end;
        }
    }
}

/// Fisher-Yates with SplitMix64 draws: a permutation that depends only on `seed` and the
/// length (and the same on every platform and Rust version).
fn shuffle<T>(items: &mut [T], seed: u64) {
    let mut state = seed;
    let mut next = || {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    };
    for i in (1..items.len()).rev() {
        // Multiply-shift: unbiased enough for lengths far below 2^32.
        let j = ((u128::from(next()) * (i as u128 + 1)) >> 64) as usize;
        items.swap(i, j);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PLAN: &str = r#"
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
    fn expands_the_product_with_stable_readable_ids() {
        let plan = Plan::parse(PLAN).unwrap();
        let runs = plan.runs().unwrap();
        assert_eq!(runs.len(), 8);
        let ids: std::collections::HashSet<_> = runs.iter().map(|r| r.id.clone()).collect();
        assert_eq!(ids.len(), 8);
        // task, shaping, other axes, seed last; the seed is the fastest axis.
        assert!(runs[0].id.starts_with("hopper-none-noise0.0-s0-"), "{}", runs[0].id);
        assert!(runs[1].id.starts_with("hopper-none-noise0.0-s1-"), "{}", runs[1].id);
        assert!(runs[7].id.starts_with("hopper-rrs-auto-noise0.01-s1-"), "{}", runs[7].id);
        assert_eq!(runs[0].get("eval-every"), Some("500"));
        assert_eq!(runs[0].get("deterministic"), Some(""));
        assert_eq!(runs[0].get("quiet"), None);
        assert_eq!(runs[3].get("noise"), Some("0.01"));
        let argv = runs[0].argv();
        assert!(argv.windows(2).any(|w| w == ["--steps", "1000"]));
        assert!(argv.contains(&"--deterministic".to_string()));
        // The same plan, written in another order, gives the same ids.
        let reordered = "name = \"t\"\n[fixed]\nquiet = false\ndeterministic = true\n\
            eval_every = 500\nsteps = 1000\n[grid]\nnoise = [0.0, 0.01]\ntask = [\"hopper\"]\n\
            shaping = [\"none\", \"rrs:auto\"]\nseed = [0, 1]\n";
        assert_eq!(Plan::parse(reordered).unwrap().runs().unwrap(), runs);
    }

    /// Issue 15: rounds of one seed, each shuffled by a fixed seed.
    #[test]
    fn rounds_of_one_seed_shuffled_within() {
        let plain = Plan::parse(PLAN).unwrap().runs().unwrap();
        let ordered = |extra: &str| {
            Plan::parse(&PLAN.replace("[fixed]", &format!("[order]\n{extra}\n[fixed]")))
                .unwrap()
                .runs()
                .unwrap()
        };
        let rounds = ordered("rounds = \"seed\"");
        // Seed 0's four runs first, in the grid's order, then seed 1's.
        let seeds: Vec<_> = rounds.iter().map(|r| r.get("seed").unwrap()).collect();
        assert_eq!(seeds, ["0", "0", "0", "0", "1", "1", "1", "1"]);
        let by_seed = |s: &'static str| -> Vec<Run> {
            plain.iter().filter(|r| r.get("seed") == Some(s)).cloned().collect()
        };
        assert_eq!(rounds, [by_seed("0"), by_seed("1")].concat());
        // Shuffled: the same rounds, each a permutation of itself, the same every time, and
        // another order for another seed.
        let a = ordered("rounds = \"seed\"\nshuffle-seed = 7");
        assert_eq!(a, ordered("rounds = \"seed\"\nshuffle-seed = 7"));
        let ids = |rs: &[Run]| {
            let mut v: Vec<String> = rs.iter().map(|r| r.id.clone()).collect();
            v.sort();
            v
        };
        for half in [0..4, 4..8] {
            assert_eq!(ids(&a[half.clone()]), ids(&rounds[half.clone()]));
        }
        let b = ordered("rounds = \"seed\"\nshuffle-seed = 8");
        assert_ne!(a, rounds);
        assert_ne!(a, b);
        assert!(
            Plan::parse(&PLAN.replace("[fixed]", "[order]\nrounds = \"sed\"\n[fixed]")).is_err()
        );
    }

    #[test]
    fn a_changed_fixed_flag_changes_every_id() {
        let a = Plan::parse(PLAN).unwrap().runs().unwrap();
        let b = Plan::parse(&PLAN.replace("steps = 1000", "steps = 2000")).unwrap().runs().unwrap();
        for (a, b) in a.iter().zip(&b) {
            assert_ne!(a.id, b.id);
            assert_eq!(a.id[..a.id.len() - 8], b.id[..b.id.len() - 8]);
        }
    }

    /// Issue 19: the output-only flags used to enter the hash, so changing `checkpoint_every`
    /// gave every run a new id (and a new folder).
    #[test]
    fn output_only_flags_leave_the_ids_alone() {
        let a = Plan::parse(PLAN).unwrap().runs().unwrap();
        let changed =
            PLAN.replace("quiet = false", "quiet = true\ncheckpoint_every = 100\nstop_after = 700");
        let b = Plan::parse(&changed).unwrap().runs().unwrap();
        assert_eq!(a.len(), b.len());
        for (a, b) in a.iter().zip(&b) {
            assert_eq!(a.id, b.id);
            assert_eq!(a.result_key(), b.result_key());
            // The flags still reach the command line.
            assert_eq!((a.get("quiet"), b.get("quiet")), (None, Some("")));
            assert_eq!(b.get("checkpoint-every"), Some("100"));
            assert!(b.argv().windows(2).any(|w| w == ["--stop-after", "700"]));
        }
        // As a grid axis too: an output-only axis is not in the slug.
        let grid = PLAN.replace("quiet = false", "").replace("[grid]", "[grid]\nquiet = [true]");
        let c = Plan::parse(&grid).unwrap().runs().unwrap();
        assert_eq!(
            a.iter().map(|r| &r.id).collect::<Vec<_>>(),
            c.iter().map(|r| &r.id).collect::<Vec<_>>()
        );
        // The hash is FNV-1a of the result-changing flags alone, computed here from the plan's
        // text: `deterministic` is bare, `quiet = false` is no flag at all.
        let key = "deterministic=<flag>\neval-every=500\nnoise=0.0\nseed=0\nshaping=none\n\
                   steps=1000\ntask=hopper\n";
        assert_eq!(b[0].result_key(), key);
        assert_eq!(
            b[0].id,
            format!("hopper-none-noise0.0-s0-{:08x}", fnv1a64(key.as_bytes()) & 0xffff_ffff)
        );
    }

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

    #[test]
    fn fnv_matches_the_reference_vectors() {
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }
}
