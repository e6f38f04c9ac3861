//! Reading a sweep's results: the runs that the sweep's manifest (`DIR/sweep.toml`) lists, each
//! with its metrics CSV from its folder `DIR/runs/ID/`, grouped the way the paper's tables are.
//! Each (setting, seed) may occur once.
use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

use crate::sweep::exec::RunRecord;
use crate::sweep::layout::{MANIFEST, Manifest, RunState, attempts, run_dir, train_files as tf};
use crate::sweep::plan::{Flag, Run};

/// One row of a run's metrics CSV. Missing or empty cells are NaN.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// Environment steps.
    pub step: f64,
    /// Mean evaluation return.
    pub eval_mean: f64,
    /// Standard deviation of the evaluation returns.
    pub eval_std: f64,
    /// Alpha (NaN for variants without one).
    pub alpha: f64,
    /// Standard deviation of the recent training rewards.
    pub reward_std: f64,
    /// Wall-clock seconds since the start.
    pub wall_s: f64,
    /// The [`DIAGNOSTICS`] columns, in that order (NaN where the CSV lacks one).
    pub diagnostics: [f64; DIAGNOSTICS.len()],
}

/// The diagnostic columns of metrics.csv that the report plots, one figure each (one panel per
/// task), when a run logs them: (column name, from train's own list in `train_files`, matched
/// without regard to case; the y axis label). A CSV without one of them (every run made before
/// they were logged) simply has no such figure.
pub const DIAGNOSTICS: [(&str, &str); 11] = [
    (tf::MEAN_D, "mean_D, mean of the buffer's rewards"),
    (tf::MAX_D, "max_D, largest buffer reward"),
    (tf::MIN_D, "min_D, smallest buffer reward"),
    (tf::STD_D, "std_D, std of the buffer's rewards"),
    (tf::BATCH_MEAN, "mean of the last shaped batch"),
    (tf::BATCH_STD, "std of the last shaped batch"),
    (tf::Q_MEAN, "mean Q of the last batch"),
    (tf::CRITIC_LOSS, "critic loss (MSE)"),
    (tf::ACTOR_LOSS, "actor loss"),
    (tf::TEMPERATURE, "SAC temperature"),
    (tf::RBAR, "reward-centering estimate rbar"),
];

/// The flags that do not separate runs into settings, the same that run ids leave out.
pub use crate::sweep::plan::OUTPUT_ONLY_FLAGS;

/// One run's results.
#[derive(Debug, Clone)]
pub struct RunData {
    /// The run id.
    pub id: String,
    /// Its folder.
    pub dir: PathBuf,
    /// `--task` (as written in the plan, lowercased).
    pub task: String,
    /// `--algo`.
    pub algo: String,
    /// `--shaping` (the variant).
    pub shaping: String,
    /// `--seed`.
    pub seed: String,
    /// Every other flag that can change results, `key=value` joined by `, ` (the "setting":
    /// noise, steps, ...); not the [`OUTPUT_ONLY_FLAGS`].
    pub setting: String,
    /// Whether the run has its summary.
    pub finished: bool,
    /// The metrics, in step order.
    pub rows: Vec<Row>,
    /// `learn_steps_per_s` of the summary, when there is one.
    pub learn_steps_per_s: Option<f64>,
    /// The build that made the run: its summary's binary hash(es) and git commit, or `None`
    /// for a run made before builds were recorded (or not finished).
    pub build: Option<String>,
    /// The CPU models that the run ran on, each once: those of its attempts (`attempts.tsv`)
    /// and the one that finished it (its summary's `cpu`); empty when none is recorded.
    pub cpus: Vec<String>,
}

impl RunData {
    /// The best mean evaluation return of the run (NaN without any evaluation).
    pub fn best(&self) -> f64 {
        self.rows.iter().map(|r| r.eval_mean).filter(|x| x.is_finite()).fold(f64::NAN, f64::max)
    }

    /// Wall-clock minutes of the run (its last row).
    pub fn minutes(&self) -> f64 {
        self.rows.last().map_or(f64::NAN, |r| r.wall_s / 60.0)
    }

    /// Whether the training rewards were noisy (a `reward-noise`/`noise` flag other than 0).
    pub fn noisy(&self) -> bool {
        self.setting.split(", ").any(|kv| {
            kv.split_once('=').is_some_and(|(k, v)| {
                (k == "reward-noise" || k == "noise")
                    && v.parse::<f64>().ok().is_none_or(|x| x != 0.0)
            })
        })
    }
}

