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

/// Env steps per pass: about a second of physics each on an idle machine.
fn steps_for(task: TaskName) -> usize {
    match task {
        TaskName::Hopper => 15_000,
        TaskName::HalfCheetah => 30_000,
        TaskName::Walker2d => 8_000,
        TaskName::Ant => 6_000,
        TaskName::Humanoid => 3_000,
        TaskName::HumanoidStandup => 3_000,
    }
}

/// Passes over the actions. The Rust env and the bare loop alternate every [`CHUNK`] steps, so
/// that both see the same load on a shared machine, and each chunk's time is its fastest pass
/// (a chunk that the scheduler interrupted in one pass counts as in the others).
const ROUNDS: usize = 4;
const CHUNK: usize = 100;
const PY_ROUNDS: usize = 3;

/// An episode start: the step index after which the env reset, and the state it reset to.
type Reset = (usize, Vec<f64>, Vec<f64>);

/// The env's trajectory under `actions` from `reset(Some(0))`: where it reset, and to what.
fn schedule(env: &mut dyn Env, actions: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>, Vec<Reset>) {
    env.reset(Some(0)).unwrap();
    let start = (env.qpos().to_vec(), env.qvel().to_vec());
    let mut resets = Vec::new();
    for (i, action) in actions.iter().enumerate() {
        let step = env.step(action).unwrap();
        if step.terminated || step.truncated {
            env.reset(None).unwrap();
            resets.push((i, env.qpos().to_vec(), env.qvel().to_vec()));
        }
    }
    (start.0, start.1, resets)
}

fn restart(sim: &mut Sim, qpos: &[f64], qvel: &[f64]) {
    let data = sim.data_mut();
    data.reset();
    data.qpos_mut().copy_from_slice(qpos);
    data.qvel_mut().copy_from_slice(qvel);
    data.forward();
}

/// Seconds spent by the Rust env and by the bare physics loop on the same trajectory. They take
/// turns every [`CHUNK`] steps (first one, then the other, alternately), so that both see the
/// same load on a shared machine. The bare loop is `ctrl`, `mj_step` x frame skip, and where
/// the env reset (known from [`schedule`]): `mj_resetData`, the same state, `mj_forward`.
/// Returns each chunk's seconds, env then bare.
#[allow(clippy::type_complexity)]
fn time_pair(
    env: &mut dyn Env,
    sim: &mut Sim,
    actions: &[Vec<f64>],
    (qpos0, qvel0, resets): &(Vec<f64>, Vec<f64>, Vec<Reset>),
) -> (Vec<f64>, Vec<f64>) {
    env.reset(Some(0)).unwrap();
    restart(sim, qpos0, qvel0);
    let mut next_reset = resets.iter().peekable();
    let (mut env_s, mut bare_s) = (Vec::new(), Vec::new());
    for (c, chunk) in actions.chunks(CHUNK).enumerate() {
        let first = c * CHUNK;
        let mut run_env = || {
            let t = Instant::now();
            for action in chunk {
                let step = env.step(action).unwrap();
                black_box(step.observation);
                if step.terminated || step.truncated {
                    env.reset(None).unwrap();
                }
            }
            t.elapsed().as_secs_f64()
        };
        let mut run_bare = || {
            let t = Instant::now();
            for (i, action) in chunk.iter().enumerate() {
                sim.physics_step(action);
                if let Some((_, qpos, qvel)) = next_reset.next_if(|r| r.0 == first + i) {
                    restart(sim, qpos, qvel);
                }
            }
            black_box(sim.qpos());
            t.elapsed().as_secs_f64()
        };
        if c % 2 == 0 {
            env_s.push(run_env());
            bare_s.push(run_bare());
        } else {
            bare_s.push(run_bare());
            env_s.push(run_env());
        }
    }
    assert_eq!(env.qpos(), sim.qpos(), "the two loops left the same trajectory");
    (env_s, bare_s)
}

fn run_python(task: TaskName, steps: usize) -> Option<f64> {
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("benches/gym_speed.py");
    let out = Command::new(setup::python())
        .arg(&script)
        .arg(task.gym_id())
        .arg(steps.to_string())
        .arg(PY_ROUNDS.to_string())
        .arg(CHUNK.to_string())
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
            .map(|_| env.action_bounds().iter().map(|&(lo, hi)| rng.random_range(lo..hi)).collect())
            .collect();
        let mut sim = Sim::load(task.model_file(), task.frame_skip()).unwrap();
        let trajectory = schedule(env.as_mut(), &actions);
        let chunks = actions.len().div_ceil(CHUNK);
        let (mut env_s, mut bare_s) = (vec![f64::INFINITY; chunks], vec![f64::INFINITY; chunks]);
        for _ in 0..ROUNDS {
            let (e, b) = time_pair(env.as_mut(), &mut sim, &actions, &trajectory);
            for (best, t) in env_s.iter_mut().zip(e).chain(bare_s.iter_mut().zip(b)) {
                *best = best.min(t);
            }
        }
        let rust = steps as f64 / env_s.iter().sum::<f64>();
        let bare = steps as f64 / bare_s.iter().sum::<f64>();
        let gym = if python { run_python(task, steps) } else { None };
        let (gym_rate, vs_gym, bare_vs_gym) = match gym {
            Some(g) => {
                (format!("{g:.0}"), format!("{:.2}x", rust / g), format!("{:.2}x", bare / g))
            }
            None => ("-".into(), "-".into(), "-".into()),
        };
        println!(
            "| {task} | {rust:.0} | {bare:.0} | {:.3} | {gym_rate} | {vs_gym} | {bare_vs_gym} |",
            rust / bare
        );
    }
}
