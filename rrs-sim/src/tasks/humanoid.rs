//! `Humanoid-v5` (Gymnasium 1.4.0 `humanoid_v5.py`, default arguments).
//!
//! - Model `humanoid.xml`, frame skip 5 (dt 0.015 s), nq = 24, nv = 23, 17 actions in
//!   [-0.4, 0.4].
//! - Observation (348): `qpos[2..]`, `qvel`, then for bodies 1.. `cinert` (13 x 10), `cvel`
//!   (13 x 6), then `qfrc_actuator[6..]` (17), then `cfrc_ext` of bodies 1.. (13 x 6).
//! - Reward = (forward + healthy) - (0.1 * |ctrl|^2 + min(5e-7 * |cfrc_ext|^2, 10)), forward =
//!   1.25 * dx/dt of the centre of mass, healthy = 5 while healthy. Terms: `reward_survive`,
//!   `reward_forward`, `reward_ctrl`, `reward_contact`.
//! - Healthy (else terminated): 1.0 < `qpos[2]` < 2.0.
//! - Reset noise U(-0.01, 0.01) on qpos and qvel.
use super::TaskName;
use super::locomotion::{ResetNoise, Sim, Task, extend_bodies, sum_sq};

/// The rules of `Humanoid-v5`.
#[derive(Debug, Clone)]
pub struct Humanoid {
    total_mass: f64,
}

/// The x, y of the centre of mass (Gymnasium's `mass_center`).
pub(crate) fn mass_center(sim: &Sim, total_mass: f64) -> [f64; 2] {
    let mut num = [0.0; 2];
    for (m, p) in sim.model().body_mass().iter().zip(sim.data().xipos()) {
        num[0] += m * p[0];
        num[1] += m * p[1];
    }
    [num[0] / total_mass, num[1] / total_mass]
}

/// The humanoid observation shared with `HumanoidStandup-v5`.
pub(crate) fn observe_humanoid(sim: &Sim, obs: &mut Vec<f64>) {
    let data = sim.data();
    obs.extend_from_slice(&sim.qpos()[2..]);
    obs.extend_from_slice(sim.qvel());
    extend_bodies(obs, data.cinert());
    extend_bodies(obs, data.cvel());
    obs.extend_from_slice(&data.qfrc_actuator()[6..]);
    extend_bodies(obs, data.cfrc_ext());
}

/// Length of [`observe_humanoid`]'s observation.
pub(crate) fn humanoid_observation_dim(sim: &Sim) -> usize {
    let (nq, nv) = (sim.qpos().len(), sim.qvel().len());
    let bodies = sim.data().cinert().len() - 1;
    nq - 2 + nv + bodies * (10 + 6 + 6) + nv - 6
}

impl Task for Humanoid {
    const NAME: TaskName = TaskName::Humanoid;
    const MODEL_FILE: &'static str = "humanoid.xml";
    const FRAME_SKIP: usize = 5;
    const RESET_NOISE: ResetNoise = ResetNoise { scale: 0.01, normal_qvel: false };
    const REWARD_TERMS: &'static [&'static str] =
        &["reward_survive", "reward_forward", "reward_ctrl", "reward_contact"];
    const CONTACT_FORCES: bool = true;

    fn new(sim: &Sim) -> Self {
        Humanoid { total_mass: sim.model().body_mass().iter().sum() }
    }

    fn observation_dim(&self, sim: &Sim) -> usize {
        humanoid_observation_dim(sim)
    }

    fn before_step(&self, sim: &Sim) -> [f64; 2] {
        mass_center(sim, self.total_mass)
    }

    fn reward(
        &self,
        sim: &Sim,
        before: [f64; 2],
        _action: &[f64],
        terms: &mut [f64],
    ) -> (f64, bool) {
        let after = mass_center(sim, self.total_mass);
        let forward = 1.25 * ((after[0] - before[0]) / sim.dt());
        let z = sim.qpos()[2];
        let healthy = 1.0 < z && z < 2.0;
        let survive = if healthy { 5.0 } else { 0.0 };
        let data = sim.data();
        let ctrl_cost = 0.1 * sum_sq(data.ctrl());
        let contact_cost = (5e-7 * sum_sq(data.cfrc_ext().as_flattened())).min(10.0);
        terms.copy_from_slice(&[survive, forward, -ctrl_cost, -contact_cost]);
        (forward + survive - (ctrl_cost + contact_cost), !healthy)
    }

    fn observe(&self, sim: &Sim, obs: &mut Vec<f64>) {
        observe_humanoid(sim, obs);
    }
}
