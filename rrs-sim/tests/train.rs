//! The training loop end to end, on tiny networks and a few hundred steps: every algorithm x
//! shaping arm on every task, same seed -> same numbers, resume -> the uninterrupted run,
//! and clear errors for bad flags. (Long training is in benches/ and scripts, never here.) The
//! arms' own figures (affine, frozen statistics, metrics columns) are in tests/arms.rs.
use std::path::{Path, PathBuf};
use std::process::Command;

use rrs_sim::TaskName;
use rrs_sim::algo::AlgoName;
use rrs_sim::train::{self, Outcome, RunOptions, Shaping, TrainConfig, files};

mod common;
use common::checkpoint_state;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rrs-sim-train-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn tiny(task: TaskName, algo: AlgoName, shaping: Shaping, steps: u64) -> TrainConfig {
    let mut c = TrainConfig::new(task, algo);
    c.shaping = shaping;
    c.steps = steps;
    c.start_steps = steps / 2;
    c.eval_every = steps;
    c.eval_episodes = 1;
    c.buffer_size = 10_000;
    c.reward_std_window = 50;
    c.rrs_window = 20;
    c.hyper.hidden = vec![16, 16];
    c.hyper.batch = 16;
    c
}

fn quiet() -> RunOptions {
    RunOptions { quiet: true, ..RunOptions::default() }
}

/// metrics.csv without the timing columns (`wall_s`, `eval_s`), found by name.
fn curve(dir: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join(files::METRICS_CSV)).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let timing: Vec<usize> =
        ["wall_s", "eval_s"].iter().map(|c| header.iter().position(|h| h == c).unwrap()).collect();
    text.lines()
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            assert_eq!(cells.len(), header.len(), "{l}");
            let kept: Vec<&str> = cells
                .iter()
                .enumerate()
                .filter(|(i, _)| !timing.contains(i))
                .map(|(_, c)| *c)
                .collect();
            kept.join(",")
        })
        .collect()
}

/// The learner, the replay buffer and the arm of the final checkpoint, as bytes.
fn learner_bytes(dir: &Path) -> Vec<u8> {
    common::learner_bytes(&checkpoint_state(dir))
}

const VARIANTS: [Shaping; 10] = [
    Shaping::None,
    Shaping::RcSimple,
    Shaping::RcValue,
    Shaping::CenterBuffer,
    Shaping::Nrs,
    Shaping::Affine,
    Shaping::RrsFixed(0.5),
    Shaping::RrsAuto,
    Shaping::RrsFixedFrozen(1.0),
    Shaping::RrsAutoFrozen,
];

#[test]
fn every_algorithm_and_variant_runs_on_every_task() {
    // Every arm with every learner on Hopper; on the other tasks, each arm with one learner in
    // three (in turn), so that each (task, arm) and each (task, learner) pair still runs.
    for (ti, task) in TaskName::ALL.into_iter().enumerate() {
        for (ai, algo) in AlgoName::ALL.into_iter().enumerate() {
            for (i, shaping) in VARIANTS.into_iter().enumerate() {
                if task != TaskName::Hopper && (i + ai + ti) % 3 != 0 {
                    continue;
                }
                let dir = tmp(&format!("smoke-{task}-{algo}-{i}"));
                let mut c = tiny(task, algo, shaping, 80);
                // Noisy rewards on one variant per pair.
                if shaping == Shaping::RrsAuto {
                    c.reward_noise = 0.01;
                }
                let out = train::start(&c, &dir, &quiet())
                    .unwrap_or_else(|e| panic!("{task} {algo} {shaping}: {e}"));
                let Outcome::Finished(summary) = out else { panic!("{task} {algo}: not finished") };
                assert_eq!(summary.steps, 80);
                assert!(summary.final_eval_mean.is_finite(), "{task} {algo} {shaping}");
                assert_eq!(summary.alpha.is_some(), shaping.has_alpha());
                assert_eq!(summary.rbar.is_some(), shaping.is_centering());
                assert_eq!(summary.affine_a.is_some(), shaping == Shaping::Affine);
                for f in [files::CONFIG, files::METRICS_CSV, files::CHECKPOINT, files::SUMMARY] {
                    assert!(dir.join(f).exists(), "{task} {algo} {shaping}: no {f}");
                }
                assert_eq!(curve(&dir).len(), 3, "header, step 0 and the end");
                let _ = std::fs::remove_dir_all(&dir);
            }
        }
    }
}

