//! What the six tasks share: the MuJoCo simulation ([`Sim`]), the per-task rules ([`Task`]), and
//! the environment that runs a task ([`LocomotionEnv`]) as Gymnasium v5's `MujocoEnv` and
//! `TimeLimit` do.
use std::path::Path;

use mujoco_rs::prelude::{MjData, MjModel, MjtWarning};
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_pcg::Pcg64;

use super::{Env, MAX_EPISODE_STEPS, Step, TaskName};
use crate::{SimError, setup};

/// A loaded task model and its simulation state.
#[derive(Debug)]
pub struct Sim {
    data: MjData<Box<MjModel>>,
    frame_skip: usize,
}

impl Sim {
    /// Loads `file` from Gymnasium's task models ([`setup::assets_dir`]).
    ///
    /// # Errors
    /// [`SimError::Setup`] when the library or the file is missing or of the wrong version;
    /// [`SimError::Model`] when MuJoCo rejects the file.
    pub fn load(file: &str, frame_skip: usize) -> Result<Self, SimError> {
        setup::check_versions()?;
        let path = setup::assets_dir().join(file);
        Self::load_path(&path, frame_skip)
    }

    /// Loads a model from a path.
    ///
    /// # Errors
    /// As [`Sim::load`].
    pub fn load_path(path: &Path, frame_skip: usize) -> Result<Self, SimError> {
        if !path.is_file() {
            return Err(SimError::Setup(format!(
                "Gymnasium's task model {} is missing",
                path.display()
            )));
        }
        let model = MjModel::from_xml(path)
            .map_err(|e| SimError::Model(format!("{}: {e:?}", path.display())))?;
        let data = MjData::try_new(Box::new(model))
            .map_err(|e| SimError::Model(format!("{}: {e:?}", path.display())))?;
        Ok(Self { data, frame_skip })
    }

    /// The compiled model.
    pub fn model(&self) -> &MjModel {
        self.data.model()
    }

    /// The simulation state.
    pub fn data(&self) -> &MjData<Box<MjModel>> {
        &self.data
    }

    /// Mutable simulation state.
    pub fn data_mut(&mut self) -> &mut MjData<Box<MjModel>> {
        &mut self.data
    }

    /// Physics steps per environment step.
    pub fn frame_skip(&self) -> usize {
        self.frame_skip
    }

    /// Seconds per physics step.
    pub fn timestep(&self) -> f64 {
        self.model().opt().timestep
    }

    /// Seconds per environment step: `timestep * frame_skip`, as Gymnasium's `dt`.
    pub fn dt(&self) -> f64 {
        self.timestep() * self.frame_skip as f64
    }

    /// The bare physics of one environment step: `ctrl`, then `mj_step` x frame skip. No checks,
    /// no observation, no reward: the benchmark's reference for the cost of the physics alone.
    ///
    /// # Panics
    /// If `ctrl` is not of length `nu`.
    pub fn physics_step(&mut self, ctrl: &[f64]) {
        self.data.ctrl_mut().copy_from_slice(ctrl);
        for _ in 0..self.frame_skip {
            self.data.step();
        }
    }

    /// `qpos[i]`.
    pub fn qpos(&self) -> &[f64] {
        self.data.qpos()
    }

    /// `qvel[i]`.
    pub fn qvel(&self) -> &[f64] {
        self.data.qvel()
    }
}

/// How a task perturbs the initial pose at reset (Gymnasium's `reset_model`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResetNoise {
    /// `reset_noise_scale`: qpos gets `U(-scale, scale)` noise.
    pub scale: f64,
    /// qvel gets `scale * N(0, 1)` noise when true (HalfCheetah, Ant), `U(-scale, scale)`
    /// otherwise.
    pub normal_qvel: bool,
}