/// Parses a metrics CSV by its header's column names.
///
/// # Errors
/// When the header lacks `step` or `eval_mean`, or a cell is not a number.
pub fn parse_metrics(text: &str) -> Result<Vec<Row>> {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<&str> = lines.next().context("no header")?.split(',').map(str::trim).collect();
    let col = |name: &str| header.iter().position(|h| *h == name);
    let (Some(step), Some(eval_mean)) = (col(tf::STEP), col(tf::EVAL_MEAN)) else {
        bail!("the header {header:?} lacks `{}` or `{}`", tf::STEP, tf::EVAL_MEAN);
    };
    let (eval_std, alpha, reward_std, wall) =
        (col(tf::EVAL_STD), col(tf::ALPHA), col(tf::REWARD_STD), col(tf::WALL_S));
    let diag_cols =
        DIAGNOSTICS.map(|(name, _)| header.iter().position(|h| h.eq_ignore_ascii_case(name)));
    let mut rows = Vec::new();
    for (n, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let get = |c: Option<usize>| -> Result<f64> {
            match c.and_then(|c| cells.get(c)) {
                None | Some(&"") => Ok(f64::NAN),
                Some(s) => {
                    s.parse().with_context(|| format!("row {}: {s:?} is not a number", n + 2))
                }
            }
        };
        rows.push(Row {
            step: get(Some(step))?,
            eval_mean: get(Some(eval_mean))?,
            eval_std: get(eval_std)?,
            alpha: get(alpha)?,
            reward_std: get(reward_std)?,
            wall_s: get(wall)?,
            diagnostics: {
                let mut d = [f64::NAN; DIAGNOSTICS.len()];
                for (x, c) in d.iter_mut().zip(diag_cols) {
                    *x = get(c)?;
                }
                d
            },
        });
    }
    rows.sort_by(|a, b| a.step.total_cmp(&b.step));
    Ok(rows)
}

/// The setting of a run's flags: every flag but the table's axes (task, algorithm, variant,
/// seed) and the [`OUTPUT_ONLY_FLAGS`], as `key=value` joined by `, `.
pub fn setting_of(args: &[Flag]) -> String {
    let setting: Vec<String> = args
        .iter()
        .filter(|f| {
            !["task", "algo", "shaping", "seed"].contains(&f.flag.as_str())
                && !OUTPUT_ONLY_FLAGS.contains(&f.flag.as_str())
        })
        .map(|f| format!("{}={}", f.flag, f.value.as_deref().unwrap_or("on")))
        .collect();
    setting.join(", ")
}

/// Reads the results of `run` from its folder `dir` (metrics, summary). The folder's record,
/// when it has one, must be of the same run.
///
/// # Errors
/// When the folder holds another run's record, or its metrics cannot be read.
pub fn read_run(dir: &Path, run: &Run) -> Result<RunData> {
    if let Ok(record) = RunRecord::load(dir)
        && (record.run.id != run.id || record.run.result_key() != run.result_key())
    {
        bail!("{} holds the record of another run than {}", dir.display(), run.id);
    }
    let csv = dir.join(tf::METRICS_CSV);
    let rows = match std::fs::read_to_string(&csv) {
        Ok(text) => parse_metrics(&text).with_context(|| format!("{}", csv.display()))?,
        Err(_) => Vec::new(),
    };
    let summary = std::fs::read_to_string(dir.join(tf::SUMMARY))
        .ok()
        .and_then(|t| t.parse::<toml::Table>().ok());
    let learn_steps_per_s =
        summary.as_ref().and_then(|t| t.get("learn_steps_per_s").and_then(toml::Value::as_float));
    let build = summary.as_ref().and_then(build_of);
    let get = |k: &str| run.get(k).unwrap_or("").to_string();
    Ok(RunData {
        id: run.id.clone(),
        dir: dir.to_owned(),
        task: get("task").to_ascii_lowercase(),
        algo: if get("algo").is_empty() { "td3".into() } else { get("algo").to_ascii_lowercase() },
        shaping: if get("shaping").is_empty() {
            "none".into()
        } else {
            get("shaping").to_ascii_lowercase()
        },
        seed: get("seed"),
        setting: setting_of(&run.args),
        finished: RunState::of(dir) == RunState::Finished,
        rows,
        learn_steps_per_s,
        build,
        cpus: cpus_of(dir, summary.as_ref()),
    })
}

