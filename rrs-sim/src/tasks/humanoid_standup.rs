//! `HumanoidStandup-v5` (Gymnasium 1.4.0 `humanoidstandup_v5.py`, default arguments).
//!
//! - Model `humanoidstandup.xml`, frame skip 5 (dt 0.015 s), nq = 24, nv = 23, 17 actions in
//!   [-0.4, 0.4].
//! - Observation (348): as `Humanoid-v5`'s.
//! - Reward = linup - 0.1 * |ctrl|^2 - min(5e-7 * |cfrc_ext|^2, 10) + 1, linup =
//!   `qpos[2]` / timestep (timestep 0.003 s, not dt). Terms: `reward_linup`, `reward_quadctrl`,
//!   `reward_impact` (the constant 1 is in the reward only). Never terminates; truncated at
//!   1000 steps.
//! - Reset noise U(-0.01, 0.01) on qpos and qvel.
use super::TaskName;
use super::humanoid::{humanoid_observation_dim, observe_humanoid};
use super::locomotion::{ResetNoise, Sim, Task, sum_sq};

/// The rules of `HumanoidStandup-v5`.
#[derive(Debug, Clone, Copy)]
pub struct HumanoidStandup;

impl Task for HumanoidStandup {
    const NAME: TaskName = TaskName::HumanoidStandup;
    const MODEL_FILE: &'static str = "humanoidstandup.xml";
    const FRAME_SKIP: usize = 5;
    const RESET_NOISE: ResetNoise = ResetNoise { scale: 0.01, normal_qvel: false };
    const REWARD_TERMS: &'static [&'static str] =
        &["reward_linup", "reward_quadctrl", "reward_impact"];
    const CONTACT_FORCES: bool = true;

    fn new(_sim: &Sim) -> Self {
        HumanoidStandup
    }

    fn observation_dim(&self, sim: &Sim) -> usize {
        humanoid_observation_dim(sim)
    }

    fn before_step(&self, _sim: &Sim) -> [f64; 2] {
        [0.0; 2]
    }

    fn reward(
        &self,
        sim: &Sim,
        _before: [f64; 2],
        _action: &[f64],
        terms: &mut [f64],
    ) -> (f64, bool) {
        let data = sim.data();
        let linup = (sim.qpos()[2] - 0.0) / sim.timestep();
        let ctrl_cost = 0.1 * sum_sq(data.ctrl());
        let impact_cost = (5e-7 * sum_sq(data.cfrc_ext().as_flattened())).min(10.0);
        terms.copy_from_slice(&[linup, -ctrl_cost, -impact_cost]);
        (linup - ctrl_cost - impact_cost + 1.0, false)
    }

    fn observe(&self, sim: &Sim, obs: &mut Vec<f64>) {
        observe_humanoid(sim, obs);
    }
}