/// The rules of one task: observation, reward terms and termination. [`LocomotionEnv`] does
/// the rest.
pub trait Task: Sized + Send {
    /// Which task.
    const NAME: TaskName;
    /// The model file in Gymnasium's assets directory.
    const MODEL_FILE: &'static str;
    /// Physics steps per environment step.
    const FRAME_SKIP: usize;
    /// Reset noise.
    const RESET_NOISE: ResetNoise;
    /// Names of the reward terms, in the order [`Task::reward`] writes them.
    const REWARD_TERMS: &'static [&'static str];
    /// Whether the task reads contact forces (`cfrc_ext`), which need `mj_rnePostConstraint`
    /// after the physics steps (Gymnasium calls it always; it changes no future state).
    const CONTACT_FORCES: bool;

    /// Makes the task's rules for a loaded model (e.g. precomputing body masses).
    fn new(sim: &Sim) -> Self;

    /// Length of the observation.
    fn observation_dim(&self, sim: &Sim) -> usize;

    /// What the reward needs from before the step (an x, y position); unused entries are 0.
    fn before_step(&self, sim: &Sim) -> [f64; 2];

    /// Writes the reward terms (signed as in Gymnasium's `info`) into `terms` and returns
    /// `(reward, terminated)` for the state after the step.
    fn reward(&self, sim: &Sim, before: [f64; 2], action: &[f64], terms: &mut [f64])
    -> (f64, bool);

    /// Appends the observation of the current state to `obs` (which is empty).
    fn observe(&self, sim: &Sim, obs: &mut Vec<f64>);
}

/// Sum of squares, in order.
pub fn sum_sq(values: &[f64]) -> f64 {
    values.iter().map(|v| v * v).sum()
}

/// Sum of squares of the rows of a MuJoCo `[[f64; N]]` array, each element first clipped to
/// `[lo, hi]`.
pub fn sum_sq_clipped<const N: usize>(rows: &[[f64; N]], lo: f64, hi: f64) -> f64 {
    rows.iter()
        .flatten()
        .map(|v| {
            let c = v.clamp(lo, hi);
            c * c
        })
        .sum()
}

/// Appends qpos without its first `skip` entries and qvel, each velocity clipped to
/// `[-clip, clip]` when `clip` is given: the observation of the planar tasks.
pub fn observe_planar(sim: &Sim, skip: usize, clip: Option<f64>, obs: &mut Vec<f64>) {
    obs.extend_from_slice(&sim.qpos()[skip..]);
    match clip {
        Some(c) => obs.extend(sim.qvel().iter().map(|v| v.clamp(-c, c))),
        None => obs.extend_from_slice(sim.qvel()),
    }
}

/// Appends the rows `1..` of a MuJoCo `[[f64; N]]` body array (body 0 is the world).
pub fn extend_bodies<const N: usize>(obs: &mut Vec<f64>, rows: &[[f64; N]]) {
    obs.extend(rows[1..].iter().flatten());
}

/// The three MuJoCo warnings that mean the simulation diverged (MuJoCo then resets the state).
const INSTABILITY: [(MjtWarning, &str); 3] = [
    (MjtWarning::mjWARN_BADQPOS, "position"),
    (MjtWarning::mjWARN_BADQVEL, "velocity"),
    (MjtWarning::mjWARN_BADQACC, "acceleration"),
];

/// Checks that `values` has length `len` and only finite elements.
///
/// # Errors
/// [`SimError::Length`] or [`SimError::NotFinite`].
pub fn check_vector(what: &'static str, values: &[f64], len: usize) -> Result<(), SimError> {
    if values.len() != len {
        return Err(SimError::Length { what, expected: len, got: values.len() });
    }
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(SimError::NotFinite { what, index, value: values[index] }),
        None => Ok(()),
    }
}

/// A task run as Gymnasium v5 runs it (`gym.make("<Task>-v5")`: the task, `MujocoEnv`, and a
/// `TimeLimit` of [`MAX_EPISODE_STEPS`]).
#[derive(Debug)]
pub struct LocomotionEnv<T: Task> {
    task: T,
    sim: Sim,
    init_qpos: Vec<f64>,
    bounds: Vec<(f64, f64)>,
    rng: Pcg64,
    obs: Vec<f64>,
    terms: Vec<f64>,
    noise: (Vec<f64>, Vec<f64>),
    elapsed: u32,
    live: bool,
    warnings: [i32; 3],
}

impl<T: Task> LocomotionEnv<T> {
    /// Loads the task's model. The environment must be reset before the first step.
    ///
    /// # Errors
    /// As [`Sim::load`].
    pub fn new() -> Result<Self, SimError> {
        Self::from_sim(Sim::load(T::MODEL_FILE, T::FRAME_SKIP)?)
    }