/// The CPU models of a run's attempts and of its summary, each once, sorted.
fn cpus_of(dir: &Path, summary: Option<&toml::Table>) -> Vec<String> {
    let mut cpus: Vec<String> = attempts(dir).into_iter().map(|a| a.cpu).collect();
    cpus.extend(summary.and_then(|t| t.get("cpu")?.as_str().map(str::to_string)));
    cpus.sort();
    cpus.dedup();
    cpus
}

/// A summary's build as one string: `commit (binary hash)`, every binary when resumed attempts
/// ran different ones (`+` between them); `None` without a recorded build.
fn build_of(summary: &toml::Table) -> Option<String> {
    let commit = summary.get("git_commit").and_then(toml::Value::as_str)?;
    let dirty = summary.get("git_dirty").and_then(toml::Value::as_bool) == Some(true);
    let mut hashes: Vec<&str> = summary
        .get("binary_hashes")
        .and_then(toml::Value::as_array)
        .map(|a| a.iter().filter_map(toml::Value::as_str).collect())
        .unwrap_or_default();
    if hashes.is_empty() {
        hashes.extend(summary.get("binary_hash").and_then(toml::Value::as_str));
    }
    hashes.dedup();
    let short = &commit[..commit.len().min(12)];
    Some(format!("{short}{} ({})", if dirty { "+dirty" } else { "" }, hashes.join("+")))
}

/// The rounds of a sweep: its seeds, split by whether every run of the seed has finished.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Rounds {
    /// Seeds all of whose runs have finished, in the runs' order of seeds (numeric where
    /// they are numbers).
    pub complete: Vec<String>,
    /// The other seeds.
    pub incomplete: Vec<String>,
}

/// The complete and incomplete rounds of `runs` (a round is every run of one seed).
pub fn complete_rounds(runs: &[RunData]) -> Rounds {
    let mut seeds: Vec<&str> = runs.iter().map(|r| r.seed.as_str()).collect();
    seeds.sort_by(|a, b| match (a.parse::<u64>(), b.parse::<u64>()) {
        (Ok(x), Ok(y)) => x.cmp(&y),
        _ => a.cmp(b),
    });
    seeds.dedup();
    let mut rounds = Rounds::default();
    for s in seeds {
        let done = runs.iter().filter(|r| r.seed == s).all(|r| r.finished);
        if done { &mut rounds.complete } else { &mut rounds.incomplete }.push(s.to_string());
    }
    rounds
}

/// The builds that made `runs` (those that record one), each with its number of runs, sorted.
pub fn builds(runs: &[RunData]) -> Vec<(String, usize)> {
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for b in runs.iter().filter_map(|r| r.build.clone()) {
        *counts.entry(b).or_default() += 1;
    }
    counts.into_iter().collect()
}

/// What a report reads of a sweep folder.
#[derive(Debug, Clone)]
pub struct SweepData {
    /// The sweep's name (from its manifest).
    pub name: String,
    /// The runs that the manifest lists, sorted by id.
    pub runs: Vec<RunData>,
    /// Folders under `runs/` that the manifest does not list (left over from an earlier plan,
    /// or copied in): not read. Sorted.
    pub ignored: Vec<PathBuf>,
}

/// Reads the runs that `sweep_dir/sweep.toml` lists, each from its folder `runs/ID/`; other
/// folders under `runs/` are not read, only named in [`SweepData::ignored`]. Two runs with the
/// same setting and seed are refused ([`check_unique`]).
///
/// # Errors
/// When the manifest is missing or lists no run, a run cannot be read, or two runs share their
/// setting and seed.
pub fn read_sweep(sweep_dir: &Path) -> Result<SweepData> {
    let manifest = Manifest::load(sweep_dir)?;
    if manifest.runs.is_empty() {
        bail!("{} lists no run", sweep_dir.join(MANIFEST).display());
    }
    let mut runs = manifest
        .runs
        .iter()
        .map(|run| read_run(&run_dir(sweep_dir, &run.id), run))
        .collect::<Result<Vec<_>>>()?;
    runs.sort_by(|a, b| a.id.cmp(&b.id));
    check_unique(&runs)?;
    let listed: HashSet<&str> = manifest.runs.iter().map(|r| r.id.as_str()).collect();
    let mut ignored = Vec::new();
    if let Ok(entries) = std::fs::read_dir(sweep_dir.join("runs")) {
        for e in entries {
            let path = e?.path();
            let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
            if path.is_dir() && !name.is_some_and(|n| listed.contains(n.as_str())) {
                ignored.push(path);
            }
        }
    }
    ignored.sort();
    Ok(SweepData { name: manifest.name, runs, ignored })
}

