//! A ring buffer of transitions, struct of arrays, with seeded uniform sampling into reusable
//! batches.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use rrs_core::Statistics;
use serde::{Deserialize, Serialize};

use crate::error::ReplayError;
use crate::replay_stats::ReplayStats;

/// One stored transition, borrowed from the buffer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transition<'a> {
    /// Observation `s`.
    pub obs: &'a [f32],
    /// Action `a`.
    pub action: &'a [f32],
    /// Raw reward `r` (never shaped: shaping happens per batch).
    pub reward: f32,
    /// Next observation `s'`.
    pub next_obs: &'a [f32],
    /// Whether `s'` is terminal (truncation by a time limit is not termination).
    pub terminated: bool,
}

/// A sampled batch in caller-owned, reusable storage: sampling writes into it and allocates
/// nothing.
///
/// Fields are row-major: `obs[i * obs_dim..(i + 1) * obs_dim]` is the observation of row `i`.
#[derive(Clone, Debug, PartialEq)]
pub struct Batch {
    /// The sampled ring positions.
    pub indices: Vec<usize>,
    /// Observations, `size * obs_dim`.
    pub obs: Vec<f32>,
    /// Actions, `size * act_dim`.
    pub actions: Vec<f32>,
    /// Raw rewards, `size` (shape them with [`crate::BatchShaper::shape_batch`]).
    pub rewards: Vec<f32>,
    /// Next observations, `size * obs_dim`.
    pub next_obs: Vec<f32>,
    /// `1 - terminated` as `f32`, `size`: the factor of the bootstrap term.
    pub not_done: Vec<f32>,
}

impl Batch {
    /// Storage for batches of `size` transitions.
    pub fn new(size: usize, obs_dim: usize, act_dim: usize) -> Self {
        Self {
            indices: vec![0; size],
            obs: vec![0.0; size * obs_dim],
            actions: vec![0.0; size * act_dim],
            rewards: vec![0.0; size],
            next_obs: vec![0.0; size * obs_dim],
            not_done: vec![0.0; size],
        }
    }

    /// Number of transitions in the batch.
    pub fn len(&self) -> usize {
        self.indices.len()
    }

    /// `true` for a batch of size 0.
    pub fn is_empty(&self) -> bool {
        self.indices.is_empty()
    }
}

/// A fixed-capacity ring buffer of transitions with exact statistics of its rewards.
///
/// * Storage: one contiguous `f32` array per field (struct of arrays); observations and actions
///   row-major. Memory is reserved at construction and touched only as transitions arrive, so a
///   capacity of `10^6` is cheap to create.
/// * Once full, each push overwrites the oldest transition, and the reward statistics
///   ([`ReplayStats`]) follow exactly.
/// * Sampling is uniform over the stored transitions, with replacement, by a seeded PCG-64
///   generator that the buffer owns (and a checkpoint saves).
///
/// # Examples
/// ```
/// use rrs_core::Statistics;
/// use rrs_std::{Batch, ReplayBuffer};
///
/// let mut buffer = ReplayBuffer::new(1000, 3, 1, 42).unwrap();
/// for t in 0..10 {
///     let obs = [t as f32, 0.0, 1.0];
///     buffer.push(&obs, &[0.5], t as f32, &obs, t == 9).unwrap();
/// }
/// let mut batch = Batch::new(4, 3, 1);
/// buffer.sample(&mut batch).unwrap();
/// assert!(batch.indices.iter().all(|&i| i < 10));
/// let s = buffer.stats().summary().unwrap();
/// assert_eq!((s.count, s.min, s.max, s.mean), (10, 0.0, 9.0, 4.5));
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Unchecked")]
pub struct ReplayBuffer {
    obs_dim: usize,
    act_dim: usize,
    obs: Vec<f32>,
    actions: Vec<f32>,
    next_obs: Vec<f32>,
    terminated: Vec<bool>,
    rewards: ReplayStats<f32>,
    rng: Pcg64,
}

/// The buffer as decoded, before its invariants are checked.
#[derive(Deserialize)]
struct Unchecked {
    obs_dim: usize,
    act_dim: usize,
    obs: Vec<f32>,
    actions: Vec<f32>,
    next_obs: Vec<f32>,
    terminated: Vec<bool>,
    rewards: ReplayStats<f32>,
    rng: Pcg64,
}

