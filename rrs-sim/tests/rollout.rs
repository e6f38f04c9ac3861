//! The `rrs-sim rollout` command: its output is the library's, and its errors are clear.
use std::path::PathBuf;
use std::process::{Command, Output};

use rrs_sim::{TaskName, make};

fn rrs_sim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rrs-sim"))
        .args(args)
        .current_dir(env!("CARGO_TARGET_TMPDIR"))
        .output()
        .unwrap()
}

fn tmp(name: &str, text: &str) -> String {
    let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_owned()
}

#[test]
fn rollout_prints_what_the_library_computes() {
    let mut env = make(TaskName::Walker2d).unwrap();
    env.reset(Some(5)).unwrap();
    let (qpos, qvel) = (env.qpos().to_vec(), env.qvel().to_vec());
    let join = |v: &[f64]| v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(",");
    let actions: Vec<Vec<f64>> =
        (0..5).map(|i| (0..6).map(|j| ((i * 6 + j) as f64 * 0.37).sin()).collect()).collect();
    let state = tmp("rollout-state.csv", &format!("{}\n{}\n", join(&qpos), join(&qvel)));
    let lines: Vec<String> = actions.iter().map(|a| join(a)).collect();
    let actions_file = tmp("rollout-actions.csv", &(lines.join("\n") + "\n"));

    let out =
        rrs_sim(&["rollout", "--task", "Walker2d", "--state", &state, "--actions", &actions_file]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let mut rows = text.lines();
    let header = rows.next().unwrap();
    assert!(header.starts_with(
        "step,reward,reward_forward,reward_ctrl,reward_survive,terminated,truncated,obs_0"
    ));

    env.reset_to_state(&qpos, &qvel).unwrap();
    for (i, action) in actions.iter().enumerate() {
        let step = env.step(action).unwrap();
        let mut expected = format!("{i},{:?}", step.reward);
        for v in step.reward_terms {
            expected += &format!(",{v:?}");
        }
        expected += &format!(",{},{}", u8::from(step.terminated), u8::from(step.truncated));
        for v in step.observation {
            expected += &format!(",{v:?}");
        }
        assert_eq!(rows.next().unwrap(), expected, "step {i}");
    }
    assert!(rows.next().is_none());
}

#[test]
fn rollout_with_random_actions_is_seeded() {
    let a = rrs_sim(&["rollout", "--task", "ant", "--seed", "3", "--steps", "4"]);
    let b = rrs_sim(&["rollout", "--task", "Ant-v5", "--seed", "3", "--steps", "4"]);
    let c = rrs_sim(&["rollout", "--task", "Ant", "--seed", "4", "--steps", "4"]);
    assert!(a.status.success());
    assert_eq!(a.stdout, b.stdout);
    assert_ne!(a.stdout, c.stdout);
    assert_eq!(String::from_utf8(a.stdout).unwrap().lines().count(), 5);
}

#[test]
fn unknown_task_lists_the_valid_ones() {
    let out = rrs_sim(&["rollout", "--task", "Swimmer"]);
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    for task in TaskName::ALL {
        assert!(err.contains(task.name()), "{err}");
    }
}

#[test]
fn bad_files_are_clear_errors() {
    let out = rrs_sim(&["rollout", "--task", "Hopper", "--state", "/no/such/file"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read /no/such/file"));

    let state = tmp("bad-state.csv", "0,1.25,0,0,0,0\n0,0,x,0,0,0\n");
    let out = rrs_sim(&["rollout", "--task", "Hopper", "--state", &state]);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success() && err.contains(":2: \"x\" is not a number"), "{err}");

    let state = tmp("short-state.csv", "0,1.25,0,0,0\n0,0,0,0,0,0\n");
    let out = rrs_sim(&["rollout", "--task", "Hopper", "--state", &state]);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success() && err.contains("qpos has length 5"), "{err}");

    let actions = tmp("bad-actions.csv", "0,0,0\n0,0\n");
    let out = rrs_sim(&["rollout", "--task", "Hopper", "--actions", &actions]);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success() && err.contains("action 2 has 2 values"), "{err}");
}
