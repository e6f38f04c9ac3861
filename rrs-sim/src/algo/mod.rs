//! The learners: [`td3`], [`sac`] and [`ddpg`], their shared hyperparameters ([`Hyper`]), and
//! [`Agent`], the one type the training loop drives (and a checkpoint stores).
//!
//! Actions are normalized to `[-1, 1]` per element everywhere inside the learners and in the
//! replay buffer (as Stable-Baselines3 does); [`to_env_action`] maps them to the task's bounds.
//! The rewards an update receives are the shaped ones: they enter the critic target and nothing
//! else (docs/algorithm.md §8).
use std::fmt;
use std::str::FromStr;

use rand::SeedableRng;
use rand_pcg::Pcg64;
use rrs_std::Batch;
use serde::{Deserialize, Serialize};

use crate::nn::{Adam, Mlp, Output};

pub mod ddpg;
pub mod sac;
mod steps;
pub mod td3;

pub use ddpg::Ddpg;
pub use sac::Sac;
pub use td3::Td3;

/// Which learner (written in lower case, as on the command line).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AlgoName {
    /// TD3 (Fujimoto et al. 2018).
    Td3,
    /// SAC with a learned temperature (Haarnoja et al. 2018, second version).
    Sac,
    /// DDPG as the "OurDDPG" variant of the TD3 reference code.
    Ddpg,
}

impl AlgoName {
    /// All three.
    pub const ALL: [AlgoName; 3] = [AlgoName::Td3, AlgoName::Sac, AlgoName::Ddpg];

    /// Lower-case name, as on the command line.
    pub const fn name(self) -> &'static str {
        match self {
            AlgoName::Td3 => "td3",
            AlgoName::Sac => "sac",
            AlgoName::Ddpg => "ddpg",
        }
    }
}

impl fmt::Display for AlgoName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for AlgoName {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        AlgoName::ALL.into_iter().find(|a| a.name().eq_ignore_ascii_case(s)).ok_or_else(|| {
            format!(
                "unknown algorithm `{s}`; valid algorithms: {}",
                AlgoName::ALL.map(AlgoName::name).join(", ")
            )
        })
    }
}

/// Hyperparameters of the learners (each uses the ones that apply to it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Hyper {
    /// Hidden layer widths of every network.
    pub hidden: Vec<usize>,
    /// Minibatch size.
    pub batch: usize,
    /// Discount.
    pub gamma: f32,
    /// Polyak coefficient of the target networks.
    pub tau: f32,
    /// Adam learning rate of the policy.
    pub actor_lr: f32,
    /// Adam learning rate of the critics.
    pub critic_lr: f32,
    /// TD3: standard deviation of the target policy smoothing noise (normalized actions).
    pub policy_noise: f32,
    /// TD3: clip of the smoothing noise.
    pub noise_clip: f32,
    /// TD3: critic updates per policy and target update.
    pub policy_delay: u32,
    /// TD3, DDPG: standard deviation of the Gaussian exploration noise (normalized actions).
    pub expl_noise: f32,
    /// SAC: initial temperature.
    pub init_temperature: f32,
    /// SAC: Adam learning rate of the log temperature.
    pub temperature_lr: f32,
    /// SAC: target entropy; `None` for `-dim(A)`.
    pub target_entropy: Option<f32>,
}

impl Hyper {
    /// Layer widths of a network from `inputs` through the hidden layers to `outputs`.
    pub fn layer_sizes(&self, inputs: usize, outputs: usize) -> Vec<usize> {
        let mut sizes = vec![inputs];
        sizes.extend(&self.hidden);
        sizes.push(outputs);
        sizes
    }

    /// The defaults of the papers and reference code for `algo`: 256-256 networks, batch 256,
    /// gamma 0.99, tau 0.005, Adam 3e-4 for every learner. For DDPG that is the current
    /// "OurDDPG" of the TD3 reference code (since its 2021 revision); [`Hyper::ddpg_pre2021`]
    /// gives the earlier one.
    pub fn defaults(_algo: AlgoName) -> Self {
        Self {
            hidden: vec![256, 256],
            batch: 256,
            gamma: 0.99,
            tau: 0.005,
            actor_lr: 3e-4,
            critic_lr: 3e-4,
            policy_noise: 0.2,
            noise_clip: 0.5,
            policy_delay: 2,
            expl_noise: 0.1,
            init_temperature: 1.0,
            temperature_lr: 3e-4,
            target_entropy: None,
        }
    }
}

