//! `rrs-sim`: the command line of the simulated tasks.
//!
//! `rrs-sim rollout --task T [--seed S] [--state FILE] [--actions FILE] [--steps N]` runs one
//! episode and prints it as CSV, for comparing with another simulator.
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use rrs_sim::{TaskName, make};

/// The simulated tasks of rrs: Gymnasium v5's MuJoCo locomotion tasks in Rust.
#[derive(Debug, Parser)]
#[command(version)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Train TD3, SAC or DDPG on a task with a reward-shaping variant: evaluations to
    /// DIR/metrics.csv, checkpoints to DIR/checkpoint.bin (Ctrl-C finishes the episode, saves
    /// and stops; `--resume DIR` continues exactly), DIR/summary.toml at the end.
    Train(Box<rrs_sim::train::TrainArgs>),
    /// Run one episode and print a header, then one CSV line per step: step, reward, each
    /// reward term, terminated, truncated (0 or 1), then the observation.
    Rollout(RolloutArgs),
    /// Run a plan of training runs (tasks x algorithms x shaping x seeds x ...) on this machine
    /// or as a Slurm job array; `--status DIR` tells what finished.
    Sweep(rrs_sim::sweep::SweepArgs),
    /// Tables (Markdown) and plots (PNG, SVG) of a sweep's results.
    Report(rrs_sim::report::ReportArgs),
}

/// Arguments of `rollout`.
#[derive(Debug, clap::Args)]
struct RolloutArgs {
    /// The task: Hopper, HalfCheetah, Walker2d, Ant, Humanoid or HumanoidStandup (any case,
    /// "-v5" optional).
    #[arg(long)]
    task: TaskName,
    /// Seed of the reset noise and of the random actions.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Start from this state instead of a seeded reset: a line of qpos, then a line of qvel,
    /// comma-separated.
    #[arg(long, value_name = "FILE")]
    state: Option<PathBuf>,
    /// Apply these actions, one comma-separated action per line (random actions in the bounds,
    /// seeded by --seed, when absent). The rollout stops when they run out or the episode ends.
    #[arg(long, value_name = "FILE")]
    actions: Option<PathBuf>,
    /// With random actions: stop after this many steps (default: at the end of the episode,
    /// at most 1000 steps).
    #[arg(long, conflicts_with = "actions")]
    steps: Option<usize>,
}

/// Reads a file of comma-separated numbers, one row per non-empty line.
fn read_rows(path: &Path) -> Result<Vec<Vec<f64>>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    text.lines()
        .enumerate()
        .filter(|(_, line)| !line.trim().is_empty())
        .map(|(i, line)| {
            line.split(',')
                .map(|cell| {
                    cell.trim().parse::<f64>().map_err(|_| {
                        format!("{}:{}: {:?} is not a number", path.display(), i + 1, cell.trim())
                    })
                })
                .collect()
        })
        .collect()
}

fn csv(out: &mut impl Write, values: &[f64]) -> io::Result<()> {
    for v in values {
        write!(out, ",{v:?}")?;
    }
    Ok(())
}

fn rollout(args: &RolloutArgs) -> Result<(), String> {
    let mut env = make(args.task).map_err(|e| e.to_string())?;
    match &args.state {
        Some(path) => {
            let rows = read_rows(path)?;
            let [qpos, qvel] = rows.as_slice() else {
                return Err(format!(
                    "{}: needs 2 lines (qpos, then qvel), found {}",
                    path.display(),
                    rows.len()
                ));
            };
            env.reset_to_state(qpos, qvel).map_err(|e| format!("{}: {e}", path.display()))?;
        }
        None => {
            env.reset(Some(args.seed)).map_err(|e| e.to_string())?;
        }
    }
    let given = match &args.actions {
        Some(path) => {
            let rows = read_rows(path)?;
            if let Some((i, row)) =
                rows.iter().enumerate().find(|(_, r)| r.len() != env.action_dim())
            {
                return Err(format!(
                    "{}: action {} has {} values, {} needs {}",
                    path.display(),
                    i + 1,
                    row.len(),
                    args.task,
                    env.action_dim()
                ));
            }
            Some(rows)
        }
        None => None,
    };
    let steps = given.as_ref().map_or(args.steps.unwrap_or(usize::MAX), Vec::len);
    let mut rng = Pcg64::seed_from_u64(args.seed.wrapping_add(0x5eed));
    let mut action = vec![0.0; env.action_dim()];

    let stdout = io::stdout();
    let mut out = BufWriter::new(stdout.lock());
    let io_err = |e: io::Error| format!("cannot write the output: {e}");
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
        match &given {
            Some(rows) => action.copy_from_slice(&rows[i]),
            None => {
                for (a, &(lo, hi)) in action.iter_mut().zip(env.action_bounds()) {
                    *a = rng.random_range(lo..hi);
                }
            }
        }
        let step = env.step(&action).map_err(|e| format!("step {i}: {e}"))?;
        write!(out, "{i},{:?}", step.reward).map_err(io_err)?;
        csv(&mut out, step.reward_terms).map_err(io_err)?;
        write!(out, ",{},{}", u8::from(step.terminated), u8::from(step.truncated))
            .map_err(io_err)?;
        csv(&mut out, step.observation).map_err(io_err)?;
        writeln!(out).map_err(io_err)?;
        if step.terminated || step.truncated {
            if i + 1 < steps && given.is_some() {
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

/// `train`: exit 0 when finished, 130 when stopped by a signal (resumable), 1 on an error.
fn train(args: &rrs_sim::train::TrainArgs) -> ExitCode {
    use std::sync::Arc;
    use std::sync::atomic::AtomicBool;
    let flag = Arc::new(AtomicBool::new(false));
    // A signal asks for a stop at the end of the episode; only a second Ctrl-C quits at once.
    if let Err(e) = rrs_sim::train::signals::install(Arc::clone(&flag)) {
        eprintln!("rrs-sim: warning: no signal handler ({e}); a signal loses the unsaved steps");
    }
    match args.run(Some(flag)) {
        Ok(rrs_sim::train::Outcome::Finished(_)) => ExitCode::SUCCESS,
        Ok(rrs_sim::train::Outcome::Stopped(_)) => ExitCode::from(130),
        Err(e) => {
            eprintln!("rrs-sim: error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Command::Train(args) = &cli.command {
        return train(args);
    }
    let result = match &cli.command {
        Command::Rollout(args) => rollout(args),
        Command::Train(_) => unreachable!("handled above"),
        Command::Sweep(args) => rrs_sim::sweep::main(args).map_err(|e| format!("{e:#}")),
        Command::Report(args) => rrs_sim::report::main(args).map_err(|e| format!("{e:#}")),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // A closed pipe (`| head`) is not an error of ours.
        Err(e) if e.contains("Broken pipe") => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("rrs-sim: error: {e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Cli;
    use clap::CommandFactory;

    #[test]
    fn cli_is_well_formed() {
        Cli::command().debug_assert();
    }
}