/// Refuses two runs of the same algorithm, setting, task, variant and seed: a report would
/// count one computation twice, and its n and stars would be wrong. Any runs can be checked
/// together, those of several sweep folders too.
///
/// # Errors
/// Naming the folders of the first two such runs.
pub fn check_unique(runs: &[RunData]) -> Result<()> {
    let mut seen: HashMap<(&str, &str, &str, &str, &str), &RunData> = HashMap::new();
    for r in runs {
        let key = (
            r.algo.as_str(),
            r.setting.as_str(),
            r.task.as_str(),
            r.shaping.as_str(),
            r.seed.as_str(),
        );
        if let Some(first) = seen.insert(key, r) {
            bail!(
                "two runs have the same setting and seed ({} {} {} seed {}{}): {} and {}; a \
                 report counts each run once, so remove one of them from {}",
                r.algo,
                r.task,
                r.shaping,
                if r.seed.is_empty() { "unset" } else { &r.seed },
                if r.setting.is_empty() { String::new() } else { format!(", {}", r.setting) },
                first.dir.display(),
                r.dir.display(),
                MANIFEST
            );
        }
    }
    Ok(())
}

/// The paper's order of tasks; others follow, sorted.
const TASK_ORDER: [&str; 6] =
    ["hopper", "halfcheetah", "walker2d", "ant", "humanoid", "humanoidstandup"];
/// Variants in the paper's order: `none`, the reward-centering arms (`rc`, `rc:simple`,
/// `rc:value`), fixed alphas ascending, `rrs:auto`, then the ablations and any other, sorted.
pub fn variant_rank(v: &str) -> (u8, u64, String) {
    match v {
        "none" => (0, 0, String::new()),
        "rc" | "rc:simple" | "rc:value" => (1, 0, v.to_string()),
        "rrs:auto" => (4, 0, String::new()),
        // The bits of a non-negative float sort as the float does.
        _ => match v.strip_prefix("rrs:").and_then(|a| a.parse::<f64>().ok()) {
            Some(a) if a >= 0.0 => (3, a.to_bits(), String::new()),
            _ => (5, 0, v.to_string()),
        },
    }
}

/// Whether a variant is one of this project's ablations rather than an arm of the paper:
/// `nrs` (normalization only), `center:buffer` (r - mean_D over the buffer), `affine` (a fixed
/// affine map) and the frozen-statistics RRS arms (`rrs:V:frozen`).
pub fn is_ablation(v: &str) -> bool {
    matches!(v, "nrs" | "center:buffer" | "affine") || v.ends_with(":frozen")
}

/// A variant's column title: its name, with `(ablation)` for [`is_ablation`] ones.
pub fn variant_title(v: &str) -> String {
    if is_ablation(v) { format!("{v} (ablation)") } else { v.to_string() }
}

/// Tasks in the paper's order.
pub fn task_rank(t: &str) -> (usize, String) {
    let t = t.to_ascii_lowercase().replace("-v5", "");
    (TASK_ORDER.iter().position(|o| *o == t).unwrap_or(TASK_ORDER.len()), t)
}

/// The runs of one table: one algorithm in one setting.
#[derive(Debug, Clone)]
pub struct Group<'a> {
    /// The algorithm.
    pub algo: String,
    /// The setting (other flags).
    pub setting: String,
    /// Tasks, in the paper's order.
    pub tasks: Vec<String>,
    /// Variants, in the paper's order.
    pub variants: Vec<String>,
    /// Runs by (task, variant), sorted by seed.
    pub cells: BTreeMap<(String, String), Vec<&'a RunData>>,
}

impl Group<'_> {
    /// The runs of (task, variant).
    pub fn cell(&self, task: &str, variant: &str) -> &[&RunData] {
        self.cells.get(&(task.to_string(), variant.to_string())).map_or(&[], Vec::as_slice)
    }
}

