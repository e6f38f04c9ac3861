//! `Walker2d-v5` (Gymnasium 1.4.0 `walker2d_v5.py`, default arguments).
//!
//! - Model `walker2d_v5.xml`, frame skip 4 (dt 0.008 s), nq = nv = 9, 6 actions in [-1, 1].
//! - Observation (17): `qpos[1..]` then `qvel` clipped to [-10, 10].
//! - Reward = (forward + healthy) - 0.001 * |action|^2, forward = dx/dt of `qpos[0]`,
//!   healthy = 1 while healthy. Terms: `reward_forward`, `reward_ctrl`, `reward_survive`.
//! - Healthy (else terminated): z = `qpos[1]` in (0.8, 2.0) and angle = `qpos[2]` in (-1, 1),
//!   strict.
//! - Reset noise U(-0.005, 0.005) on qpos and qvel.
use super::TaskName;
use super::locomotion::{ResetNoise, Sim, Task, observe_planar, sum_sq};

/// The rules of `Walker2d-v5`.
#[derive(Debug, Clone, Copy)]
pub struct Walker2d;

impl Task for Walker2d {
    const NAME: TaskName = TaskName::Walker2d;
    const MODEL_FILE: &'static str = "walker2d_v5.xml";
    const FRAME_SKIP: usize = 4;
    const RESET_NOISE: ResetNoise = ResetNoise { scale: 0.005, normal_qvel: false };
    const REWARD_TERMS: &'static [&'static str] =
        &["reward_forward", "reward_ctrl", "reward_survive"];
    const CONTACT_FORCES: bool = false;

    fn new(_sim: &Sim) -> Self {
        Walker2d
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
        let qpos = sim.qpos();
        let forward = (qpos[0] - before[0]) / sim.dt();
        let (z, angle) = (qpos[1], qpos[2]);
        let healthy = 0.8 < z && z < 2.0 && -1.0 < angle && angle < 1.0;
        let survive = if healthy { 1.0 } else { 0.0 };
        let ctrl_cost = 0.001 * sum_sq(action);
        terms.copy_from_slice(&[forward, -ctrl_cost, survive]);
        (forward + survive - ctrl_cost, !healthy)
    }

    fn observe(&self, sim: &Sim, obs: &mut Vec<f64>) {
        observe_planar(sim, 1, Some(10.0), obs);
    }
}
