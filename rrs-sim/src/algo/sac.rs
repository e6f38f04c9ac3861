//! SAC (Haarnoja et al. 2018, "Soft Actor-Critic Algorithms and Applications", the second
//! version): a tanh-squashed Gaussian policy, twin critics with the minimum in the target, no
//! value network, and a temperature learned towards the target entropy `-dim(A)`. The order of
//! the updates within a step is Stable-Baselines3's: temperature, critics, policy, targets.
//!
//! Log-probability of the squashed action `a = tanh(u)`, `u = mu + sigma * eps`:
//! `log pi(a|s) = sum_j [-eps_j^2 / 2 - log sigma_j - log(2 pi) / 2 - log(1 - tanh(u_j)^2)]`,
//! with `log(1 - tanh(u)^2) = 2 (log 2 - u - softplus(-2u))` (exact and stable, unlike
//! `log(1 - a^2 + 1e-6)`).
use rand::RngExt;
use rand_distr::StandardNormal;
use rand_pcg::Pcg64;
use rrs_std::Batch;
use serde::{Deserialize, Serialize};

use super::steps::{CriticBuffers, critic_step};
use super::{ActorParts, Hyper, UpdateStats, backward_macs, check_learner, concat};
use crate::nn::{Adam, Cache, Mlp, Output, soft_update};

/// Bounds of the policy's log standard deviation (as Stable-Baselines3 and the SAC code).
pub const LOG_STD_MIN: f32 = -20.0;
/// Upper bound of the log standard deviation.
pub const LOG_STD_MAX: f32 = 2.0;

const HALF_LOG_2PI: f32 = 0.918_938_5;

/// `softplus(x) = ln(1 + e^x)`, stable.
fn softplus(x: f32) -> f32 {
    x.max(0.0) + (-x.abs()).exp().ln_1p()
}

/// A batch of squashed Gaussian samples and what the policy gradient needs of them.
#[derive(Debug, Clone, Default)]
struct Sample {
    eps: Vec<f32>,
    std: Vec<f32>,
    /// Whether the raw log std was inside the clamp (gradient passes) per element.
    inside: Vec<bool>,
    action: Vec<f32>,
    logp: Vec<f32>,
}

impl Sample {
    /// Samples from the head's output `out` (`batch x 2 act_dim`: means, then log stds).
    fn draw(&mut self, out: &[f32], act_dim: usize, rng: &mut Pcg64) {
        self.draw_with(out, act_dim, || rng.sample(StandardNormal));
    }

    /// [`draw`](Self::draw) with the standard normal draws from `normal`, in the same order.
    fn draw_with(&mut self, out: &[f32], act_dim: usize, mut normal: impl FnMut() -> f32) {
        let b = out.len() / (2 * act_dim);
        for v in [&mut self.eps, &mut self.std, &mut self.action] {
            v.clear();
        }
        self.inside.clear();
        self.logp.clear();
        for row in out.chunks_exact(2 * act_dim) {
            let mut logp = 0.0;
            for j in 0..act_dim {
                let raw = row[act_dim + j];
                let log_std = raw.clamp(LOG_STD_MIN, LOG_STD_MAX);
                let std = log_std.exp();
                let eps = normal();
                let u = row[j] + std * eps;
                let log_one_minus_tanh2 = 2.0 * (std::f32::consts::LN_2 - u - softplus(-2.0 * u));
                logp += -0.5 * eps * eps - log_std - HALF_LOG_2PI - log_one_minus_tanh2;
                self.eps.push(eps);
                self.std.push(std);
                self.inside.push((LOG_STD_MIN..=LOG_STD_MAX).contains(&raw));
                self.action.push(u.tanh());
            }
            self.logp.push(logp);
        }
        debug_assert_eq!(self.logp.len(), b);
    }
}

/// Reusable buffers of one update (not part of a checkpoint).
#[derive(Debug, Clone, Default)]
struct Scratch {
    actor: Cache,
    actor_next: Cache,
    critic: [Cache; 2],
    critic_target: [Cache; 2],
    critic_pi: [Cache; 2],
    pi: Sample,
    next: Sample,
    sa: Vec<f32>,
    sa_next: Vec<f32>,
    sa_pi: Vec<f32>,
    target: Vec<f32>,
    first_is_min: Vec<bool>,
    dq: Vec<f32>,
    dsa: Vec<f32>,
    da: Vec<f32>,
    dout: Vec<f32>,
    grad_actor: Vec<f32>,
    critic_bufs: CriticBuffers,
}

