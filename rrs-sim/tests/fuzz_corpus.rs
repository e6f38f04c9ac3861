//! The fuzz corpora of rrs-sim's loaders (run checkpoints and `config.bin`, `config.toml` and
//! `summary.toml`, sweep plans, rollout state and action files), replayed on stable through the
//! fuzz targets' own entry functions (`fuzz/entries/`): every seed, and every input fuzzing
//! found a fault with (`fuzz/regressions/`), stays a test of `cargo test`. See fuzz/README.md.
#[path = "../../fuzz/entries/plan.rs"]
mod plan_entry;
#[path = "../../fuzz/replay.rs"]
#[allow(dead_code)] // Each replay test uses part of it.
mod replay;
#[path = "../../fuzz/entries/rollout.rs"]
mod rollout_entry;
#[path = "../../fuzz/entries/sim_checkpoint.rs"]
mod sim_checkpoint_entry;
#[path = "../../fuzz/entries/sim_config.rs"]
mod sim_config_entry;

use replay::{Corpus, inputs, replay, seed_dir};

#[test]
fn sim_checkpoint_corpus_and_regressions_replay() {
    replay("sim_checkpoint", Corpus::Seeds, sim_checkpoint_entry::run);
}

/// The run checkpoints among the seeds are real ones: they load and pass resume's check, so
/// the replay reaches the part of the entry that uses a state.
#[test]
fn the_checkpoint_seeds_pass_the_check() {
    use rrs_sim::train::TrainState;
    let mut n = 0;
    for file in inputs("sim_checkpoint", Corpus::Seeds) {
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        if !name.starts_with("seed-") || name.starts_with("seed-config-") {
            continue;
        }
        let st: TrainState = rrs_std::checkpoint::load(&file).unwrap();
        let env = rrs_sim::make(st.config.task_name().unwrap()).unwrap();
        st.check(env.observation_dim(), env.action_dim()).unwrap_or_else(|e| panic!("{name}: {e}"));
        n += 1;
    }
    assert_eq!(n, 5);
}

#[test]
fn sim_config_corpus_and_regressions_replay() {
    replay("sim_config", Corpus::Seeds, sim_config_entry::run);
}

#[test]
fn plan_corpus_and_regressions_replay() {
    replay("plan", Corpus::Seeds, plan_entry::run);
}

#[test]
fn rollout_corpus_and_regressions_replay() {
    replay("rollout", Corpus::Seeds, rollout_entry::run);
}

/// Writes the seeds that come from runs rather than from the repository's files: checkpoints
/// and `config.bin` of tiny real runs (each learner, each kind of arm state), and rollout
/// inputs from real states of each task:
/// `RRS_FUZZ_WRITE_SEEDS=1 cargo test -p rrs-sim --test fuzz_corpus -- --ignored`.
#[test]
#[ignore = "writes fuzz/corpus/sim_checkpoint and fuzz/corpus/rollout"]
fn write_seeds() {
    use rrs_sim::algo::AlgoName;
    use rrs_sim::train::{self, RunOptions, Shaping, TrainConfig, files};
    use rrs_sim::{TaskName, make};
    let Some(dir) = seed_dir("sim_checkpoint") else { return };
    let runs = [
        (TaskName::Hopper, AlgoName::Td3, Shaping::RrsAuto, 0.01),
        (TaskName::Hopper, AlgoName::Sac, Shaping::RrsAutoFrozen, 0.0),
        (TaskName::Hopper, AlgoName::Ddpg, Shaping::RcValue, 0.0),
        (TaskName::HalfCheetah, AlgoName::Td3, Shaping::Affine, 0.0),
        (TaskName::Walker2d, AlgoName::Sac, Shaping::RcSimple, 0.02),
    ];
    for (task, algo, shaping, noise) in runs {
        let mut c = TrainConfig::new(task, algo);
        c.shaping = shaping;
        c.reward_noise = noise;
        (c.steps, c.start_steps, c.eval_every, c.eval_episodes) = (60, 20, 30, 1);
        (c.checkpoint_every, c.buffer_size, c.reward_std_window, c.rrs_window) = (40, 32, 8, 10);
        c.hyper.hidden = vec![4];
        c.hyper.batch = 4;
        let run = std::env::temp_dir().join(format!("rrs-fuzz-seed-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&run);
        let opts = RunOptions { quiet: true, stop_after: Some(45), ..RunOptions::default() };
        train::start(&c, &run, &opts).unwrap();
        let name = format!("{task}-{algo}-{}", shaping.to_string().replace(':', "-"));
        std::fs::copy(run.join(files::CHECKPOINT), dir.join(format!("seed-{name}"))).unwrap();
        std::fs::copy(run.join(files::CONFIG_BIN), dir.join(format!("seed-config-{name}")))
            .unwrap();
        let _ = std::fs::remove_dir_all(&run);
    }

    let dir = seed_dir("rollout").unwrap();
    let join = |v: &[f64]| v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(",");
    for (ti, task) in TaskName::ALL.into_iter().enumerate() {
        let mut env = make(task).unwrap();
        env.reset(Some(ti as u64)).unwrap();
        let state = format!("{}\n{}\n", join(env.qpos()), join(env.qvel()));
        let dim = env.action_dim();
        let actions: Vec<String> = (0..5)
            .map(|i| {
                join(&(0..dim).map(|j| ((i * dim + j) as f64 * 0.37).sin()).collect::<Vec<_>>())
            })
            .collect();
        let t = ti as u8;
        let write = |name: &str, mode: u8, body: &str| {
            let mut bytes = vec![t, mode, 3];
            bytes.extend(body.as_bytes());
            std::fs::write(dir.join(format!("seed-{task}-{name}")), bytes).unwrap();
        };
        write("state-actions", 3, &format!("{state}%%\n{}\n", actions.join("\n")));
        write("state-random", 1, &state);
        write("reset-actions", 2, &format!("%%\n{}\n", actions.join("\n")));
    }
}