#[test]
fn same_seed_same_numbers_other_seed_other_numbers() {
    for (algo, shaping) in AlgoName::ALL
        .into_iter()
        .flat_map(|a| [(a, Shaping::RrsAuto), (a, Shaping::RcValue), (a, Shaping::Affine)])
    {
        let mut c = tiny(TaskName::Hopper, algo, shaping, 300);
        c.eval_every = 100;
        let (a, b, other) = (
            tmp(&format!("det-a-{algo}")),
            tmp(&format!("det-b-{algo}")),
            tmp(&format!("det-c-{algo}")),
        );
        train::start(&c, &a, &quiet()).unwrap();
        train::start(&c, &b, &quiet()).unwrap();
        let mut c2 = c.clone();
        c2.seed = 1;
        train::start(&c2, &other, &quiet()).unwrap();
        assert_eq!(curve(&a), curve(&b), "{algo} {shaping}");
        assert!(learner_bytes(&a) == learner_bytes(&b), "{algo} {shaping}: the learners differ");
        assert!(learner_bytes(&a) != learner_bytes(&other), "{algo}: the seed changed nothing");
        for d in [a, b, other] {
            let _ = std::fs::remove_dir_all(d);
        }
    }
}

#[test]
fn a_resumed_run_equals_an_uninterrupted_one() {
    for algo in AlgoName::ALL {
        // The frozen arm: its switch (step 100) is before the stop, its state in the checkpoint.
        let shaping = if algo == AlgoName::Sac { Shaping::RrsAutoFrozen } else { Shaping::RcValue };
        let mut c = tiny(TaskName::Hopper, algo, shaping, 400);
        c.start_steps = 100;
        c.eval_every = 100;
        c.checkpoint_every = 150;
        c.reward_noise = 0.01;
        let whole = tmp(&format!("whole-{algo}"));
        train::start(&c, &whole, &quiet()).unwrap();

        let parts = tmp(&format!("parts-{algo}"));
        let stop = RunOptions { stop_after: Some(220), ..quiet() };
        let Outcome::Stopped(at) = train::start(&c, &parts, &stop).unwrap() else {
            panic!("{algo}: did not stop")
        };
        assert!((220..400).contains(&at), "{algo}: stopped at {at}");
        assert!(!parts.join(files::SUMMARY).exists());
        // A killed process may have written rows past its checkpoint: resume drops them.
        let csv = parts.join(files::METRICS_CSV);
        let mut text = std::fs::read_to_string(&csv).unwrap();
        text.push_str("399,1.0,0.0,,0.0,0.0,,,,,,,,,,,,\n");
        std::fs::write(&csv, text).unwrap();
        let Outcome::Finished(_) = train::resume(&parts, &quiet()).unwrap() else {
            panic!("{algo}: resume did not finish")
        };
        assert_eq!(curve(&whole), curve(&parts), "{algo}");
        assert!(learner_bytes(&whole) == learner_bytes(&parts), "{algo}: the learners differ");
        for d in [whole, parts] {
            let _ = std::fs::remove_dir_all(d);
        }
    }
}

#[test]
fn resume_before_the_first_checkpoint_starts_over_and_a_used_folder_is_refused() {
    let c = tiny(TaskName::Hopper, AlgoName::Td3, Shaping::None, 100);
    let dir = tmp("fresh-resume");
    let stop = RunOptions { stop_after: Some(0), ..quiet() };
    assert_eq!(train::start(&c, &dir, &stop).unwrap(), Outcome::Stopped(0));
    std::fs::remove_file(dir.join(files::CHECKPOINT)).unwrap();
    assert!(matches!(train::resume(&dir, &quiet()).unwrap(), Outcome::Finished(_)));
    let err = train::start(&c, &dir, &quiet()).unwrap_err();
    assert!(err.contains("--resume"), "{err}");
    let _ = std::fs::remove_dir_all(dir);
}

