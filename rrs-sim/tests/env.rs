//! The environment contract: sizes, bounds, seeding, input errors, instability, truncation.
use rrs_sim::tasks::MAX_EPISODE_STEPS;
use rrs_sim::{SimError, TaskName, make};

/// (task, observation, action, nq, nv, |action bound|, reward terms) as Gymnasium v5 reports.
const SIZES: [(TaskName, usize, usize, usize, usize, f64, usize); 6] = [
    (TaskName::Hopper, 11, 3, 6, 6, 1.0, 3),
    (TaskName::HalfCheetah, 17, 6, 9, 9, 1.0, 2),
    (TaskName::Walker2d, 17, 6, 9, 9, 1.0, 3),
    (TaskName::Ant, 105, 8, 15, 14, 1.0, 4),
    (TaskName::Humanoid, 348, 17, 24, 23, 0.4, 4),
    (TaskName::HumanoidStandup, 348, 17, 24, 23, 0.4, 3),
];

#[test]
fn sizes_and_bounds_are_gymnasiums() {
    for (task, obs, act, nq, nv, bound, terms) in SIZES {
        let mut env = make(task).unwrap();
        assert_eq!(env.task(), task);
        assert_eq!(env.observation_dim(), obs, "{task}");
        assert_eq!(env.reset(Some(0)).unwrap().len(), obs, "{task}");
        assert_eq!(env.action_dim(), act, "{task}");
        assert_eq!(task.spaces(), (obs, act), "{task}");
        assert_eq!((env.nq(), env.nv()), (nq, nv), "{task}");
        assert_eq!(env.reward_terms().len(), terms, "{task}");
        assert!(env.action_bounds().iter().all(|&b| b == (-bound, bound)), "{task}");
        let step = env.step(&vec![0.0; act]).unwrap();
        assert_eq!(step.observation.len(), obs, "{task}");
        assert_eq!(step.reward_terms.len(), terms, "{task}");
    }
}

#[test]
fn task_names_parse() {
    for task in TaskName::ALL {
        assert_eq!(task.name().parse::<TaskName>().unwrap(), task);
        assert_eq!(task.gym_id().to_lowercase().parse::<TaskName>().unwrap(), task);
    }
    let err = "Swimmer".parse::<TaskName>().unwrap_err();
    assert_eq!(err, SimError::UnknownTask("Swimmer".into()));
    let msg = err.to_string();
    assert!(msg.contains("Hopper") && msg.contains("HumanoidStandup"), "{msg}");
}

#[test]
fn same_seed_same_start_other_seed_other_start() {
    let mut env = make(TaskName::Hopper).unwrap();
    let a = env.reset(Some(3)).unwrap().to_vec();
    let b = env.reset(Some(3)).unwrap().to_vec();
    let c = env.reset(Some(4)).unwrap().to_vec();
    let d = env.reset(None).unwrap().to_vec();
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert_ne!(c, d);
}

#[test]
fn reset_noise_stays_in_scale() {
    // Hopper: U(-0.005, 0.005) on qpos and qvel around qpos0 = (0, 1.25, 0, ...), qvel0 = 0.
    let mut env = make(TaskName::Hopper).unwrap();
    for seed in 0..20 {
        env.reset(Some(seed)).unwrap();
        let qpos0 = [0.0, 1.25, 0.0, 0.0, 0.0, 0.0];
        for (q, q0) in env.qpos().iter().zip(qpos0) {
            assert!((q - q0).abs() <= 0.005);
        }
        assert!(env.qvel().iter().all(|v| v.abs() <= 0.005));
    }
}

