//! Fuzz entry of `rrs-sim rollout`'s state and action files ([`rrs_sim::rollout`]): parsed,
//! then run on the task; shared by `fuzz_targets/rollout.rs` (libFuzzer) and rrs-sim's
//! `tests/fuzz_corpus.rs` (stable replay).
//!
//! Input: byte 0 picks the task (modulo 6), byte 1 the mode (bit 0: a state file, else a
//! seeded reset with seed byte 2; bit 1: an action file, else at most 1 + byte 2 % 32 random
//! steps); the rest is UTF-8 text, the state file, then a line `%%`, then the action file (at
//! most its first 64 actions are run, so that an input stays quick). Property: the rows parse
//! or the error names the file and the line; the rollout prints a header and one line per step
//! of as many cells, every value a finite number, or ends with an error with a message; never
//! a panic.
use std::cell::RefCell;

use rrs_sim::rollout::{self, Actions, Start};
use rrs_sim::{Env, TaskName, make};

thread_local! {
    /// One environment per task, made once (a rollout starts with a reset of its own).
    static ENVS: RefCell<Vec<Option<Box<dyn Env>>>> = RefCell::new((0..6).map(|_| None).collect());
}

/// Runs one input; panics when the property is broken.
pub fn run(data: &[u8]) {
    let [task, mode, seed, rest @ ..] = data else { return };
    let Ok(text) = std::str::from_utf8(rest) else { return };
    let ti = usize::from(*task) % TaskName::ALL.len();
    let (state_text, actions_text) = text.split_once("\n%%\n").unwrap_or((text, ""));
    let parse = |text: &str, name: &str| match rollout::parse_rows(text, name) {
        Ok(rows) => Some(rows),
        Err(e) => {
            assert!(e.starts_with(&format!("{name}:")) && e.contains("is not a number"), "{e}");
            None
        }
    };
    let start = if mode & 1 == 1 {
        let Some(rows) = parse(state_text, "state.csv") else { return };
        Start::State(rows, "state.csv".into())
    } else {
        Start::Seed(u64::from(*seed))
    };
    let actions = if mode & 2 == 2 {
        let Some(mut rows) = parse(actions_text, "actions.csv") else { return };
        rows.truncate(64);
        Actions::Given(rows, "actions.csv".into())
    } else {
        Actions::Random { seed: u64::from(*seed), steps: Some(1 + usize::from(*seed) % 32) }
    };
    ENVS.with(|envs| {
        let mut envs = envs.borrow_mut();
        let env = envs[ti].get_or_insert_with(|| {
            let env: Box<dyn Env> = make(TaskName::ALL[ti]).expect("the tasks are set up");
            env
        });
        let mut out = Vec::new();
        match rollout::run(TaskName::ALL[ti], env.as_mut(), &start, &actions, &mut out) {
            Ok(()) => check_output(&out),
            Err(e) => assert!(!e.is_empty()),
        }
    });
}

fn check_output(out: &[u8]) {
    let text = std::str::from_utf8(out).expect("the output is UTF-8");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    assert_eq!(header[..2], ["step", "reward"]);
    for (i, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), header.len(), "line {i}: {line}");
        assert_eq!(cells[0], i.to_string());
        for cell in &cells[1..] {
            let v: f64 = cell.parse().unwrap_or_else(|_| panic!("line {i}: {cell:?}"));
            assert!(v.is_finite(), "line {i}: a non-finite value printed: {line}");
        }
    }
}