fn rrs_sim(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_rrs-sim")).args(args).output().unwrap();
    (out.status.success(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn bad_flags_give_errors_that_list_the_valid_values() {
    let dir = tmp("flags");
    let d = dir.to_str().unwrap();
    let (ok, err) = rrs_sim(&["train", "--task", "cartpole", "--out", d]);
    assert!(!ok && err.contains("Hopper") && err.contains("HumanoidStandup"), "{err}");
    let (ok, err) = rrs_sim(&["train", "--task", "hopper", "--algo", "ppo", "--out", d]);
    assert!(!ok && err.contains("td3, sac, ddpg"), "{err}");
    let (ok, err) = rrs_sim(&["train", "--task", "hopper", "--shaping", "rrs:fast", "--out", d]);
    assert!(!ok && err.contains("rrs:auto") && err.contains("nrs"), "{err}");
    let (ok, err) = rrs_sim(&["train", "--task", "hopper", "--shaping", "rrs:-1", "--out", d]);
    assert!(!ok && err.contains("above 0"), "{err}");
    // The old `rc` is refused with the names to use instead.
    let (ok, err) = rrs_sim(&["train", "--task", "hopper", "--shaping", "rc", "--out", d]);
    assert!(!ok && err.contains("rc:simple") && err.contains("center:buffer"), "{err}");
    let (ok, err) = rrs_sim(&["train", "--task", "hopper", "--ddpg-pre2021", "--out", d]);
    assert!(!ok && err.contains("--algo ddpg"), "{err}");
    let (ok, err) = rrs_sim(&["train", "--task", "hopper", "--stepz", "5", "--out", d]);
    assert!(!ok && err.contains("--stepz"), "{err}");
    let (ok, err) = rrs_sim(&["train", "--task", "hopper"]);
    assert!(!ok && err.contains("--out"), "{err}");
    let (ok, err) = rrs_sim(&["train", "--resume", d]);
    assert!(!ok && err.contains("holds no run"), "{err}");
}

#[test]
fn the_command_line_trains_and_resumes() {
    let dir = tmp("cli");
    let d = dir.to_str().unwrap();
    let common = [
        "--steps",
        "120",
        "--start-steps",
        "60",
        "--eval-every",
        "60",
        "--eval-episodes",
        "1",
        "--hidden",
        "8,8",
        "--batch-size",
        "8",
        "--buffer-size",
        "500",
        "--quiet",
    ];
    let mut args =
        vec!["train", "--task", "Hopper-v5", "--algo", "sac", "--shaping", "rrs:auto", "--out", d];
    args.extend(common);
    let (ok, err) = rrs_sim(&args);
    assert!(ok, "{err}");
    let config = std::fs::read_to_string(dir.join(files::CONFIG)).unwrap();
    assert!(config.contains("algo = \"sac\"") && config.contains("hidden = [8, 8]"), "{config}");
    let summary = std::fs::read_to_string(dir.join(files::SUMMARY)).unwrap();
    assert!(summary.contains("steps = 120") && summary.contains("alpha = "), "{summary}");
    // Issue 19: where it ran (output only: the run's id and configuration do not have it).
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap();
    assert!(summary.contains(&format!("host = \"{}\"", host.trim())), "{summary}");
    let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap();
    let model = cpuinfo.lines().find(|l| l.starts_with("model name")).unwrap();
    let model = model.split_once(':').unwrap().1.trim();
    assert!(summary.contains(&format!("cpu = \"{model}\"")), "{summary}");
    assert!(!config.contains(model), "{config}");
    // Resuming a finished run does nothing more and succeeds.
    let (ok, err) = rrs_sim(&["train", "--resume", d, "--quiet"]);
    assert!(ok, "{err}");
    let _ = std::fs::remove_dir_all(dir);
}

/// Whether the run in `dir` has written its first evaluation (step 0): it is past its set-up,
/// in its first episodes.
fn evaluated_once(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join(files::METRICS_CSV)).is_ok_and(|t| t.lines().count() >= 2)
}

#[test]
fn ctrl_c_stops_at_the_end_of_the_episode_with_a_checkpoint() {
    let dir = tmp("sigint");
    let d = dir.to_str().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_rrs-sim"))
        .args(["train", "--task", "hopper", "--steps", "1000000", "--start-steps", "100"])
        .args(["--eval-every", "1000000", "--hidden", "8,8", "--batch-size", "8"])
        .args(["--buffer-size", "5000", "--quiet", "--out", d])
        .spawn()
        .unwrap();
    // Wait until it runs (its config is written first), then interrupt it.
    let t0 = std::time::Instant::now();
    while !evaluated_once(&dir) && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(700));
    let sent = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(sent.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "exit status after Ctrl-C");
    let st = checkpoint_state(&dir);
    assert!(st.step > 0 && st.step < 1_000_000, "checkpoint at step {}", st.step);
    assert!(!dir.join(files::SUMMARY).exists());
    let _ = std::fs::remove_dir_all(dir);
}

/// Issue 19: at a Slurm time limit, `scancel` or a preemption the training process gets
/// SIGTERM twice (from Slurm, and passed on by its array task); it used to read the second as
/// "quit now" and exit without a checkpoint. And a second writer (`train --resume` on the
/// folder of a live run) was accepted.
#[test]
fn sigterm_twice_is_one_clean_stop_and_a_second_writer_is_refused() {
    let dir = tmp("sigterm");
    let d = dir.to_str().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_rrs-sim"))
        .args(["train", "--task", "hopper", "--steps", "1000000", "--start-steps", "100"])
        .args(["--eval-every", "1000000", "--hidden", "8,8", "--batch-size", "8"])
        .args(["--buffer-size", "5000", "--quiet", "--out", d])
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while !dir.join(files::CONFIG_BIN).exists() && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let (ok, out) = rrs_sim(&["train", "--resume", d, "--quiet"]);
    assert!(!ok && out.contains("is being written by process"), "{out}");
    assert!(out.contains(&child.id().to_string()) && out.contains("run.lock"), "{out}");
    while !evaluated_once(&dir) && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(700));
    for _ in 0..2 {
        let sent = Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
        assert!(sent.success());
    }
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "exit status after two SIGTERMs");
    let st = checkpoint_state(&dir);
    assert!(st.step > 0 && st.step < 1_000_000, "checkpoint at step {}", st.step);
    // The lock went with its writer.
    assert!(!dir.join("run.lock").exists());
    let _ = std::fs::remove_dir_all(dir);
}
