//! `HalfCheetah-v5` (Gymnasium 1.4.0 `half_cheetah_v5.py`, default arguments).
//!
//! - Model `half_cheetah.xml`, frame skip 5 (dt 0.05 s), nq = nv = 9, 6 actions in [-1, 1].
//! - Observation (17): `qpos[1..]` then `qvel` (not clipped).
//! - Reward = forward - 0.1 * |action|^2, forward = dx/dt of `qpos[0]`. Terms:
//!   `reward_forward`, `reward_ctrl`. Never terminates; truncated at 1000 steps.
//! - Reset noise U(-0.1, 0.1) on qpos, 0.1 * N(0, 1) on qvel.
use super::TaskName;
use super::locomotion::{ResetNoise, Sim, Task, observe_planar, sum_sq};

/// The rules of `HalfCheetah-v5`.
#[derive(Debug, Clone, Copy)]
pub struct HalfCheetah;

impl Task for HalfCheetah {
    const NAME: TaskName = TaskName::HalfCheetah;
    const MODEL_FILE: &'static str = "half_cheetah.xml";
    const FRAME_SKIP: usize = 5;
    const RESET_NOISE: ResetNoise = ResetNoise { scale: 0.1, normal_qvel: true };
    const REWARD_TERMS: &'static [&'static str] = &["reward_forward", "reward_ctrl"];
    const CONTACT_FORCES: bool = false;

    fn new(_sim: &Sim) -> Self {
        HalfCheetah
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
        let ctrl_cost = 0.1 * sum_sq(action);
        terms.copy_from_slice(&[forward, -ctrl_cost]);
        (forward - ctrl_cost, false)
    }

    fn observe(&self, sim: &Sim, obs: &mut Vec<f64>) {
        observe_planar(sim, 1, None, obs);
    }
}