/// Groups `runs` by (algorithm, setting), each with its tasks and variants in paper order.
pub fn group(runs: &[RunData]) -> Vec<Group<'_>> {
    let mut by: BTreeMap<(String, String), Vec<&RunData>> = BTreeMap::new();
    for r in runs {
        by.entry((r.algo.clone(), r.setting.clone())).or_default().push(r);
    }
    by.into_iter()
        .map(|((algo, setting), rs)| {
            let mut tasks: Vec<String> = rs.iter().map(|r| r.task.clone()).collect();
            tasks.sort_by_key(|t| task_rank(t));
            tasks.dedup();
            let mut variants: Vec<String> = rs.iter().map(|r| r.shaping.clone()).collect();
            variants.sort_by_key(|v| variant_rank(v));
            variants.dedup();
            let mut cells: BTreeMap<(String, String), Vec<&RunData>> = BTreeMap::new();
            for r in rs {
                cells.entry((r.task.clone(), r.shaping.clone())).or_default().push(r);
            }
            for v in cells.values_mut() {
                v.sort_by_key(|r| (r.seed.parse::<u64>().unwrap_or(u64::MAX), r.seed.clone()));
            }
            Group { algo, setting, tasks, variants, cells }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn output_only_flags_are_flags_of_train() {
        use clap::Args;
        let train = crate::train::TrainArgs::augment_args(clap::Command::new("train"));
        let longs: Vec<&str> = train.get_arguments().filter_map(|a| a.get_long()).collect();
        for flag in OUTPUT_ONLY_FLAGS {
            assert!(longs.contains(&flag), "--{flag} is not a flag of train: {longs:?}");
        }
        // The table's axes are flags of train too.
        for flag in ["task", "algo", "shaping", "seed"] {
            assert!(longs.contains(&flag), "--{flag}");
        }
    }

    #[test]
    fn metrics_are_read_by_column_name() {
        let rows = parse_metrics(
            "wall_s,step,eval_mean,alpha,reward_std,eval_std\n2.5,2000,12.5,,0.4,1\n1.0,1000,3,0.9,0.5,2\n",
        )
        .unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[0].step, 1000.0);
        assert_eq!(rows[0].alpha, 0.9);
        assert!(rows[1].alpha.is_nan());
        assert_eq!(rows[1].wall_s, 2.5);
        assert!(rows[0].diagnostics.iter().all(|x| x.is_nan()));
        assert!(parse_metrics("step,x\n1,2\n").is_err());
        // Diagnostic columns by name, in any case and order.
        let rows = parse_metrics("step,eval_mean,Q_mean,mean_D\n0,1,2.5,-3\n").unwrap();
        let at = |name: &str| {
            DIAGNOSTICS.iter().position(|(c, _)| c.eq_ignore_ascii_case(name)).unwrap()
        };
        assert_eq!(
            (rows[0].diagnostics[at("q_mean")], rows[0].diagnostics[at("mean_d")]),
            (2.5, -3.0)
        );
        assert!(rows[0].diagnostics[at("temperature")].is_nan());
        assert!(parse_metrics("step,eval_mean\n1,abc\n").is_err());
    }

    #[test]
    fn output_flags_do_not_make_a_setting() {
        let flag = |f: &str, v: Option<&str>| Flag { flag: f.into(), value: v.map(Into::into) };
        let args = [
            flag("task", Some("hopper")),
            flag("steps", Some("60000")),
            flag("quiet", None),
            flag("checkpoint-every", Some("1000")),
            flag("reward-noise", Some("0.1")),
            flag("out", Some("x")),
        ];
        assert_eq!(setting_of(&args), "steps=60000, reward-noise=0.1");
        assert_eq!(setting_of(&args[2..4]), "");
    }

    #[test]
    fn paper_order() {
        let mut v =
            vec!["rrs:auto", "rrs:1", "none", "zzz", "rrs:0.5", "rc:value", "nrs", "rc:simple"];
        v.sort_by_key(|v| variant_rank(v));
        assert_eq!(
            v,
            ["none", "rc:simple", "rc:value", "rrs:0.5", "rrs:1", "rrs:auto", "nrs", "zzz"]
        );
        let mut t = vec!["ant", "HalfCheetah", "hopper", "swimmer"];
        t.sort_by_key(|t| task_rank(t));
        assert_eq!(t, ["hopper", "HalfCheetah", "ant", "swimmer"]);
    }
}
