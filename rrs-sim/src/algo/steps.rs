//! The gradient steps the learners share: the clipped double-Q target (TD3, SAC), a critic's
//! regression onto its target (TD3, SAC, DDPG) and the deterministic policy step through a
//! critic (TD3, DDPG). Each step is one Adam step with reusable buffers.
use super::concat;
use crate::nn::{Adam, Cache, Mlp};

/// The clipped double-Q bootstrap target of every row into `out`:
/// `y_i = r_i + gamma * not_done_i * (min(Q'_0, Q'_1)(sa_next_i) - soft(i))`, with the two
/// target critics' forward passes cached in `caches`; `soft` is SAC's entropy term
/// `alpha * log pi(a'|s')`, and 0 for TD3 (`v - 0.0` is `v`, bit for bit).
#[allow(clippy::too_many_arguments)]
pub(crate) fn twin_target(
    targets: &[Mlp; 2],
    caches: &mut [Cache; 2],
    sa_next: &[f32],
    rewards: &[f32],
    not_done: &[f32],
    gamma: f32,
    soft: impl Fn(usize) -> f32,
    out: &mut Vec<f32>,
) {
    let b = rewards.len();
    let [c0, c1] = caches;
    let q0 = targets[0].forward(c0, sa_next, b);
    let q1 = targets[1].forward(c1, sa_next, b);
    out.clear();
    for i in 0..b {
        let v = q0[i].min(q1[i]) - soft(i);
        out.push(rewards[i] + gamma * not_done[i] * v);
    }
}

/// Buffers of [`critic_step`].
#[derive(Debug, Clone, Default)]
pub(crate) struct CriticBuffers {
    dq: Vec<f32>,
    grad: Vec<f32>,
}

/// What one critic step saw, before its parameters moved: the batch means of `Q(s, a)`, of the
/// TD error `y - Q(s, a)` and of `(Q(s, a) - y)^2` (the mean squared error, whatever
/// `grad_scale`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct CriticStats {
    pub q_mean: f32,
    pub td_mean: f32,
    pub mse: f32,
}

/// One Adam step of `critic` on the squared error of its values on `sa` (forward pass cached
/// in `cache`) against `target`, with the loss gradient `grad_scale * (q - y) / B` per row: 2
/// for a mean squared error (TD3, DDPG), 1 for half of one (SAC). Returns the batch's
/// [`CriticStats`] (sums in `f64`; they do not feed back into the step).
pub(crate) fn critic_step(
    critic: &mut Mlp,
    opt: &mut Adam,
    cache: &mut Cache,
    sa: &[f32],
    target: &[f32],
    grad_scale: f32,
    bufs: &mut CriticBuffers,
) -> CriticStats {
    let b = target.len();
    let q = critic.forward(cache, sa, b);
    let (mut q_sum, mut td_sum, mut sq_sum) = (0.0f64, 0.0f64, 0.0f64);
    for (&q, &y) in q.iter().zip(target) {
        let d = f64::from(y) - f64::from(q);
        q_sum += f64::from(q);
        td_sum += d;
        sq_sum += d * d;
    }
    let n = b.max(1) as f64;
    let stats = CriticStats {
        q_mean: (q_sum / n) as f32,
        td_mean: (td_sum / n) as f32,
        mse: (sq_sum / n) as f32,
    };
    bufs.dq.clear();
    bufs.dq.extend(q.iter().zip(target).map(|(q, y)| grad_scale * (q - y) / b as f32));
    bufs.grad.resize(critic.params.len(), 0.0);
    critic.backward(cache, sa, &bufs.dq, Some(&mut bufs.grad), None);
    opt.step(&mut critic.params, &bufs.grad);
    stats
}

/// Buffers of [`deterministic_policy_step`].
#[derive(Debug, Clone, Default)]
pub(crate) struct PolicyBuffers {
    actor: Cache,
    critic: Cache,
    sa: Vec<f32>,
    dq: Vec<f32>,
    dsa: Vec<f32>,
    da: Vec<f32>,
    grad: Vec<f32>,
}

/// One Adam step of a deterministic `actor` on `-mean critic(s, actor(s))` over the
/// observations `obs` (`obs_dim` each): the critic's input gradient with respect to the action,
/// fed to the actor's backward pass. Returns that loss, `-mean Q(s, pi(s))`, before the step.
pub(crate) fn deterministic_policy_step(
    actor: &mut Mlp,
    opt: &mut Adam,
    critic: &Mlp,
    obs: &[f32],
    obs_dim: usize,
    act_dim: usize,
    bufs: &mut PolicyBuffers,
) -> f32 {
    let b = obs.len() / obs_dim;
    let pi = actor.forward(&mut bufs.actor, obs, b);
    concat(obs, pi, obs_dim, act_dim, &mut bufs.sa);
    let q = critic.forward(&mut bufs.critic, &bufs.sa, b);
    let loss = -(q.iter().map(|&q| f64::from(q)).sum::<f64>() / b.max(1) as f64) as f32;
    bufs.dq.clear();
    bufs.dq.resize(b, -1.0 / b as f32);
    bufs.dsa.resize(b * (obs_dim + act_dim), 0.0);
    critic.backward(&mut bufs.critic, &bufs.sa, &bufs.dq, None, Some(&mut bufs.dsa));
    bufs.da.clear();
    for row in bufs.dsa.chunks_exact(obs_dim + act_dim) {
        bufs.da.extend_from_slice(&row[obs_dim..]);
    }
    bufs.grad.resize(actor.params.len(), 0.0);
    actor.backward(&mut bufs.actor, obs, &bufs.da, Some(&mut bufs.grad), None);
    opt.step(&mut actor.params, &bufs.grad);
    loss
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;
    use rand_pcg::Pcg64;

    use super::*;
    use crate::nn::Output;

    #[test]
    fn critic_stats_are_the_batchs_figures_before_the_step() {
        let mut rng = Pcg64::seed_from_u64(3);
        let mut critic = Mlp::new(&[3, 8, 1], Output::Identity, &mut rng);
        let mut opt = Adam::new(critic.params.len(), 1e-2);
        let sa: Vec<f32> = (0..12).map(|i| (i as f32 * 0.37).sin()).collect();
        let target = [1.0f32, -0.5, 2.0, 0.25];
        // Q before the step, by a separate forward pass of a copy.
        let q: Vec<f64> = critic
            .clone()
            .forward(&mut Cache::default(), &sa, 4)
            .iter()
            .map(|&q| f64::from(q))
            .collect();
        let td: Vec<f64> = target.iter().zip(&q).map(|(&y, q)| f64::from(y) - q).collect();
        let stats = critic_step(
            &mut critic,
            &mut opt,
            &mut Cache::default(),
            &sa,
            &target,
            2.0,
            &mut CriticBuffers::default(),
        );
        let mean = |xs: &[f64]| xs.iter().sum::<f64>() / xs.len() as f64;
        assert!((f64::from(stats.q_mean) - mean(&q)).abs() < 1e-6);
        assert!((f64::from(stats.td_mean) - mean(&td)).abs() < 1e-6);
        let mse = mean(&td.iter().map(|d| d * d).collect::<Vec<_>>());
        assert!((f64::from(stats.mse) - mse).abs() < 1e-6);
        // The step moved the critic (the figures are of the moment before it).
        let after = critic.forward(&mut Cache::default(), &sa, 4)[0];
        assert_ne!(f64::from(after), q[0]);
    }
}
