//! What the run tests read of a run to compare it with another (`crash.rs`, `full_disk.rs`,
//! `train.rs`): its metrics with the timing columns emptied, its summary with the timing figures
//! zeroed, the state of its checkpoint and the learner of that state as bytes.
#![allow(dead_code)] // Each test file uses part of it.

use std::path::Path;

use rrs_sim::train::{Summary, TrainState, files};
use rrs_std::checkpoint;

/// metrics.csv with the timing columns (`wall_s`, `eval_s`) emptied, checking that every row
/// is complete and the steps strictly increase.
pub fn curve(dir: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join(files::METRICS_CSV)).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let timing: Vec<usize> =
        ["wall_s", "eval_s"].iter().map(|c| header.iter().position(|h| h == c).unwrap()).collect();
    let mut previous = None;
    text.lines()
        .enumerate()
        .map(|(i, l)| {
            let mut cells: Vec<&str> = l.split(',').collect();
            assert_eq!(cells.len(), header.len(), "{l}");
            if i > 0 {
                let step: u64 = cells[0].parse().unwrap();
                assert!(previous.is_none_or(|p| step > p), "row of step {step} after {previous:?}");
                previous = Some(step);
            }
            for &t in &timing {
                cells[t] = "";
            }
            cells.join(",")
        })
        .collect()
}

/// summary.toml with the timing figures zeroed.
pub fn summary(dir: &Path) -> Summary {
    let text = std::fs::read_to_string(dir.join(files::SUMMARY)).unwrap();
    let mut s: Summary = toml::from_str(&text).unwrap();
    (s.wall_s, s.learn_steps_per_s, s.gflops_per_s) = (0.0, 0.0, 0.0);
    s
}

/// The state of the checkpoint in `dir` (at the end of a run, its final state).
pub fn checkpoint_state(dir: &Path) -> TrainState {
    checkpoint::load(dir.join(files::CHECKPOINT)).unwrap()
}

/// The learner, the replay buffer and the arm of a state, as bytes.
pub fn learner_bytes(st: &TrainState) -> Vec<u8> {
    let mut bytes = checkpoint::to_bytes(&st.agent).unwrap();
    bytes.extend(checkpoint::to_bytes(&st.buffer).unwrap());
    bytes.extend(checkpoint::to_bytes(&st.arm).unwrap());
    bytes
}
