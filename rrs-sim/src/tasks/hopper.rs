//! `Hopper-v5` (Gymnasium 1.4.0 `hopper_v5.py`, default arguments).
//!
//! - Model `hopper.xml`, frame skip 4 (dt 0.008 s), nq = nv = 6, 3 actions in [-1, 1].
//! - Observation (11): `qpos[1..]` then `qvel` clipped to [-10, 10].
//! - Reward = (forward + healthy) - 0.001 * |action|^2, forward = dx/dt of `qpos[0]`,
//!   healthy = 1 while healthy. Terms: `reward_forward`, `reward_ctrl`, `reward_survive`.
//! - Healthy (else terminated): every element of `qpos[2..]` and `qvel` in (-100, 100),
//!   z = `qpos[1]` > 0.7, angle = `qpos[2]` in (-0.2, 0.2), all strict.
//! - Reset noise U(-0.005, 0.005) on qpos and qvel.
use super::TaskName;
use super::locomotion::{ResetNoise, Sim, Task, observe_planar, sum_sq};

/// The rules of `Hopper-v5`.
#[derive(Debug, Clone, Copy)]
pub struct Hopper;

impl Hopper {
    fn is_healthy(sim: &Sim) -> bool {
        let (qpos, qvel) = (sim.qpos(), sim.qvel());
        let in_range = |v: &f64| -100.0 < *v && *v < 100.0;
        let (z, angle) = (qpos[1], qpos[2]);
        qpos[2..].iter().chain(qvel).all(in_range) && 0.7 < z && -0.2 < angle && angle < 0.2
    }
}

impl Task for Hopper {
    const NAME: TaskName = TaskName::Hopper;
    const MODEL_FILE: &'static str = "hopper.xml";
    const FRAME_SKIP: usize = 4;
    const RESET_NOISE: ResetNoise = ResetNoise { scale: 0.005, normal_qvel: false };
    const REWARD_TERMS: &'static [&'static str] =
        &["reward_forward", "reward_ctrl", "reward_survive"];
    const CONTACT_FORCES: bool = false;

    fn new(_sim: &Sim) -> Self {
        Hopper
    }

    fn observation_dim(&self, sim: &Sim) -> usize {
        sim.qpos().len() + sim.qvel().len() - 1
    }

    fn before_step(&self, sim: &Sim) -> [f64; 2] {
        [sim.qpos()[0], 0.0]
    }

    fn reward(
        &self,
        sim: &Sim,
        before: [f64; 2],
        action: &[f64],
        terms: &mut [f64],
    ) -> (f64, bool) {
        let forward = (sim.qpos()[0] - before[0]) / sim.dt();
        let healthy = Self::is_healthy(sim);
        let survive = if healthy { 1.0 } else { 0.0 };
        let ctrl_cost = 0.001 * sum_sq(action);
        terms.copy_from_slice(&[forward, -ctrl_cost, survive]);
        (forward + survive - ctrl_cost, !healthy)
    }

    fn observe(&self, sim: &Sim, obs: &mut Vec<f64>) {
        observe_planar(sim, 1, Some(10.0), obs);
    }
}
