//! Fuzz entry of rrs-sim's checkpoint loaders: `checkpoint.bin` (a whole run,
//! [`TrainState`], loaded and checked by `train --resume` as [`TrainState::check`]) and
//! `config.bin` ([`TrainConfig`]); shared by `fuzz_targets/sim_checkpoint.rs` (libFuzzer) and
//! rrs-sim's `tests/fuzz_corpus.rs` (stable replay).
//!
//! Each input is loaded as it is and with the header's length and CRC-32 set to the payload's
//! (so that mutations reach the decoder). Property: a value or an error with a message, never a
//! panic, an abort or a huge allocation (`-malloc_limit_mb=256`); a state that passes the
//! check is usable: its learner acts and takes a gradient step on a batch of its buffer shaped
//! by its arm, its summary is written, and it saves to bytes that load back the same.
use std::sync::OnceLock;

use rrs_sim::algo::UpdateStats;
use rrs_sim::train::{Summary, TrainConfig, TrainState};
use rrs_sim::{TaskName, make};
use rrs_std::Batch;
use rrs_std::checkpoint;

#[path = "header.rs"]
mod header;

/// Runs one input; panics when the property is broken.
pub fn run(data: &[u8]) {
    each_type(data);
    if let Some(fixed) = header::with_payload_header(data) {
        each_type(&fixed);
    }
}

/// Observation and action dimensions of each task, from the tasks themselves (once).
fn dims(task: TaskName) -> (usize, usize) {
    static DIMS: OnceLock<Vec<(usize, usize)>> = OnceLock::new();
    let all = DIMS.get_or_init(|| {
        TaskName::ALL
            .iter()
            .map(|&t| {
                let env = make(t).expect("the tasks are set up");
                (env.observation_dim(), env.action_dim())
            })
            .collect()
    });
    all[TaskName::ALL.iter().position(|&t| t == task).unwrap()]
}

fn each_type(bytes: &[u8]) {
    match checkpoint::from_bytes::<TrainConfig>(bytes) {
        Ok(config) => {
            if let Err(e) = config.validate() {
                assert!(!e.is_empty());
            }
            let again = checkpoint::to_bytes(&config).expect("a loaded configuration encodes");
            let config2: TrainConfig = checkpoint::from_bytes(&again).expect("and loads");
            assert_eq!(checkpoint::to_bytes(&config2).unwrap(), again);
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
    match checkpoint::from_bytes::<TrainState>(bytes) {
        Ok(state) => {
            let Ok(task) = state.config.task_name() else { return };
            let (obs_dim, act_dim) = dims(task);
            match state.check(obs_dim, act_dim) {
                Ok(()) => use_state(state, obs_dim, act_dim),
                Err(e) => assert!(!e.is_empty()),
            }
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
}

fn use_state(mut st: TrainState, obs_dim: usize, act_dim: usize) {
    let again = checkpoint::to_bytes(&st).expect("a loaded state encodes");
    let st2: TrainState = checkpoint::from_bytes(&again).expect("a saved state loads");
    assert_eq!(checkpoint::to_bytes(&st2).unwrap(), again, "round trip");
    st2.check(obs_dim, act_dim).expect("a saved state passes the check again");

    let obs = vec![0.25f32; obs_dim];
    let mut action = vec![0.0f32; act_dim];
    st.agent.act(&obs, false, &mut action);
    st.agent.act(&obs, true, &mut action);
    // One step of the training loop's update, when it is small enough to be quick here.
    let h = &st.config.hyper;
    let width = h.hidden.iter().copied().max().unwrap_or(0).max(obs_dim + act_dim);
    let small = h.batch <= 64 && width <= 64 && h.hidden.len() <= 4;
    if small && !st.buffer.is_empty() {
        let mut batch = Batch::new(h.batch, obs_dim, act_dim);
        st.buffer.sample(&mut batch).expect("a non-empty buffer samples");
        let mut rewards = batch.rewards.clone();
        if st.arm.awaits_switch() {
            st.arm.switch(st.buffer.stats()).expect("a non-empty buffer switches");
        }
        if st.arm.shape_batch(st.buffer.stats(), &mut rewards).is_ok() {
            let last = st
                .last_update
                .unwrap_or(UpdateStats { actor_loss: f32::NAN, ..Default::default() });
            st.last_update = Some(st.agent.update(&batch, &rewards, &last));
        }
    }
    let _ = Summary::of(&st, st.wall_s).to_toml();
}
