//! TD3 (Fujimoto, van Hoof and Meger 2018, "Addressing Function Approximation Error in
//! Actor-Critic Methods"), as the authors' reference code computes it: twin critics with the
//! minimum in the target, target policy smoothing (noise 0.2 clipped at 0.5), policy and target
//! updates every second critic update, a deterministic tanh policy with Gaussian exploration.
use rand::RngExt;
use rand_distr::StandardNormal;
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
    critic: [Cache; 2],
    critic_target: [Cache; 2],
    next_action: Vec<f32>,
    sa: Vec<f32>,
    sa_next: Vec<f32>,
    target: Vec<f32>,
    critic_bufs: CriticBuffers,
    policy: PolicyBuffers,
}

/// The TD3 learner.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Td3 {
    hyper: Hyper,
    obs_dim: usize,
    act_dim: usize,
    actor: Mlp,
    actor_target: Mlp,
    critics: [Mlp; 2],
    critic_targets: [Mlp; 2],
    actor_opt: Adam,
    critic_opts: [Adam; 2],
    updates: u64,
    rng: Pcg64,
    #[serde(skip)]
    scratch: Scratch,
}

impl Td3 {
    /// Checks a loaded learner against the run's hyperparameters and dimensions (see
    /// [`Agent::check`](super::Agent::check)).
    ///
    /// # Errors
    /// A message naming the part that does not fit.
    pub fn check(&self, hyper: &Hyper, obs_dim: usize, act_dim: usize) -> Result<(), String> {
        let actor = ActorParts::deterministic(&self.actor, &self.actor_opt, &self.actor_target);
        let critics = (self.critics.iter().zip(&self.critic_targets).zip(&self.critic_opts))
            .map(|((net, target), opt)| (net, target, opt));
        let own_dims = (self.obs_dim, self.act_dim);
        check_learner(&self.hyper, own_dims, hyper, (obs_dim, act_dim), actor, critics)
    }

    /// A fresh learner; networks initialised from `rng`, which then seeds the learner's noise.
    pub fn new(hyper: &Hyper, obs_dim: usize, act_dim: usize, rng: &mut Pcg64) -> Self {
        let sizes = |i: usize, o: usize| hyper.layer_sizes(i, o);
        let actor = Mlp::new(&sizes(obs_dim, act_dim), Output::Tanh, rng);
        let critics =
            [(); 2].map(|()| Mlp::new(&sizes(obs_dim + act_dim, 1), Output::Identity, rng));
        Self {
            hyper: hyper.clone(),
            obs_dim,
            act_dim,
            actor_target: actor.clone(),
            critic_targets: critics.clone(),
            actor_opt: Adam::new(actor.params.len(), hyper.actor_lr),
            critic_opts: [0, 1].map(|i| Adam::new(critics[i].params.len(), hyper.critic_lr)),
            actor,
            critics,
            updates: 0,
            rng: Pcg64::new(rng.random(), rng.random()),
            scratch: Scratch::default(),
        }
    }

    /// The policy network.
    pub fn actor(&self) -> &Mlp {
        &self.actor
    }

    /// The deterministic action, plus clipped Gaussian noise when `explore`.
    pub fn act(&mut self, obs: &[f32], explore: bool, action: &mut [f32]) {
        let a = self.actor.forward(&mut self.scratch.actor, obs, 1);
        action.copy_from_slice(a);
        if explore {
            add_exploration_noise(action, self.hyper.expl_noise, &mut self.rng);
        }
    }

    /// One critic update, and every `policy_delay`-th one a policy and target update;
    /// `last_actor_loss` is reported again when there is no policy update.
    pub fn update(&mut self, batch: &Batch, rewards: &[f32], last_actor_loss: f32) -> UpdateStats {
        let (od, ad) = (self.obs_dim, self.act_dim);
        let b = batch.len();
        let h = &self.hyper;
        let s = &mut self.scratch;

        // Target: r + gamma * not_done * min_i Q'_i(s', clip(pi'(s') + clip(noise))).
        let next = self.actor_target.forward(&mut s.actor_target, &batch.next_obs, b);
        s.next_action.clear();
        for &a in next {
            let n: f32 = self.rng.sample(StandardNormal);
            let noise = (h.policy_noise * n).clamp(-h.noise_clip, h.noise_clip);
            s.next_action.push((a + noise).clamp(-1.0, 1.0));
        }
        concat(&batch.next_obs, &s.next_action, od, ad, &mut s.sa_next);
        super::steps::twin_target(
            &self.critic_targets,
            &mut s.critic_target,
            &s.sa_next,
            &rewards[..b],
            &batch.not_done,
            h.gamma,
            |_| 0.0,
            &mut s.target,
        );

        // Critics: sum of the two mean squared errors.
        concat(&batch.obs, &batch.actions, od, ad, &mut s.sa);
        let mut cs = [super::steps::CriticStats::default(); 2];
        for (c, (critic, opt)) in self.critics.iter_mut().zip(&mut self.critic_opts).enumerate() {
            cs[c] = critic_step(
                critic,
                opt,
                &mut s.critic[c],
                &s.sa,
                &s.target,
                2.0,
                &mut s.critic_bufs,
            );
        }
        let mut stats = UpdateStats {
            q_mean: cs[0].q_mean,
            td_mean: cs[0].td_mean,
            critic_loss: 0.5 * (cs[0].mse + cs[1].mse),
            actor_loss: last_actor_loss,
        };
        self.updates += 1;
        if !self.updates.is_multiple_of(u64::from(h.policy_delay.max(1))) {
            return stats;
        }

        // Policy: maximise Q_1(s, pi(s)).
        let (actor, opt, critic) = (&mut self.actor, &mut self.actor_opt, &self.critics[0]);
        stats.actor_loss =
            deterministic_policy_step(actor, opt, critic, &batch.obs, od, ad, &mut s.policy);

        for (t, c) in self.critic_targets.iter_mut().zip(&self.critics) {
            soft_update(&mut t.params, &c.params, h.tau);
        }
        soft_update(&mut self.actor_target.params, &self.actor.params, h.tau);
        stats
    }

    /// Multiply-adds of one update, the policy step averaged over the delay.
    pub fn macs_per_update(&self, batch: usize) -> f64 {
        let a = self.actor.sizes();
        let c = self.critics[0].sizes();
        let fwd = |s: &[usize]| s.windows(2).map(|w| w[0] * w[1]).sum::<usize>();
        let critic_step = fwd(a) + 2 * fwd(c) + 2 * (fwd(c) + backward_macs(c, false));
        // The policy step back-propagates through the critic for the input gradient only.
        let policy_step = fwd(a) + 2 * fwd(c) + backward_macs(a, false);
        (batch as f64)
            * (critic_step as f64 + policy_step as f64 / f64::from(self.hyper.policy_delay.max(1)))
    }
}