impl TryFrom<Unchecked> for ReplayBuffer {
    type Error = String;

    fn try_from(u: Unchecked) -> Result<Self, String> {
        let (n, capacity) = (u.rewards.len(), u.rewards.capacity());
        if capacity.checked_mul(u.obs_dim.max(u.act_dim)).is_none() {
            return Err(format!(
                "replay buffer: {capacity} transitions of dimensions {} and {} overflow memory",
                u.obs_dim, u.act_dim
            ));
        }
        let ok = u.obs.len() == n * u.obs_dim
            && u.next_obs.len() == n * u.obs_dim
            && u.actions.len() == n * u.act_dim
            && u.terminated.len() == n;
        if !ok {
            return Err(format!("replay buffer: field lengths do not match {n} transitions"));
        }
        // Nothing is reserved for the capacity the file states: the vectors hold what the file
        // holds and grow as transitions arrive (`push`).
        Ok(Self {
            obs_dim: u.obs_dim,
            act_dim: u.act_dim,
            obs: u.obs,
            actions: u.actions,
            next_obs: u.next_obs,
            terminated: u.terminated,
            rewards: u.rewards,
            rng: u.rng,
        })
    }
}

impl ReplayBuffer {
    /// An empty buffer for `capacity` transitions with `obs_dim`-dimensional observations and
    /// `act_dim`-dimensional actions; `seed` seeds the sampler.
    ///
    /// # Errors
    /// [`ReplayError::InvalidCapacity`] for a capacity of 0 or above `u32::MAX`.
    pub fn new(
        capacity: usize,
        obs_dim: usize,
        act_dim: usize,
        seed: u64,
    ) -> Result<Self, ReplayError> {
        let rewards = ReplayStats::new(capacity)?;
        let mut buffer = Self {
            obs_dim,
            act_dim,
            obs: Vec::new(),
            actions: Vec::new(),
            next_obs: Vec::new(),
            terminated: Vec::new(),
            rewards,
            rng: Pcg64::seed_from_u64(seed),
        };
        buffer.reserve(capacity);
        Ok(buffer)
    }

    fn reserve(&mut self, capacity: usize) {
        let more = |v: &Vec<f32>, total: usize| total.saturating_sub(v.len());
        self.obs.reserve_exact(more(&self.obs, capacity * self.obs_dim));
        self.next_obs.reserve_exact(more(&self.next_obs, capacity * self.obs_dim));
        self.actions.reserve_exact(more(&self.actions, capacity * self.act_dim));
        self.terminated.reserve_exact(capacity.saturating_sub(self.terminated.len()));
    }

    /// Stores a transition, overwriting the oldest one once full.
    ///
    /// # Errors
    /// [`ReplayError::Dimension`] for a slice of the wrong length, [`ReplayError::Reward`] for
    /// a NaN or infinite reward; in both cases nothing is stored.
    pub fn push(
        &mut self,
        obs: &[f32],
        action: &[f32],
        reward: f32,
        next_obs: &[f32],
        terminated: bool,
    ) -> Result<(), ReplayError> {
        let check = |field, found: usize, expected| {
            if found == expected {
                Ok(())
            } else {
                Err(ReplayError::Dimension { field, expected, found })
            }
        };
        check("observation", obs.len(), self.obs_dim)?;
        check("action", action.len(), self.act_dim)?;
        check("next observation", next_obs.len(), self.obs_dim)?;
        let pos = self.rewards.head();
        let full = self.rewards.is_full();
        self.rewards.push(reward)?;
        if full {
            let (o, a) = (pos * self.obs_dim, pos * self.act_dim);
            self.obs[o..o + self.obs_dim].copy_from_slice(obs);
            self.next_obs[o..o + self.obs_dim].copy_from_slice(next_obs);
            self.actions[a..a + self.act_dim].copy_from_slice(action);
            self.terminated[pos] = terminated;
        } else {
            if self.terminated.len() == self.terminated.capacity() {
                // Only after a load (`new` reserves the capacity): double, up to the capacity.
                let (len, capacity) = (self.terminated.len(), self.rewards.capacity());
                self.reserve(len + len.max(16).min(capacity - len));
            }
            self.obs.extend_from_slice(obs);
            self.next_obs.extend_from_slice(next_obs);
            self.actions.extend_from_slice(action);
            self.terminated.push(terminated);
        }
        Ok(())
    }

