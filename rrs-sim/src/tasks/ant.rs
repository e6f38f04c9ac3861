//! `Ant-v5` (Gymnasium 1.4.0 `ant_v5.py`, default arguments).
//!
//! - Model `ant.xml`, frame skip 5 (dt 0.05 s), nq = 15, nv = 14, 8 actions in [-1, 1].
//! - Observation (105): `qpos[2..]`, `qvel`, then `cfrc_ext` of bodies 1.. (13 x 6) clipped to
//!   [-1, 1] (v5 includes the contact forces by default).
//! - Reward = (forward + healthy) - (0.5 * |action|^2 + 5e-4 * |clip(cfrc_ext)|^2), forward =
//!   dx/dt of body 1 (the torso), healthy = 1 while healthy. Terms: `reward_forward`,
//!   `reward_ctrl`, `reward_contact`, `reward_survive`.
//! - Healthy (else terminated): qpos and qvel finite and 0.2 <= `qpos[2]` <= 1.0 (inclusive).
//! - Reset noise U(-0.1, 0.1) on qpos, 0.1 * N(0, 1) on qvel.
use super::TaskName;
use super::locomotion::{ResetNoise, Sim, Task, sum_sq, sum_sq_clipped};

/// The rules of `Ant-v5`.
#[derive(Debug, Clone, Copy)]
pub struct Ant;

/// `main_body`: the torso.
const MAIN_BODY: usize = 1;

impl Task for Ant {
    const NAME: TaskName = TaskName::Ant;
    const MODEL_FILE: &'static str = "ant.xml";
    const FRAME_SKIP: usize = 5;
    const RESET_NOISE: ResetNoise = ResetNoise { scale: 0.1, normal_qvel: true };
    const REWARD_TERMS: &'static [&'static str] =
        &["reward_forward", "reward_ctrl", "reward_contact", "reward_survive"];
    const CONTACT_FORCES: bool = true;

    fn new(_sim: &Sim) -> Self {
        Ant
    }

    fn observation_dim(&self, sim: &Sim) -> usize {
        sim.qpos().len() - 2 + sim.qvel().len() + 6 * (sim.data().cfrc_ext().len() - 1)
    }

    fn before_step(&self, sim: &Sim) -> [f64; 2] {
        let p = sim.data().xpos()[MAIN_BODY];
        [p[0], p[1]]
    }

    fn reward(
        &self,
        sim: &Sim,
        before: [f64; 2],
        action: &[f64],
        terms: &mut [f64],
    ) -> (f64, bool) {
        let forward = (sim.data().xpos()[MAIN_BODY][0] - before[0]) / sim.dt();
        let (qpos, qvel) = (sim.qpos(), sim.qvel());
        let healthy =
            qpos.iter().chain(qvel).all(|v| v.is_finite()) && (0.2..=1.0).contains(&qpos[2]);
        let survive = if healthy { 1.0 } else { 0.0 };
        let ctrl_cost = 0.5 * sum_sq(action);
        let contact_cost = 5e-4 * sum_sq_clipped(sim.data().cfrc_ext(), -1.0, 1.0);
        terms.copy_from_slice(&[forward, -ctrl_cost, -contact_cost, survive]);
        (forward + survive - (ctrl_cost + contact_cost), !healthy)
    }

    fn observe(&self, sim: &Sim, obs: &mut Vec<f64>) {
        obs.extend_from_slice(&sim.qpos()[2..]);
        obs.extend_from_slice(sim.qvel());
        obs.extend(sim.data().cfrc_ext()[1..].iter().flatten().map(|v| v.clamp(-1.0, 1.0)));
    }
}