/// What one [`Agent::update`] saw of its batch, before its parameters moved (logged at each
/// evaluation, and the TD error drives the `rc:value` centering).
///
/// With twin critics (TD3, SAC) the Q and TD figures are the first critic's, the loss the mean of
/// both critics' mean squared errors.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct UpdateStats {
    /// Batch mean of `Q(s, a)` on the stored actions.
    pub q_mean: f32,
    /// Batch mean of the TD error `y - Q(s, a)`, with `y` the target from the shaped rewards.
    pub td_mean: f32,
    /// Mean squared error of the critic against its target.
    pub critic_loss: f32,
    /// The policy loss of the last policy step (TD3 updates its policy every `policy_delay`
    /// steps; this is the latest one): `-mean Q(s, pi(s))` for TD3 and DDPG,
    /// `mean(tau log pi(a|s) - min_i Q_i(s, a))` for SAC. NaN before the first.
    pub actor_loss: f32,
}

impl Hyper {
    /// Hidden widths of the pre-2021 "OurDDPG" (400-300), the `--ddpg-pre2021` preset.
    pub const DDPG_PRE2021_HIDDEN: [usize; 2] = [400, 300];
    /// Adam learning rate of actor and critic of the pre-2021 "OurDDPG" (1e-3).
    pub const DDPG_PRE2021_LR: f32 = 1e-3;

    /// These hyperparameters with the pre-2021 "OurDDPG" networks and learning rates (400-300,
    /// Adam 1e-3 for actor and critic); everything else unchanged.
    pub fn ddpg_pre2021(mut self) -> Self {
        self.hidden = Self::DDPG_PRE2021_HIDDEN.to_vec();
        self.actor_lr = Self::DDPG_PRE2021_LR;
        self.critic_lr = Self::DDPG_PRE2021_LR;
        self
    }
}

/// A learner of any kind, with everything a checkpoint needs to continue it exactly.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[allow(clippy::large_enum_variant)] // One per run, never moved in a loop.
pub enum Agent {
    /// TD3.
    Td3(Td3),
    /// SAC.
    Sac(Sac),
    /// DDPG.
    Ddpg(Ddpg),
}

impl Agent {
    /// A fresh learner for `obs_dim` observations and `act_dim` actions, its networks and noise
    /// seeded by `seed`.
    pub fn new(algo: AlgoName, hyper: &Hyper, obs_dim: usize, act_dim: usize, seed: u64) -> Self {
        let mut rng = Pcg64::seed_from_u64(seed);
        match algo {
            AlgoName::Td3 => Agent::Td3(Td3::new(hyper, obs_dim, act_dim, &mut rng)),
            AlgoName::Sac => Agent::Sac(Sac::new(hyper, obs_dim, act_dim, &mut rng)),
            AlgoName::Ddpg => Agent::Ddpg(Ddpg::new(hyper, obs_dim, act_dim, &mut rng)),
        }
    }

    /// The action for one observation, normalized to `[-1, 1]`: with exploration noise
    /// (TD3, DDPG) or sampled (SAC) when `explore`, otherwise deterministic.
    pub fn act(&mut self, obs: &[f32], explore: bool, action: &mut [f32]) {
        match self {
            Agent::Td3(a) => a.act(obs, explore, action),
            Agent::Sac(a) => a.act(obs, explore, action),
            Agent::Ddpg(a) => a.act(obs, explore, action),
        }
    }

    /// One gradient step on `batch`, whose rewards are replaced by `rewards` (shaped); `last` is
    /// the previous step's figures (TD3 keeps their actor loss when it skips its policy step).
    pub fn update(&mut self, batch: &Batch, rewards: &[f32], last: &UpdateStats) -> UpdateStats {
        match self {
            Agent::Td3(a) => a.update(batch, rewards, last.actor_loss),
            Agent::Sac(a) => a.update(batch, rewards),
            Agent::Ddpg(a) => a.update(batch, rewards),
        }
    }

    /// Checks a loaded learner: of the learner `algo`, with the hyperparameters `hyper`, for
    /// `obs_dim` observations and `act_dim` actions, every network of the layer widths these
    /// give and with as many parameters, every optimizer of as many moments. A checkpoint
    /// whose checksum holds but whose learner does not fit its run (edited, or written by a
    /// buggy build) would otherwise index out of bounds at its first step.
    ///
    /// # Errors
    /// A message naming the part that does not fit.
    pub fn check(
        &self,
        algo: AlgoName,
        hyper: &Hyper,
        obs_dim: usize,
        act_dim: usize,
    ) -> Result<(), String> {
        match (self, algo) {
            (Agent::Td3(a), AlgoName::Td3) => a.check(hyper, obs_dim, act_dim),
            (Agent::Sac(a), AlgoName::Sac) => a.check(hyper, obs_dim, act_dim),
            (Agent::Ddpg(a), AlgoName::Ddpg) => a.check(hyper, obs_dim, act_dim),
            _ => Err(format!("a learner of another algorithm than {algo}")),
        }
    }

