//! Parity with Gymnasium, the oracle: for each task, Gymnasium's Python environment (through
//! `tests/parity.py`, run with the venv's python from `bash scripts/setup`) and the Rust
//! environment start from the same states and get the same 1,000 actions (some out of bounds);
//! every observation, reward, reward term, terminated and truncated flag must agree within 1e-9
//! (max abs). Episodes that end start again from the next known state, on both sides.
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use rrs_sim::{Env, SETUP_FIX, TaskName, make, setup};

const STEPS: usize = 1000;
const TOLERANCE: f64 = 1e-9;
const STATES: u64 = 8;

/// The known start states: Rust resets with seeds 0..STATES, a few of them kicked so that the
/// task terminates within the run (the ant rarely falls under random actions, so it jumps).
fn start_states(env: &mut dyn Env) -> Vec<(Vec<f64>, Vec<f64>)> {
    (0..STATES)
        .map(|k| {
            env.reset(Some(k)).unwrap();
            let (qpos, mut qvel) = (env.qpos().to_vec(), env.qvel().to_vec());
            if env.task() == TaskName::Ant && k % 2 == 1 {
                qvel[2] += 4.0;
            }
            (qpos, qvel)
        })
        .collect()
}

/// Uniform random actions over 1.2 times the bounds, so that some are out of bounds: neither
/// side clips them (MuJoCo clamps the controls; the control costs use the actions as given).
fn actions(env: &dyn Env, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = Pcg64::seed_from_u64(seed);
    (0..STEPS)
        .map(|_| {
            env.action_bounds().iter().map(|&(lo, hi)| 1.2 * rng.random_range(lo..hi)).collect()
        })
        .collect()
}

fn write_rows<'a>(path: &Path, rows: impl Iterator<Item = &'a [f64]>) {
    let mut text = String::new();
    for row in rows {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:?}")).collect();
        writeln!(text, "{}", cells.join(",")).unwrap();
    }
    std::fs::write(path, text).unwrap();
}

/// One output line: `reset` or `step`, then numbers (flags as 0/1).
#[derive(Debug)]
struct Line {
    kind: String,
    values: Vec<f64>,
}

fn parse(text: &str) -> Vec<Line> {
    text.lines()
        .map(|line| {
            let mut cells = line.split(',');
            let kind = cells.next().unwrap().to_owned();
            let values = cells
                .map(|c| c.parse().unwrap_or_else(|_| panic!("bad number {c:?} in {line:?}")))
                .collect();
            Line { kind, values }
        })
        .collect()
}

fn run_python(task: TaskName, states: &Path, actions: &Path, terms: &[&str]) -> String {
    let python = setup::python();
    assert!(python.exists(), "the Python venv {} is missing: {SETUP_FIX}", python.display());
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/parity.py");
    let out = Command::new(&python)
        .arg(&script)
        .arg(task.gym_id())
        .arg(states)
        .arg(actions)
        .arg(terms.join(","))
        // MuJoCo writes MUJOCO_LOG.TXT into the working directory when it warns.
        .current_dir(env!("CARGO_TARGET_TMPDIR"))
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}: {SETUP_FIX}", python.display()));
    assert!(
        out.status.success(),
        "{} failed ({}):\n{}",
        script.display(),
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// The Rust side, in the same format as parity.py.
fn run_rust(env: &mut dyn Env, states: &[(Vec<f64>, Vec<f64>)], actions: &[Vec<f64>]) -> Vec<Line> {
    let mut lines = Vec::new();
    let mut episode = 0;
    let start = |env: &mut dyn Env, episode: usize, lines: &mut Vec<Line>| {
        let (qpos, qvel) = &states[episode % states.len()];
        let obs = env.reset_to_state(qpos, qvel).unwrap();
        let mut values = vec![episode as f64];
        values.extend_from_slice(obs);
        lines.push(Line { kind: "reset".into(), values });
    };
    start(env, episode, &mut lines);
    for (i, action) in actions.iter().enumerate() {
        let step = env.step(action).unwrap();
        let mut values = vec![i as f64, step.reward];
        values.extend_from_slice(step.reward_terms);
        values.push(f64::from(u8::from(step.terminated)));
        values.push(f64::from(u8::from(step.truncated)));
        values.extend_from_slice(step.observation);
        let done = step.terminated || step.truncated;
        lines.push(Line { kind: "step".into(), values });
        if done {
            episode += 1;
            start(env, episode, &mut lines);
        }
    }
    lines
}

fn parity(task: TaskName) {
    let mut env = make(task).unwrap();
    let states = start_states(env.as_mut());
    let actions = actions(env.as_ref(), 7);
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let states_path = dir.join(format!("parity-{task}-states.csv"));
    let actions_path = dir.join(format!("parity-{task}-actions.csv"));
    write_rows(&states_path, states.iter().flat_map(|(q, v)| [q.as_slice(), v.as_slice()]));
    write_rows(&actions_path, actions.iter().map(Vec::as_slice));

    let gym = parse(&run_python(task, &states_path, &actions_path, env.reward_terms()));
    let rust = run_rust(env.as_mut(), &states, &actions);

    assert_eq!(gym.len(), rust.len(), "{task}: line counts differ");
    let n_terms = env.reward_terms().len();
    let (mut max_diff, mut terminations, mut truncations) = (0.0_f64, 0, 0);
    for (g, r) in gym.iter().zip(&rust) {
        assert_eq!(g.kind, r.kind, "{task}: {g:?} vs {r:?}");
        assert_eq!(g.values.len(), r.values.len(), "{task}: lengths of {g:?} vs {r:?}");
        if g.kind == "step" {
            let flags = 2 + n_terms;
            assert_eq!(
                g.values[flags..flags + 2],
                r.values[flags..flags + 2],
                "{task}: terminated/truncated differ at step {}",
                g.values[0]
            );
            terminations += usize::from(r.values[flags] == 1.0);
            truncations += usize::from(r.values[flags + 1] == 1.0);
        }
        for (a, b) in g.values.iter().zip(&r.values) {
            let d = (a - b).abs();
            assert!(
                d < TOLERANCE,
                "{task}: {} line {} differs by {d:e} ({a} vs {b})",
                g.kind,
                g.values[0]
            );
            max_diff = max_diff.max(d);
        }
    }
    let terminates = !matches!(task, TaskName::HalfCheetah | TaskName::HumanoidStandup);
    if terminates {
        assert!(terminations > 0, "{task}: the run crossed no termination");
    } else {
        assert_eq!(truncations, STEPS / 1000, "{task}: truncation at 1000 steps");
    }
    eprintln!(
        "{task}: {STEPS} steps, {terminations} terminations, {truncations} truncations, \
         max abs difference {max_diff:e}"
    );
}

#[test]
fn parity_hopper() {
    parity(TaskName::Hopper);
}

#[test]
fn parity_half_cheetah() {
    parity(TaskName::HalfCheetah);
}

#[test]
fn parity_walker2d() {
    parity(TaskName::Walker2d);
}

#[test]
fn parity_ant() {
    parity(TaskName::Ant);
}

#[test]
fn parity_humanoid() {
    parity(TaskName::Humanoid);
}

#[test]
fn parity_humanoid_standup() {
    parity(TaskName::HumanoidStandup);
}
