//! `rrs-sim`: the command line of the simulated tasks.
//!
//! `rrs-sim rollout --task T [--seed S] [--state FILE] [--actions FILE] [--steps N]` runs one
//! episode and prints it as CSV, for comparing with another simulator.
use std::io::{self, BufWriter};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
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

fn rollout(args: &RolloutArgs) -> Result<(), String> {
    use rrs_sim::rollout::{self, Actions, Start};
    let mut env = make(args.task).map_err(|e| e.to_string())?;
    let name = |path: &Path| path.display().to_string();
    let start = match &args.state {
        Some(path) => Start::State(rollout::read_rows(path)?, name(path)),
        None => Start::Seed(args.seed),
    };
    let actions = match &args.actions {
        Some(path) => Actions::Given(rollout::read_rows(path)?, name(path)),
        None => Actions::Random { seed: args.seed, steps: args.steps },
    };
    let stdout = io::stdout();
    let mut out = BufWriter::new(stdout.lock());
    rollout::run(args.task, env.as_mut(), &start, &actions, &mut out)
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