    /// SAC's temperature; `None` for the others.
    pub fn temperature(&self) -> Option<f32> {
        match self {
            Agent::Sac(a) => Some(a.temperature()),
            Agent::Td3(_) | Agent::Ddpg(_) => None,
        }
    }

    /// Multiply-adds of one [`Agent::update`] at batch size `batch`, averaged over the policy
    /// delay, counted by hand from the layer shapes (GEMM work only).
    pub fn macs_per_update(&self, batch: usize) -> f64 {
        match self {
            Agent::Td3(a) => a.macs_per_update(batch),
            Agent::Sac(a) => a.macs_per_update(batch),
            Agent::Ddpg(a) => a.macs_per_update(batch),
        }
    }
}

/// The actor of a loaded learner, as [`check_learner`] checks it.
pub(crate) struct ActorParts<'a> {
    net: &'a Mlp,
    opt: &'a Adam,
    target: Option<&'a Mlp>,
    /// Outputs per action coordinate.
    outputs_per_action: usize,
    output: Output,
}

impl<'a> ActorParts<'a> {
    /// A deterministic tanh policy, its optimizer and its target network (TD3, DDPG).
    pub(crate) fn deterministic(net: &'a Mlp, opt: &'a Adam, target: &'a Mlp) -> Self {
        let output = Output::Tanh;
        Self { net, opt, target: Some(target), outputs_per_action: 1, output }
    }

    /// A Gaussian policy's network (a mean and a log standard deviation per action coordinate,
    /// no activation) and its optimizer, without a target network (SAC).
    pub(crate) fn gaussian(net: &'a Mlp, opt: &'a Adam) -> Self {
        let output = Output::Identity;
        Self { net, opt, target: None, outputs_per_action: 2, output }
    }
}

/// A critic of a loaded learner: the network, its target network and its optimizer.
pub(crate) type CriticParts<'a> = (&'a Mlp, &'a Mlp, &'a Adam);

/// The part of [`Agent::check`] that every learner shares, in this order: its hyperparameters
/// (`own`) and dimensions (`own_dims`) against the run's, then the actor and its target
/// network, then each critic and its target network, every network against the layer widths
/// of `hyper`, every optimizer against its network.
///
/// # Errors
/// A message naming the first part that does not fit.
pub(crate) fn check_learner<'a>(
    own: &Hyper,
    own_dims: (usize, usize),
    hyper: &Hyper,
    (obs_dim, act_dim): (usize, usize),
    actor: ActorParts<'_>,
    critics: impl IntoIterator<Item = CriticParts<'a>>,
) -> Result<(), String> {
    use Output;
    if own != hyper {
        return Err("a learner of other hyperparameters than the run's".into());
    }
    if own_dims != (obs_dim, act_dim) {
        return Err(format!(
            "a learner of {} observations and {} actions, not {obs_dim} and {act_dim}",
            own_dims.0, own_dims.1
        ));
    }
    let actor_sizes = hyper.layer_sizes(obs_dim, actor.outputs_per_action * act_dim);
    let critic_sizes = hyper.layer_sizes(obs_dim + act_dim, 1);
    check_net("actor", actor.net, Some(actor.opt), &actor_sizes, actor.output)?;
    if let Some(target) = actor.target {
        check_net("actor target", target, None, &actor_sizes, actor.output)?;
    }
    for (net, target, opt) in critics {
        check_net("critic", net, Some(opt), &critic_sizes, Output::Identity)?;
        check_net("critic target", target, None, &critic_sizes, Output::Identity)?;
    }
    Ok(())
}

/// Checks one network of a loaded learner, and its optimizer when it has one.
fn check_net(
    what: &str,
    net: &Mlp,
    opt: Option<&Adam>,
    sizes: &[usize],
    output: Output,
) -> Result<(), String> {
    net.check(sizes, output).map_err(|e| format!("{what}: {e}"))?;
    opt.map_or(Ok(()), |o| o.check(net.params.len())).map_err(|e| format!("{what}: {e}"))
}

/// Maps a normalized action in `[-1, 1]` to the task's bounds (linearly).
pub fn to_env_action(normalized: &[f32], bounds: &[(f64, f64)], out: &mut [f64]) {
    for ((o, &a), &(lo, hi)) in out.iter_mut().zip(normalized).zip(bounds) {
        *o = lo + (f64::from(a) + 1.0) * 0.5 * (hi - lo);
    }
}

/// Adds clipped Gaussian exploration noise `N(0, sigma^2)` to a deterministic action in
/// `[-1, 1]` (TD3 and DDPG), drawing one normal per coordinate from `rng`, in order.
pub(crate) fn add_exploration_noise(action: &mut [f32], sigma: f32, rng: &mut Pcg64) {
    use rand::RngExt;
    for x in action.iter_mut() {
        let n: f32 = rng.sample(rand_distr::StandardNormal);
        *x = (*x + sigma * n).clamp(-1.0, 1.0);
    }
}