#[test]
fn bad_actions_are_errors_and_step_nothing() {
    let mut env = make(TaskName::Walker2d).unwrap();
    assert_eq!(env.step(&[0.0; 6]).unwrap_err(), SimError::NeedsReset);
    env.reset(Some(0)).unwrap();
    let before = env.qpos().to_vec();
    assert_eq!(
        env.step(&[0.0; 5]).unwrap_err(),
        SimError::Length { what: "action", expected: 6, got: 5 }
    );
    let mut nan = [0.0; 6];
    nan[2] = f64::NAN;
    assert!(matches!(
        env.step(&nan).unwrap_err(),
        SimError::NotFinite { what: "action", index: 2, .. }
    ));
    let mut inf = [0.0; 6];
    inf[0] = f64::INFINITY;
    assert!(matches!(env.step(&inf).unwrap_err(), SimError::NotFinite { .. }));
    assert_eq!(env.qpos(), before.as_slice(), "a rejected action must not step");
    env.step(&[0.0; 6]).unwrap();
}

#[test]
fn bad_states_are_errors() {
    let mut env = make(TaskName::Ant).unwrap();
    let (nq, nv) = (env.nq(), env.nv());
    assert!(matches!(
        env.reset_to_state(&vec![0.0; nq - 1], &vec![0.0; nv]),
        Err(SimError::Length { what: "qpos", .. })
    ));
    let mut qvel = vec![0.0; nv];
    qvel[0] = f64::NAN;
    assert!(matches!(
        env.reset_to_state(&vec![0.0; nq], &qvel),
        Err(SimError::NotFinite { what: "qvel", .. })
    ));
}

#[test]
fn unstable_simulation_is_an_error_not_a_panic() {
    for task in TaskName::ALL {
        let mut env = make(task).unwrap();
        env.reset(Some(0)).unwrap();
        let qpos = env.qpos().to_vec();
        let qvel = vec![1e12; env.nv()];
        env.reset_to_state(&qpos, &qvel).unwrap();
        let action = vec![0.0; env.action_dim()];
        let err = env.step(&action).unwrap_err();
        assert!(matches!(err, SimError::Unstable { .. }), "{task}: {err:?}");
        assert!(err.to_string().contains("unstable"));
        assert_eq!(env.step(&action).unwrap_err(), SimError::NeedsReset);
        env.reset(Some(1)).unwrap();
        env.step(&action).unwrap();
    }
}

#[test]
fn truncation_at_1000_steps_is_not_termination() {
    let mut env = make(TaskName::HalfCheetah).unwrap();
    env.reset(Some(0)).unwrap();
    let action = [0.0; 6];
    for i in 1..=MAX_EPISODE_STEPS {
        let step = env.step(&action).unwrap();
        assert!(!step.terminated);
        assert_eq!(step.truncated, i == MAX_EPISODE_STEPS, "step {i}");
    }
    assert_eq!(env.step(&action).unwrap_err(), SimError::NeedsReset);
}

#[test]
fn termination_ends_the_episode() {
    // A hopper started above the healthy angle range is unhealthy after one step.
    let mut env = make(TaskName::Hopper).unwrap();
    let mut qpos = vec![0.0, 1.25, 0.5, 0.0, 0.0, 0.0];
    env.reset_to_state(&qpos, &[0.0; 6]).unwrap();
    let step = env.step(&[0.0; 3]).unwrap();
    assert!(step.terminated && !step.truncated);
    assert_eq!(step.reward_terms[2], 0.0, "no healthy reward when unhealthy");
    assert_eq!(env.step(&[0.0; 3]).unwrap_err(), SimError::NeedsReset);
    qpos[2] = 0.0;
    env.reset_to_state(&qpos, &[0.0; 6]).unwrap();
    let step = env.step(&[0.0; 3]).unwrap();
    assert!(!step.terminated);
    assert_eq!(step.reward_terms[2], 1.0);
}

#[test]
fn reward_is_the_sum_of_its_terms() {
    for task in TaskName::ALL {
        let mut env = make(task).unwrap();
        env.reset(Some(0)).unwrap();
        let action: Vec<f64> = env.action_bounds().iter().map(|b| 0.3 * b.1).collect();
        let step = env.step(&action).unwrap();
        let constant = if task == TaskName::HumanoidStandup { 1.0 } else { 0.0 };
        let sum: f64 = step.reward_terms.iter().sum::<f64>() + constant;
        assert!((step.reward - sum).abs() < 1e-9, "{task}: {} vs {sum}", step.reward);
    }
}
