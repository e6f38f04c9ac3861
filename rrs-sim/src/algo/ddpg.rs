//! DDPG as the "OurDDPG" variant of the TD3 reference code (Fujimoto et al. 2018): one critic,
//! the target `r + gamma * not_done * Q'(s', pi'(s'))` without smoothing, a policy and target
//! update after every critic update. Defaults as the reference code since 2021: Adam 3e-4,
//! batch 256, 256-256 networks (before 2021 it had 400-300 networks and Adam 1e-3:
//! `--ddpg-pre2021`).
use rand::RngExt;
use rand_pcg::Pcg64;
use rrs_std::Batch;
use serde::{Deserialize, Serialize};

use super::steps::{CriticBuffers, PolicyBuffers, critic_step, deterministic_policy_step};
use super::{
    ActorParts, Hyper, UpdateStats, add_exploration_noise, backward_macs, check_learner, concat,
};
use crate::nn::{Adam, Cache, Mlp, Output, soft_update};

/// Reusable buffers of one update (not part of a checkpoint).
#[derive(Debug, Clone, Default)]
struct Scratch {
    actor: Cache,
    actor_target: Cache,
    critic: Cache,
    critic_target: Cache,
    sa: Vec<f32>,
    sa_next: Vec<f32>,
    target: Vec<f32>,
    critic_bufs: CriticBuffers,
    policy: PolicyBuffers,
}

/// The DDPG learner.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Ddpg {
    hyper: Hyper,
    obs_dim: usize,
    act_dim: usize,
    actor: Mlp,
    actor_target: Mlp,
    critic: Mlp,
    critic_target: Mlp,
    actor_opt: Adam,
    critic_opt: Adam,
    rng: Pcg64,
    #[serde(skip)]
    scratch: Scratch,
}

impl Ddpg {
    /// Checks a loaded learner against the run's hyperparameters and dimensions (see
    /// [`Agent::check`](super::Agent::check)).
    ///
    /// # Errors
    /// A message naming the part that does not fit.
    pub fn check(&self, hyper: &Hyper, obs_dim: usize, act_dim: usize) -> Result<(), String> {
        let actor = ActorParts::deterministic(&self.actor, &self.actor_opt, &self.actor_target);
        let critic = (&self.critic, &self.critic_target, &self.critic_opt);
        let own_dims = (self.obs_dim, self.act_dim);
        check_learner(&self.hyper, own_dims, hyper, (obs_dim, act_dim), actor, [critic])
    }

    /// A fresh learner; networks initialised from `rng`, which then seeds the learner's noise.
    pub fn new(hyper: &Hyper, obs_dim: usize, act_dim: usize, rng: &mut Pcg64) -> Self {
        let sizes = |i: usize, o: usize| hyper.layer_sizes(i, o);
        let actor = Mlp::new(&sizes(obs_dim, act_dim), Output::Tanh, rng);
        let critic = Mlp::new(&sizes(obs_dim + act_dim, 1), Output::Identity, rng);
        Self {
            hyper: hyper.clone(),
            obs_dim,
            act_dim,
            actor_target: actor.clone(),
            critic_target: critic.clone(),
            actor_opt: Adam::new(actor.params.len(), hyper.actor_lr),
            critic_opt: Adam::new(critic.params.len(), hyper.critic_lr),
            actor,
            critic,
            rng: Pcg64::new(rng.random(), rng.random()),
            scratch: Scratch::default(),
        }
    }

    /// The deterministic action, plus clipped Gaussian noise when `explore`.
    pub fn act(&mut self, obs: &[f32], explore: bool, action: &mut [f32]) {
        let a = self.actor.forward(&mut self.scratch.actor, obs, 1);
        action.copy_from_slice(a);
        if explore {
            add_exploration_noise(action, self.hyper.expl_noise, &mut self.rng);
        }
    }

    /// One critic, policy and target update.
    pub fn update(&mut self, batch: &Batch, rewards: &[f32]) -> UpdateStats {
        let (od, ad) = (self.obs_dim, self.act_dim);
        let b = batch.len();
        let h = &self.hyper;
        let s = &mut self.scratch;

        let next = self.actor_target.forward(&mut s.actor_target, &batch.next_obs, b);
        concat(&batch.next_obs, next, od, ad, &mut s.sa_next);
        let q_next = self.critic_target.forward(&mut s.critic_target, &s.sa_next, b);
        s.target.clear();
        for i in 0..b {
            s.target.push(rewards[i] + h.gamma * batch.not_done[i] * q_next[i]);
        }

        concat(&batch.obs, &batch.actions, od, ad, &mut s.sa);
        let (critic, opt) = (&mut self.critic, &mut self.critic_opt);
        let c = critic_step(critic, opt, &mut s.critic, &s.sa, &s.target, 2.0, &mut s.critic_bufs);

        let (actor, opt, critic) = (&mut self.actor, &mut self.actor_opt, &self.critic);
        let actor_loss =
            deterministic_policy_step(actor, opt, critic, &batch.obs, od, ad, &mut s.policy);

        soft_update(&mut self.critic_target.params, &self.critic.params, h.tau);
        soft_update(&mut self.actor_target.params, &self.actor.params, h.tau);
        UpdateStats { q_mean: c.q_mean, td_mean: c.td_mean, critic_loss: c.mse, actor_loss }
    }

    /// Multiply-adds of one update.
    pub fn macs_per_update(&self, batch: usize) -> f64 {
        let a = self.actor.sizes();
        let c = self.critic.sizes();
        let fwd = |s: &[usize]| s.windows(2).map(|w| w[0] * w[1]).sum::<usize>();
        let per_sample = fwd(a) + fwd(c) // target
            + fwd(c) + backward_macs(c, false) // critic step
            + fwd(a) + 2 * fwd(c) + backward_macs(a, false); // policy step
        batch as f64 * per_sample as f64
    }
}
