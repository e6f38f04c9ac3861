//! Env steps per second, per task, side by side in one run: the Rust environment, the bare
//! physics loop (`ctrl`, then `mj_step` x frame skip, on the same states with the same resets:
//! the limit for any binding), and Gymnasium's Python environment (`benches/gym_speed.py`, in
//! the venv of `bash scripts/setup`). Uniform random actions, drawn before timing.
//!
//! Run: `cargo bench -p rrs-sim --bench env_speed` (a few minutes on 2 cores). Options after
//! `--`: task names to run only those, `--scale X` to multiply the step counts, `--no-python`.
use std::hint::black_box;
use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use rrs_sim::tasks::Sim;
use rrs_sim::{Env, TaskName, make, setup};

/// Env steps timed per round: about 1.5 s of physics each.
fn steps_for(task: TaskName) -> usize {
    match task {
        TaskName::Hopper => 20_000,
        TaskName::HalfCheetah => 40_000,
        TaskName::Walker2d => 10_000,
        TaskName::Ant => 10_000,
        TaskName::Humanoid => 4_000,
        TaskName::HumanoidStandup => 5_000,
    }
}

/// Rounds of the Rust pair (alternating, best taken) and of Gymnasium.
const ROUNDS: usize = 5;
const PY_ROUNDS: usize = 2;

/// One timed run of the Rust environment; returns the rate and each episode's start state
/// and length, so that the bare loop can replay the same states.
#[allow(clippy::type_complexity)]
fn run_env(env: &mut dyn Env, actions: &[Vec<f64>]) -> (f64, Vec<(Vec<f64>, Vec<f64>, usize)>) {
    let mut episodes = Vec::new();
    env.reset(Some(0)).unwrap();
    let mut start = (env.qpos().to_vec(), env.qvel().to_vec());
    let mut len = 0;
    let t = Instant::now();
    for action in actions {
        let step = env.step(action).unwrap();
        black_box(step.observation);
        len += 1;
        if step.terminated || step.truncated {
            env.reset(None).unwrap();
            episodes.push((start.0, start.1, len));
            // Recording the start state is not part of the environment's cost.
            start = (env.qpos().to_vec(), env.qvel().to_vec());
            len = 0;
        }
    }
    let rate = actions.len() as f64 / t.elapsed().as_secs_f64();
    episodes.push((start.0, start.1, len));
    (rate, episodes)
}

/// The bare physics loop over the same episodes: reset (`mj_resetData`, the state,
/// `mj_forward`), then per step `ctrl` and `mj_step` x frame skip.
fn run_bare(sim: &mut Sim, actions: &[Vec<f64>], episodes: &[(Vec<f64>, Vec<f64>, usize)]) -> f64 {
    let t = Instant::now();
    let mut actions = actions.iter();
    for (qpos, qvel, len) in episodes {
        let data = sim.data_mut();
        data.reset();
        data.qpos_mut().copy_from_slice(qpos);
        data.qvel_mut().copy_from_slice(qvel);
        data.forward();
        for action in actions.by_ref().take(*len) {
            sim.physics_step(action);
        }
        black_box(sim.qpos());
    }
    let steps: usize = episodes.iter().map(|e| e.2).sum();
    steps as f64 / t.elapsed().as_secs_f64()
}

fn run_python(task: TaskName, steps: usize) -> Option<f64> {
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("benches/gym_speed.py");
    let out = Command::new(setup::python())
        .arg(&script)
        .arg(task.gym_id())
        .arg(steps.to_string())
        .arg(PY_ROUNDS.to_string())
        .current_dir(std::env::temp_dir())
        .output()
        .ok()?;
    if !out.status.success() {
        eprintln!("{task}: {}", String::from_utf8_lossy(&out.stderr));
        return None;
    }
    String::from_utf8(out.stdout).ok()?.trim().parse().ok()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut scale = 1.0;
    let mut python = true;
    let mut tasks = Vec::new();
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--bench" => {}
            "--no-python" => python = false,
            "--scale" => scale = it.next().and_then(|s| s.parse().ok()).expect("--scale X"),
            name => tasks.push(name.parse::<TaskName>().unwrap_or_else(|e| panic!("{e}"))),
        }
    }
    if tasks.is_empty() {
        tasks = TaskName::ALL.to_vec();
    }

    println!(
        "| task | Rust env (steps/s) | bare physics (steps/s) | Rust / bare | Gymnasium (steps/s) | Rust / Gymnasium | bare / Gymnasium |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for task in tasks {
        let steps = ((steps_for(task) as f64 * scale) as usize).max(10);
        let mut env = make(task).unwrap();
        let mut rng = Pcg64::seed_from_u64(1);
        let actions: Vec<Vec<f64>> = (0..steps)
            .map(|_| {
                env.action_bounds()
                    .iter()
                    .map(|&(lo, hi)| rng.random_range(lo..hi))
                    .collect()
            })
            .collect();
        let mut sim = Sim::load(task.model_file(), task.frame_skip()).unwrap();
        let (mut rust, mut bare) = (0.0_f64, 0.0_f64);
        for _ in 0..ROUNDS {
            let (rate, episodes) = run_env(env.as_mut(), &actions);
            rust = rust.max(rate);
            bare = bare.max(run_bare(&mut sim, &actions, &episodes));
        }
        let gym = if python {
            run_python(task, steps)
        } else {
            None
        };
        let (gym_rate, vs_gym, bare_vs_gym) = match gym {
            Some(g) => (
                format!("{g:.0}"),
                format!("{:.2}x", rust / g),
                format!("{:.2}x", bare / g),
            ),
            None => ("-".into(), "-".into(), "-".into()),
        };
        println!(
            "| {task} | {rust:.0} | {bare:.0} | {:.3} | {gym_rate} | {vs_gym} | {bare_vs_gym} |",
            rust / bare
        );
    }
}
