//! `rrs-sim rollout`: one episode printed as CSV, from a seeded reset or a state file, with
//! random actions or an action file; and the parsing of those files.
//!
//! A state file is two lines of comma-separated numbers, `qpos` then `qvel`; an action file one
//! comma-separated action per line. Blank lines are skipped. Every error names the file and,
//! for a number, its line.
//!
//! ```
//! use rrs_sim::rollout::parse_rows;
//! let rows = parse_rows("1, 2.5\n\n-3,4e-2\n", "actions.csv").unwrap();
//! assert_eq!(rows, [vec![1.0, 2.5], vec![-3.0, 0.04]]);
//! let err = parse_rows("1,x\n", "actions.csv").unwrap_err();
//! assert_eq!(err, r#"actions.csv:1: "x" is not a number"#);
//! ```
use std::io::Write;
use std::path::Path;

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

use crate::{Env, TaskName};

/// The rows of comma-separated numbers in `text` (one per non-empty line); `name` is the
/// file's name for the messages.
///
/// # Errors
/// For a cell that is not a number, naming the file and the line.
pub fn parse_rows(text: &str, name: &str) -> Result<Vec<Vec<f64>>, String> {
    text.lines()
        .enumerate()
        .filter(|(_, line)| !line.trim().is_empty())
        .map(|(i, line)| {
            line.split(',')
                .map(|cell| {
                    cell.trim()
                        .parse::<f64>()
                        .map_err(|_| format!("{name}:{}: {:?} is not a number", i + 1, cell.trim()))
                })
                .collect()
        })
        .collect()
}

/// [`parse_rows`] of the file at `path`.
///
/// # Errors
/// When it cannot be read, or as [`parse_rows`].
pub fn read_rows(path: &Path) -> Result<Vec<Vec<f64>>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    parse_rows(&text, &path.display().to_string())
}

/// Where the episode starts.
#[derive(Debug, Clone, PartialEq)]
pub enum Start {
    /// A seeded reset.
    Seed(u64),
    /// The rows of a state file (`qpos`, `qvel`), and the file's name.
    State(Vec<Vec<f64>>, String),
}

/// The actions of the episode.
#[derive(Debug, Clone, PartialEq)]
pub enum Actions {
    /// Uniformly random in the bounds, seeded; at most this many steps (or to the episode's
    /// end).
    Random {
        /// The seed of the draws.
        seed: u64,
        /// Steps at most.
        steps: Option<usize>,
    },
    /// The rows of an action file, and the file's name.
    Given(Vec<Vec<f64>>, String),
}

/// Runs the episode on `env` (of `task`) and writes it to `out`: a header, then one line per step (step,
/// reward, each reward term, terminated, truncated as 0 or 1, the observation).
///
/// # Errors
/// For a state file that is not two rows of the task's `qpos` and `qvel` lengths with finite
/// values, an action of the wrong length or with a non-finite value (naming the file and the
/// action), an unstable simulation, or output that cannot be written (the message says
/// "cannot write the output").
pub fn run(
    task: TaskName,
    env: &mut dyn Env,
    start: &Start,
    actions: &Actions,
    out: &mut impl Write,
) -> Result<(), String> {
    match start {
        Start::State(rows, name) => {
            let [qpos, qvel] = rows.as_slice() else {
                return Err(format!(
                    "{name}: needs 2 lines (qpos, then qvel), found {}",
                    rows.len()
                ));
            };
            env.reset_to_state(qpos, qvel).map_err(|e| format!("{name}: {e}"))?;
        }
        Start::Seed(seed) => {
            env.reset(Some(*seed)).map_err(|e| e.to_string())?;
        }
    }
    let (steps, seed) = match actions {
        Actions::Given(rows, name) => {
            let dim = env.action_dim();
            if let Some((i, row)) = rows.iter().enumerate().find(|(_, r)| r.len() != dim) {
                return Err(format!(
                    "{name}: action {} has {} values, {} needs {dim}",
                    i + 1,
                    row.len(),
                    task.name()
                ));
            }
            (rows.len(), 0)
        }
        Actions::Random { seed, steps } => (steps.unwrap_or(usize::MAX), *seed),
    };
    let mut rng = Pcg64::seed_from_u64(seed.wrapping_add(0x5eed));
    let mut action = vec![0.0; env.action_dim()];

    let io_err = |e: std::io::Error| format!("cannot write the output: {e}");
    write!(out, "step,reward").map_err(io_err)?;
    for term in env.reward_terms() {
        write!(out, ",{term}").map_err(io_err)?;
    }
    write!(out, ",terminated,truncated").map_err(io_err)?;
    for i in 0..env.observation_dim() {
        write!(out, ",obs_{i}").map_err(io_err)?;
    }
    writeln!(out).map_err(io_err)?;
    for i in 0..steps {
        match actions {
            Actions::Given(rows, _) => action.copy_from_slice(&rows[i]),
            Actions::Random { .. } => {
                for (a, &(lo, hi)) in action.iter_mut().zip(env.action_bounds()) {
                    *a = rng.random_range(lo..hi);
                }
            }
        }
        let step = env.step(&action).map_err(|e| format!("step {i}: {e}"))?;
        write!(out, "{i},{:?}", step.reward).map_err(io_err)?;
        csv(out, step.reward_terms).map_err(io_err)?;
        write!(out, ",{},{}", u8::from(step.terminated), u8::from(step.truncated))
            .map_err(io_err)?;
        csv(out, step.observation).map_err(io_err)?;
        writeln!(out).map_err(io_err)?;
        if step.terminated || step.truncated {
            if i + 1 < steps && matches!(actions, Actions::Given(..)) {
                eprintln!(
                    "rrs-sim: the episode ended at step {i}; {} actions left unused",
                    steps - i - 1
                );
            }
            break;
        }
    }
    out.flush().map_err(io_err)
}

fn csv(out: &mut impl Write, values: &[f64]) -> std::io::Result<()> {
    for v in values {
        write!(out, ",{v:?}")?;
    }
    Ok(())
}