/// The SAC learner.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Sac {
    hyper: Hyper,
    obs_dim: usize,
    act_dim: usize,
    target_entropy: f32,
    actor: Mlp,
    critics: [Mlp; 2],
    critic_targets: [Mlp; 2],
    log_alpha: [f32; 1],
    actor_opt: Adam,
    critic_opts: [Adam; 2],
    alpha_opt: Adam,
    rng: Pcg64,
    #[serde(skip)]
    scratch: Scratch,
}

impl Sac {
    /// Checks a loaded learner against the run's hyperparameters and dimensions (see
    /// [`Agent::check`](super::Agent::check)).
    ///
    /// # Errors
    /// A message naming the part that does not fit.
    pub fn check(&self, hyper: &Hyper, obs_dim: usize, act_dim: usize) -> Result<(), String> {
        let actor = ActorParts::gaussian(&self.actor, &self.actor_opt);
        let critics = (self.critics.iter().zip(&self.critic_targets).zip(&self.critic_opts))
            .map(|((net, target), opt)| (net, target, opt));
        let own_dims = (self.obs_dim, self.act_dim);
        check_learner(&self.hyper, own_dims, hyper, (obs_dim, act_dim), actor, critics)?;
        self.alpha_opt.check(1).map_err(|e| format!("temperature: {e}"))
    }

    /// A fresh learner; networks initialised from `rng`, which then seeds the learner's noise.
    pub fn new(hyper: &Hyper, obs_dim: usize, act_dim: usize, rng: &mut Pcg64) -> Self {
        let sizes = |i: usize, o: usize| hyper.layer_sizes(i, o);
        let actor = Mlp::new(&sizes(obs_dim, 2 * act_dim), Output::Identity, rng);
        let critics =
            [(); 2].map(|()| Mlp::new(&sizes(obs_dim + act_dim, 1), Output::Identity, rng));
        Self {
            hyper: hyper.clone(),
            obs_dim,
            act_dim,
            target_entropy: hyper.target_entropy.unwrap_or(-(act_dim as f32)),
            critic_targets: critics.clone(),
            actor_opt: Adam::new(actor.params.len(), hyper.actor_lr),
            critic_opts: [0, 1].map(|i| Adam::new(critics[i].params.len(), hyper.critic_lr)),
            alpha_opt: Adam::new(1, hyper.temperature_lr),
            log_alpha: [hyper.init_temperature.ln()],
            actor,
            critics,
            rng: Pcg64::new(rng.random(), rng.random()),
            scratch: Scratch::default(),
        }
    }

    /// The current temperature.
    pub fn temperature(&self) -> f32 {
        self.log_alpha[0].exp()
    }

    /// A sampled action when `explore`, otherwise `tanh` of the mean.
    pub fn act(&mut self, obs: &[f32], explore: bool, action: &mut [f32]) {
        let out = self.actor.forward(&mut self.scratch.actor, obs, 1);
        if explore {
            self.scratch.pi.draw(out, self.act_dim, &mut self.rng);
            action.copy_from_slice(&self.scratch.pi.action);
        } else {
            for (a, &m) in action.iter_mut().zip(&out[..self.act_dim]) {
                *a = m.tanh();
            }
        }
    }

    /// One step: temperature, both critics, policy, and the soft target update.
    pub fn update(&mut self, batch: &Batch, rewards: &[f32]) -> UpdateStats {
        let (od, ad) = (self.obs_dim, self.act_dim);
        let b = batch.len();
        let bf = b as f32;
        let h = &self.hyper;
        let s = &mut self.scratch;
        let alpha = self.log_alpha[0].exp();

        // The policy's actions on s (kept for the policy step), and the temperature step.
        let out = self.actor.forward(&mut s.actor, &batch.obs, b);
        s.pi.draw(out, ad, &mut self.rng);
        let mean_gap = s.pi.logp.iter().map(|&l| l + self.target_entropy).sum::<f32>() / bf;
        self.alpha_opt.step(&mut self.log_alpha, &[-mean_gap]);

        // Target: r + gamma * not_done * (min_i Q'_i(s', a') - alpha * log pi(a'|s')).
        let out_next = self.actor.forward(&mut s.actor_next, &batch.next_obs, b);
        s.next.draw(out_next, ad, &mut self.rng);
        concat(&batch.next_obs, &s.next.action, od, ad, &mut s.sa_next);
        let logp = &s.next.logp;
        super::steps::twin_target(
            &self.critic_targets,
            &mut s.critic_target,
            &s.sa_next,
            &rewards[..b],
            &batch.not_done,
            h.gamma,
            |i| alpha * logp[i],
            &mut s.target,
        );

        // Critics: half the sum of the two mean squared errors.
        concat(&batch.obs, &batch.actions, od, ad, &mut s.sa);
        let mut cs = [super::steps::CriticStats::default(); 2];
        for (c, (critic, opt)) in self.critics.iter_mut().zip(&mut self.critic_opts).enumerate() {
            cs[c] = critic_step(
                critic,
                opt,
                &mut s.critic[c],
                &s.sa,
                &s.target,
                1.0,
                &mut s.critic_bufs,
            );
        }

        let actor_loss = self.policy_gradient(&batch.obs, alpha);
        self.actor_opt.step(&mut self.actor.params, &self.scratch.grad_actor);

        for (t, c) in self.critic_targets.iter_mut().zip(&self.critics) {
            soft_update(&mut t.params, &c.params, self.hyper.tau);
        }
        UpdateStats {
            q_mean: cs[0].q_mean,
            td_mean: cs[0].td_mean,
            critic_loss: 0.5 * (cs[0].mse + cs[1].mse),
            actor_loss,
        }
    }

