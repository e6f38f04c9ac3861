//! A plan's runs: the flags of each, its id (a readable slug and a hash of the flags that can
//! change results), and the expansion of the grid into runs.
use std::fmt::Write as _;

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};

use super::Plan;
use crate::train::provenance::fnv1a64;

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

/// Runs of one plan at most (the studies have 18 to 90).
pub const MAX_RUNS: usize = 100_000;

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
pub(super) const LEADING_AXES: [&str; 3] = ["task", "algo", "shaping"];

pub(super) fn flag_name(key: &str) -> String {
    key.replace('_', "-")
}

/// A TOML value as a flag value: `None` for a bare flag, `Err` for what no flag can take.
pub(super) fn flag_value(key: &str, v: &toml::Value) -> Result<Option<Option<String>>> {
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

/// Lowercase letters, digits and `.`; anything else becomes `-`.
fn slug_part(s: &str) -> String {
    let s: String = s
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || c == '.' { c.to_ascii_lowercase() } else { '-' })
        .collect();
    s.trim_matches('-').to_string()
}

/// Whether `run` has value `v` (as a plan writes it) of flag `key` (hyphenated): the same
/// string, a bare flag for `true`, no flag for `false`.
pub(super) fn value_is(key: &str, v: &toml::Value, run: &Run) -> bool {
    let shown = run.get(key);
    match flag_value(key, v) {
        Ok(Some(Some(s))) => Some(s.as_str()) == shown,
        Ok(Some(None)) => shown == Some(""),
        Ok(None) => shown.is_none(),
        Err(_) => false,
    }
}

impl Plan {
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
    /// When a value cannot be a flag, two runs get the same id, or the grid has more than
    /// [`MAX_RUNS`] runs.
    pub fn runs(&self) -> Result<Vec<Run>> {
        let axes = self.axes();
        let mut fixed = Vec::new();
        for (k, v) in &self.fixed {
            if let Some(v) = flag_value(k, v)? {
                fixed.push(Flag { flag: flag_name(k), value: v });
            }
        }
        // The product of the axes' lengths, checked before anything is allocated for it: a
        // plan of a few hundred bytes can ask for 40^8 runs (issue 17, fuzzing).
        let total = axes
            .iter()
            .try_fold(1usize, |n, (_, v)| n.checked_mul(v.len()))
            .filter(|&n| n <= MAX_RUNS)
            .ok_or_else(|| {
                anyhow::anyhow!("[grid] expands to more than {MAX_RUNS} runs: split the sweep")
            })?;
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
}

#[cfg(test)]
mod tests {
    use super::super::tests::PLAN;
    use super::*;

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
}