/// Writes `[obs | action]` row by row into `out` (`batch x (obs_dim + act_dim)`): a critic's
/// input.
pub(crate) fn concat(obs: &[f32], act: &[f32], obs_dim: usize, act_dim: usize, out: &mut Vec<f32>) {
    let batch = obs.len() / obs_dim;
    out.resize(batch * (obs_dim + act_dim), 0.0);
    for ((row, o), a) in out
        .chunks_exact_mut(obs_dim + act_dim)
        .zip(obs.chunks_exact(obs_dim))
        .zip(act.chunks_exact(act_dim))
    {
        row[..obs_dim].copy_from_slice(o);
        row[obs_dim..].copy_from_slice(a);
    }
}

/// MACs of one critic's full backward pass (parameter and hidden-input gradients) per sample.
pub(crate) fn backward_macs(sizes: &[usize], with_input_grad: bool) -> usize {
    let fwd: usize = sizes.windows(2).map(|w| w[0] * w[1]).sum();
    let first = sizes[0] * sizes[1];
    fwd + fwd - if with_input_grad { 0 } else { first }
}

#[cfg(test)]
mod tests {
    use super::{Agent, AlgoName, Hyper};
    use serde_json::{Value, json};

    /// `agent` as JSON, its random stream replaced by a small one (a `serde_json::Value` holds
    /// no 128-bit integer; the check does not read the stream).
    fn to_json(agent: &Agent, variant: &str) -> Value {
        let mut v: Value = serde_json::from_str(&serde_json::to_string(agent).unwrap()).unwrap();
        v[variant]["rng"] = json!({ "state": 1, "increment": 3 });
        v
    }

    /// `Agent::check` names the part of a loaded learner that does not fit its run: each
    /// network and optimizer of each learner, replaced in its serialized form by the one of a
    /// learner of other widths, is the error of that part, by the name its message gives it.
    #[test]
    fn check_names_the_part_of_a_learner_that_does_not_fit() {
        let hyper = Hyper { hidden: vec![4], ..Hyper::defaults(AlgoName::Td3) };
        let other = Hyper { hidden: vec![3], ..hyper.clone() };
        let (od, ad) = (5, 2);
        // A field and the name the message gives it; of an array field, the second element.
        let parts = [
            ("actor", "actor: "),
            ("actor_opt", "actor: "),
            ("actor_target", "actor target: "),
            ("critic", "critic: "),
            ("critic_opt", "critic: "),
            ("critic_target", "critic target: "),
            ("critics", "critic: "),
            ("critic_opts", "critic: "),
            ("critic_targets", "critic target: "),
            ("alpha_opt", "temperature: "),
        ];
        for (algo, variant) in
            [(AlgoName::Td3, "Td3"), (AlgoName::Sac, "Sac"), (AlgoName::Ddpg, "Ddpg")]
        {
            let fresh = Agent::new(algo, &hyper, od, ad, 1);
            let own = to_json(&fresh, variant);
            let back: Agent = serde_json::from_value(own.clone()).unwrap();
            back.check(algo, &hyper, od, ad).unwrap();
            let wrong = to_json(&Agent::new(algo, &other, od, ad, 2), variant);
            let mut checked = 0;
            for (field, name) in parts {
                if own[variant].get(field).is_none() {
                    continue;
                }
                // SAC's temperature has one parameter at any width: the actor's optimizer.
                let w = &wrong[variant][if field == "alpha_opt" { "actor_opt" } else { field }];
                let mut edited = own.clone();
                if w.is_array() {
                    edited[variant][field][1] = w[1].clone();
                } else {
                    edited[variant][field] = w.clone();
                }
                let agent: Agent = serde_json::from_value(edited).unwrap();
                let e = agent.check(algo, &hyper, od, ad).unwrap_err();
                assert!(e.starts_with(name), "{algo} with another {field}: {e}");
                checked += 1;
            }
            assert_eq!(checked, 6, "{algo}: parts checked");
            let e = fresh.check(algo, &hyper, od + 1, ad).unwrap_err();
            assert_eq!(e, "a learner of 5 observations and 2 actions, not 6 and 2");
            let e = fresh.check(algo, &other, od, ad).unwrap_err();
            assert_eq!(e, "a learner of other hyperparameters than the run's");
            let another = if algo == AlgoName::Sac { AlgoName::Td3 } else { AlgoName::Sac };
            let e = fresh.check(another, &hyper, od, ad).unwrap_err();
            assert_eq!(e, format!("a learner of another algorithm than {another}"));
        }
    }
}