    /// The gradient of the policy loss `mean(alpha * log pi(a|s) - min_i Q_i(s, a))` with
    /// respect to the actor's parameters, into `scratch.grad_actor`, for the actions that
    /// `scratch.pi` drew from the actor's output on `obs` (in `scratch.actor`); the critics as
    /// they are now. Returns the loss.
    fn policy_gradient(&mut self, obs: &[f32], alpha: f32) -> f32 {
        let (od, ad) = (self.obs_dim, self.act_dim);
        let s = &mut self.scratch;
        let b = s.pi.logp.len();
        let bf = b as f32;
        concat(obs, &s.pi.action, od, ad, &mut s.sa_pi);
        let [p0, p1] = &mut s.critic_pi;
        let q0 = self.critics[0].forward(p0, &s.sa_pi, b);
        let q1 = self.critics[1].forward(p1, &s.sa_pi, b);
        s.first_is_min.clear();
        s.first_is_min.extend(q0.iter().zip(q1).map(|(a, b)| a <= b));
        let loss = (0..b).map(|i| alpha * s.pi.logp[i] - q0[i].min(q1[i])).sum::<f32>() / bf;
        // dL/da: -1/B through whichever critic is the minimum in each row.
        s.da.clear();
        s.da.resize(b * ad, 0.0);
        s.dsa.resize(b * (od + ad), 0.0);
        for c in 0..2 {
            s.dq.clear();
            for i in 0..b {
                let pick = s.first_is_min[i] == (c == 0);
                s.dq.push(if pick { -1.0 / bf } else { 0.0 });
            }
            if !s.dq.iter().any(|&d| d != 0.0) {
                continue;
            }
            let critic = &self.critics[c];
            critic.backward(&mut s.critic_pi[c], &s.sa_pi, &s.dq, None, Some(&mut s.dsa));
            for (da, row) in s.da.chunks_exact_mut(ad).zip(s.dsa.chunks_exact(od + ad)) {
                for (d, &g) in da.iter_mut().zip(&row[od..]) {
                    *d += g;
                }
            }
        }
        // Through a = tanh(u), u = mu + sigma * eps, and the log-probability.
        s.dout.clear();
        s.dout.resize(b * 2 * ad, 0.0);
        for i in 0..b {
            for j in 0..ad {
                let k = i * ad + j;
                let a = s.pi.action[k];
                let du = alpha / bf * 2.0 * a + s.da[k] * (1.0 - a * a);
                s.dout[i * 2 * ad + j] = du;
                s.dout[i * 2 * ad + ad + j] =
                    if s.pi.inside[k] { du * s.pi.std[k] * s.pi.eps[k] - alpha / bf } else { 0.0 };
            }
        }
        s.grad_actor.resize(self.actor.params.len(), 0.0);
        self.actor.backward(&mut s.actor, obs, &s.dout, Some(&mut s.grad_actor), None);
        loss
    }