    /// Number of stored transitions.
    pub fn len(&self) -> usize {
        self.rewards.len()
    }

    /// `true` before the first push.
    pub fn is_empty(&self) -> bool {
        self.rewards.is_empty()
    }

    /// The largest number of transitions kept.
    pub fn capacity(&self) -> usize {
        self.rewards.capacity()
    }

    /// Observation dimension.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Action dimension.
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// Exact statistics of the stored (raw) rewards: use [`Statistics::summary`].
    pub fn stats(&self) -> &ReplayStats<f32> {
        &self.rewards
    }

    /// The transition at a ring position.
    ///
    /// # Panics
    /// When `index >= len()`.
    pub fn get(&self, index: usize) -> Transition<'_> {
        let (o, a) = (index * self.obs_dim, index * self.act_dim);
        Transition {
            obs: &self.obs[o..o + self.obs_dim],
            action: &self.actions[a..a + self.act_dim],
            reward: self.rewards.get(index),
            next_obs: &self.next_obs[o..o + self.obs_dim],
            terminated: self.terminated[index],
        }
    }

    /// Fills `out` with ring positions drawn uniformly (with replacement) by the buffer's
    /// seeded generator.
    ///
    /// # Errors
    /// [`ReplayError::Empty`] for an empty buffer (`out` is left untouched).
    pub fn sample_indices(&mut self, out: &mut [usize]) -> Result<(), ReplayError> {
        let len = self.len();
        if len == 0 {
            return Err(ReplayError::Empty);
        }
        for i in out {
            *i = self.rng.random_range(0..len);
        }
        Ok(())
    }

    /// Copies the transitions at `batch.indices` into the batch's fields.
    ///
    /// # Errors
    /// [`ReplayError::Dimension`] when the batch's fields do not match its size and the buffer's
    /// dimensions.
    ///
    /// # Panics
    /// When an index is out of range.
    pub fn gather(&self, batch: &mut Batch) -> Result<(), ReplayError> {
        let n = batch.indices.len();
        let fields = [
            ("batch observations", batch.obs.len(), n * self.obs_dim),
            ("batch actions", batch.actions.len(), n * self.act_dim),
            ("batch rewards", batch.rewards.len(), n),
            ("batch next observations", batch.next_obs.len(), n * self.obs_dim),
            ("batch not_done", batch.not_done.len(), n),
        ];
        for (field, found, expected) in fields {
            if found != expected {
                return Err(ReplayError::Dimension { field, expected, found });
            }
        }
        let (od, ad) = (self.obs_dim, self.act_dim);
        for (row, &i) in batch.indices.iter().enumerate() {
            batch.obs[row * od..(row + 1) * od].copy_from_slice(&self.obs[i * od..(i + 1) * od]);
            batch.next_obs[row * od..(row + 1) * od]
                .copy_from_slice(&self.next_obs[i * od..(i + 1) * od]);
            batch.actions[row * ad..(row + 1) * ad]
                .copy_from_slice(&self.actions[i * ad..(i + 1) * ad]);
            batch.rewards[row] = self.rewards.get(i);
            batch.not_done[row] = if self.terminated[i] { 0.0 } else { 1.0 };
        }
        Ok(())
    }

    /// Samples `batch.len()` transitions uniformly into the batch: [`sample_indices`] then
    /// [`gather`]. Allocates nothing.
    ///
    /// [`sample_indices`]: Self::sample_indices
    /// [`gather`]: Self::gather
    ///
    /// # Errors
    /// [`ReplayError::Empty`] for an empty buffer, [`ReplayError::Dimension`] for a batch built
    /// for other dimensions.
    pub fn sample(&mut self, batch: &mut Batch) -> Result<(), ReplayError> {
        let mut indices = core::mem::take(&mut batch.indices);
        let drawn = self.sample_indices(&mut indices);
        batch.indices = indices;
        drawn?;
        self.gather(batch)
    }

    /// Forgets every transition (the sampler's state is kept).
    pub fn clear(&mut self) {
        self.obs.clear();
        self.actions.clear();
        self.next_obs.clear();
        self.terminated.clear();
        self.rewards.clear();
    }
}