    /// Wraps an already loaded model of this task.
    ///
    /// # Errors
    /// [`SimError::Model`] when the model's sizes are not the task's.
    pub fn from_sim(sim: Sim) -> Result<Self, SimError> {
        let task = T::new(&sim);
        let model = sim.model();
        let init_qpos = model.qpos0().to_vec();
        let bounds = model.actuator_ctrlrange().iter().map(|r| (r[0], r[1])).collect();
        let dim = task.observation_dim(&sim);
        let (nq, nv) = (sim.qpos().len(), sim.qvel().len());
        Ok(Self {
            task,
            sim,
            init_qpos,
            bounds,
            rng: Pcg64::seed_from_u64(0),
            obs: Vec::with_capacity(dim),
            terms: vec![0.0; T::REWARD_TERMS.len()],
            noise: (vec![0.0; nq], vec![0.0; nv]),
            elapsed: 0,
            live: false,
            warnings: [0; 3],
        })
    }

    /// The simulation, e.g. for reading more of MuJoCo's state.
    pub fn sim(&self) -> &Sim {
        &self.sim
    }

    /// The number of steps since the last reset.
    pub fn elapsed_steps(&self) -> u32 {
        self.elapsed
    }

    fn start(&mut self) -> Result<&[f64], SimError> {
        let (qpos, qvel) = &self.noise;
        let data = self.sim.data_mut();
        data.reset();
        data.qpos_mut().copy_from_slice(qpos);
        data.qvel_mut().copy_from_slice(qvel);
        data.forward();
        self.warnings = self.instability_counts();
        self.elapsed = 0;
        self.live = true;
        self.obs.clear();
        self.task.observe(&self.sim, &mut self.obs);
        Ok(&self.obs)
    }

    fn instability_counts(&self) -> [i32; 3] {
        let w = self.sim.data().warning();
        INSTABILITY.map(|(kind, _)| w[kind as usize].number)
    }
}

impl<T: Task> Env for LocomotionEnv<T> {
    fn task(&self) -> TaskName {
        T::NAME
    }

    fn observation_dim(&self) -> usize {
        self.task.observation_dim(&self.sim)
    }

    fn action_dim(&self) -> usize {
        self.bounds.len()
    }

    fn action_bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }

    fn reward_terms(&self) -> &'static [&'static str] {
        T::REWARD_TERMS
    }

    fn nq(&self) -> usize {
        self.init_qpos.len()
    }

    fn nv(&self) -> usize {
        self.noise.1.len()
    }

    fn dt(&self) -> f64 {
        self.sim.dt()
    }

    fn qpos(&self) -> &[f64] {
        self.sim.qpos()
    }

    fn qvel(&self) -> &[f64] {
        self.sim.qvel()
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<&[f64], SimError> {
        if let Some(seed) = seed {
            self.rng = Pcg64::seed_from_u64(seed);
        }
        let ResetNoise { scale, normal_qvel } = T::RESET_NOISE;
        let (qpos, qvel) = &mut self.noise;
        for (q, q0) in qpos.iter_mut().zip(&self.init_qpos) {
            *q = q0 + self.rng.random_range(-scale..scale);
        }
        for v in qvel.iter_mut() {
            *v = if normal_qvel {
                scale * self.rng.sample::<f64, _>(StandardNormal)
            } else {
                self.rng.random_range(-scale..scale)
            };
        }
        self.start()
    }

    fn reset_to_state(&mut self, qpos: &[f64], qvel: &[f64]) -> Result<&[f64], SimError> {
        check_vector("qpos", qpos, self.nq())?;
        check_vector("qvel", qvel, self.nv())?;
        self.noise.0.copy_from_slice(qpos);
        self.noise.1.copy_from_slice(qvel);
        self.start()
    }

    fn step(&mut self, action: &[f64]) -> Result<Step<'_>, SimError> {
        if !self.live {
            return Err(SimError::NeedsReset);
        }
        check_vector("action", action, self.bounds.len())?;
        let before = self.task.before_step(&self.sim);
        self.sim.physics_step(action);
        if T::CONTACT_FORCES {
            self.sim.data_mut().rne_post_constraint();
        }
        let counts = self.instability_counts();
        if let Some(i) = (0..3).find(|&i| counts[i] != self.warnings[i]) {
            self.live = false;
            return Err(SimError::Unstable {
                quantity: INSTABILITY[i].1,
                time: self.sim.data().time(),
            });
        }
        let (reward, terminated) = self.task.reward(&self.sim, before, action, &mut self.terms);
        self.obs.clear();
        self.task.observe(&self.sim, &mut self.obs);
        self.elapsed += 1;
        let truncated = self.elapsed >= MAX_EPISODE_STEPS;
        self.live = !(terminated || truncated);
        Ok(Step {
            observation: &self.obs,
            reward,
            reward_terms: &self.terms,
            terminated,
            truncated,
        })
    }
}