    /// Multiply-adds of one update.
    pub fn macs_per_update(&self, batch: usize) -> f64 {
        let a = self.actor.sizes();
        let c = self.critics[0].sizes();
        let fwd = |s: &[usize]| s.windows(2).map(|w| w[0] * w[1]).sum::<usize>();
        let per_sample = 2 * fwd(a)            // policy on s and on s'
            + 2 * fwd(c)                         // target critics
            + 2 * (fwd(c) + backward_macs(c, false)) // critic steps
            + 2 * (fwd(c) + fwd(c))              // both critics on (s, pi(s)), input gradients
            + backward_macs(a, false); // policy step
        batch as f64 * per_sample as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn squashed_log_probability_matches_the_change_of_variables() {
        // One action dimension: log pi(a) = log N(u; mu, sigma) - log(1 - tanh(u)^2), checked
        // against the density computed naively in f64 where that is accurate.
        let mut rng = Pcg64::seed_from_u64(3);
        let mut sample = Sample::default();
        for (mu, log_std) in [(0.0f32, 0.0f32), (0.7, -1.0), (-1.5, 0.5), (2.0, -3.0)] {
            sample.draw(&[mu, log_std], 1, &mut rng);
            let (eps, a) = (f64::from(sample.eps[0]), f64::from(sample.action[0]));
            let (mu, sigma) = (f64::from(mu), f64::from(log_std).exp());
            let u = mu + sigma * eps;
            let normal = -0.5 * ((u - mu) / sigma).powi(2)
                - sigma.ln()
                - 0.5 * (2.0 * std::f64::consts::PI).ln();
            let want = normal - (1.0 - u.tanh().powi(2)).ln();
            assert!((u.tanh() - a).abs() < 1e-6);
            let got = f64::from(sample.logp[0]);
            assert!((got - want).abs() < 1e-4 * want.abs().max(1.0), "{got} vs {want}");
        }
    }

    /// The policy loss at the actor's current parameters for fixed standard normal draws:
    /// the same formulas as `update`, in f64 from here on.
    fn policy_loss(sac: &Sac, obs: &[f32], eps: &[f32], alpha: f32) -> f64 {
        let (od, ad) = (sac.obs_dim, sac.act_dim);
        let b = obs.len() / od;
        let mut cache = Cache::default();
        let out = sac.actor.forward(&mut cache, obs, b).to_vec();
        let mut sample = Sample::default();
        let mut draws = eps.iter().copied();
        sample.draw_with(&out, ad, || draws.next().unwrap());
        let mut sa = Vec::new();
        concat(obs, &sample.action, od, ad, &mut sa);
        let q: Vec<Vec<f32>> =
            sac.critics.iter().map(|c| c.forward(&mut Cache::default(), &sa, b).to_vec()).collect();
        (0..b)
            .map(|i| f64::from(alpha) * f64::from(sample.logp[i]) - f64::from(q[0][i].min(q[1][i])))
            .sum::<f64>()
            / b as f64
    }

    /// The whole policy gradient of an SAC step (through both critics' minimum, the tanh
    /// squashing, the reparameterized sample and its log-probability) against central finite
    /// differences of the loss, for every actor parameter.
    #[test]
    fn policy_gradient_matches_finite_differences() {
        let mut hyper = Hyper::defaults(crate::algo::AlgoName::Sac);
        hyper.hidden = vec![8, 7];
        let (od, ad, b) = (3, 2, 5);
        let mut rng = Pcg64::seed_from_u64(11);
        let mut sac = Sac::new(&hyper, od, ad, &mut rng);
        let obs: Vec<f32> = (0..b * od).map(|_| rng.random_range(-1.0..1.0)).collect();
        let eps: Vec<f32> = (0..b * ad).map(|_| rng.sample(StandardNormal)).collect();
        let alpha = 0.3;

        let out = sac.actor.forward(&mut sac.scratch.actor, &obs, b).to_vec();
        let mut draws = eps.iter().copied();
        sac.scratch.pi.draw_with(&out, ad, || draws.next().unwrap());
        let loss = sac.policy_gradient(&obs, alpha);
        assert!((f64::from(loss) - policy_loss(&sac, &obs, &eps, alpha)).abs() < 1e-5);
        let grad = sac.scratch.grad_actor.clone();

        let h = 1e-3f32;
        let mut checked = 0;
        for (p, &analytic) in grad.iter().enumerate() {
            let mut plus = sac.clone();
            plus.actor.params[p] += h;
            let mut minus = sac.clone();
            minus.actor.params[p] -= h;
            let numeric = (policy_loss(&plus, &obs, &eps, alpha)
                - policy_loss(&minus, &obs, &eps, alpha))
                / (2.0 * f64::from(h));
            let err = (f64::from(analytic) - numeric).abs();
            assert!(
                err <= 1e-3 + 1e-2 * numeric.abs(),
                "param {p}: analytic {analytic} vs finite difference {numeric}"
            );
            checked += usize::from(numeric.abs() > 1e-4);
        }
        // Not a vacuous comparison of zeros: most parameters move the loss.
        assert!(checked > grad.len() / 2, "{checked} of {}", grad.len());
    }

    #[test]
    fn log_std_is_clamped_and_its_gradient_stops_outside() {
        let mut rng = Pcg64::seed_from_u64(4);
        let mut sample = Sample::default();
        sample.draw(&[0.0, 0.0, 0.0, 5.0, -30.0, 1.0], 3, &mut rng);
        assert_eq!(sample.std[0], LOG_STD_MAX.exp());
        assert_eq!(sample.std[1], LOG_STD_MIN.exp());
        assert_eq!(sample.inside, vec![false, false, true]);
    }
}
