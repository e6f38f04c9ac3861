//! Exact reward statistics of a replay buffer's current contents, with eviction.
//!
//! [`ReplayStats`] owns a ring of the last `capacity` rewards (the replay buffer's reward field)
//! and keeps their count, mean, population standard deviation (ddof 0), minimum and maximum up
//! to date in amortized O(1) per push:
//!
//! * minimum and maximum: fronts of two monotonic deques of ring positions, exact;
//! * mean and standard deviation, floats: [`ShiftedSums`], compensated `f64` sums of `r - K` and
//!   `(r - K)^2` around a shift `K`; the term removed on eviction is bit-identical to the term
//!   added on insertion, so only the summation's rounding remains, which the compensation keeps
//!   at the level of `f64` round-off of the result. For drift control the sums are rebuilt from
//!   the ring by a two-pass sum (shift `K` = the mean) every `capacity` pushes, and sooner when
//!   the contents have moved so far from `K`, relative to their spread, that cancellation would
//!   cost precision (`|mean - K| > 1024 std`); such an early rebuild waits until `len / 16`
//!   pushes have passed since the last one, so the cost stays O(1) amortized (at most 16 reward
//!   reads per push) and the variance is accurate to about `1e-10` relative otherwise;
//! * mean and standard deviation, fixed point: `rrs-core`'s exact integer sums
//!   ([`ExactMoments`](rrs_core::stats::moments::ExactMoments)), exact under eviction.
//!
//! NaN and infinite rewards are refused with [`Error::NonFinite`] and change nothing.

use std::collections::VecDeque;

use rrs_core::{Error, Statistics, Summary};

use crate::error::ReplayError;
use serde::{Deserialize, Serialize};

mod accumulator;
mod shifted;

pub use accumulator::{Accumulator, Reward};
pub use shifted::ShiftedSums;

/// The exact statistics of the last `capacity` rewards, with the rewards themselves in a ring.
///
/// Memory: `capacity * (size_of::<T>() + 8)` bytes at most once full (ring and two deques of
/// `u32` positions; the deques may round up to twice their length). Construction reserves at
/// most 65536 rewards and the ring doubles from there up to the capacity, so that any capacity
/// up to `u32::MAX` costs nothing up front; statistics loaded from a checkpoint start from what
/// it holds (a file's capacity field cannot ask for memory).
///
/// # Examples
/// ```
/// use rrs_core::Statistics;
/// use rrs_std::ReplayStats;
///
/// let mut stats = ReplayStats::<f32>::new(3).unwrap();
/// for r in [10.0, 1.0, 2.0, 3.0] {
///     stats.push(r).unwrap();
/// }
/// let s = stats.summary().unwrap(); // 10.0 was evicted
/// assert_eq!((s.count, s.min, s.max, s.mean), (3, 1.0, 3.0, 2.0));
/// assert!(stats.push(f32::NAN).is_err());
/// assert_eq!(stats.len(), 3);
/// ```
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(into = "Parts<T>", try_from = "Parts<T>")]
#[serde(bound(serialize = "T: Reward", deserialize = "T: Reward"))]
pub struct ReplayStats<T: Reward> {
    ring: Vec<T>,
    capacity: usize,
    /// Position the next reward goes to (the oldest reward once full).
    head: usize,
    acc: T::Acc,
    since_rebuild: usize,
    /// Positions whose rewards strictly decrease from front to back: the front is the maximum.
    max_queue: VecDeque<u32>,
    /// Positions whose rewards strictly increase from front to back: the front is the minimum.
    min_queue: VecDeque<u32>,
}

/// What a checkpoint stores of [`ReplayStats`]: the deques are a function of the ring and are
/// rebuilt on load; the float accumulator is not (it carries its rounding history), so it is
/// stored to resume bit-identically.
#[derive(Serialize, Deserialize)]
#[serde(bound(serialize = "T: Reward", deserialize = "T: Reward"))]
struct Parts<T: Reward> {
    capacity: u64,
    head: u64,
    ring: Vec<T>,
    acc: T::Acc,
    since_rebuild: u64,
}

impl<T: Reward> From<ReplayStats<T>> for Parts<T> {
    fn from(s: ReplayStats<T>) -> Self {
        Self {
            capacity: s.capacity as u64,
            head: s.head as u64,
            ring: s.ring,
            acc: s.acc,
            since_rebuild: s.since_rebuild as u64,
        }
    }
}

impl<T: Reward> TryFrom<Parts<T>> for ReplayStats<T> {
    type Error = String;

    fn try_from(p: Parts<T>) -> Result<Self, String> {
        let capacity = usize::try_from(p.capacity).map_err(|_| "capacity too large")?;
        if capacity == 0 || capacity > u32::MAX as usize {
            return Err(format!("reward statistics: capacity {capacity} out of range"));
        }
        let head = usize::try_from(p.head).map_err(|_| "head out of range")?;
        let len = p.ring.len();
        // `since_rebuild` resets when it reaches the capacity: a saved one is below it.
        let consistent = len <= capacity
            && p.since_rebuild < capacity as u64
            && head < capacity
            && (len == capacity || head == len)
            && p.acc.count() == len as u64
            && T::all_finite(&p.ring);
        if !consistent {
            return Err("reward statistics: inconsistent ring, head and counts".into());
        }
        if !acc_fits(&p.acc, &p.ring) {
            return Err("reward statistics: the stored sums do not fit the rewards".into());
        }
        // Nothing is reserved for the capacity a file states (5 bytes can ask for 48 GiB): the
        // ring and deques hold what the file holds and grow as rewards arrive (`push`).
        let mut stats = Self {
            ring: p.ring,
            capacity,
            head,
            acc: p.acc,
            since_rebuild: p.since_rebuild as usize,
            max_queue: VecDeque::new(),
            min_queue: VecDeque::new(),
        };
        stats.rebuild_queues();
        Ok(stats)
    }
}

/// Rewards reserved at construction (1 MiB of `f64` and deques); more as they arrive.
const RESERVE: usize = 1 << 16;

/// Whether a stored accumulator can be the one of `ring`: no NaN anywhere (a NaN makes it
/// unequal to itself), the empty one for no rewards, else a mean and std within `2^-20` of the
/// rewards' magnitude of those recomputed from them (rounding and drift stay far below that).
fn acc_fits<T: Reward>(acc: &T::Acc, ring: &[T]) -> bool {
    if acc != &acc.clone() {
        return false;
    }
    if ring.is_empty() {
        return acc == &T::Acc::empty();
    }
    let exact = T::Acc::of_slice(ring);
    let scale = ring.iter().fold(f64::MIN_POSITIVE, |m, r| m.max(r.to_f64().abs()));
    let close = |a: T, b: T| (a.to_f64() - b.to_f64()).abs() <= scale / (1u64 << 20) as f64;
    close(acc.mean(), exact.mean()) && close(acc.std(), exact.std())
}

impl<T: Reward> ReplayStats<T> {
    /// Empty statistics over at most `capacity` rewards.
    ///
    /// # Errors
    /// [`ReplayError::InvalidCapacity`] when `capacity` is 0 or above `u32::MAX` (positions are
    /// kept as `u32`).
    pub fn new(capacity: usize) -> Result<Self, ReplayError> {
        if capacity == 0 || capacity > u32::MAX as usize {
            return Err(ReplayError::InvalidCapacity { capacity });
        }
        // Up to RESERVE rewards up front; `push` grows the ring from there, doubling up to the
        // capacity (a capacity of u32::MAX asks for 48 GiB: an abort where it cannot be had).
        let reserve = capacity.min(RESERVE);
        Ok(Self {
            ring: Vec::with_capacity(reserve),
            capacity,
            head: 0,
            acc: T::Acc::empty(),
            since_rebuild: 0,
            max_queue: VecDeque::with_capacity(reserve),
            min_queue: VecDeque::with_capacity(reserve),
        })
    }

    /// The largest number of rewards kept.
    #[inline]
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Number of rewards kept now.
    #[inline]
    pub fn len(&self) -> usize {
        self.ring.len()
    }

    /// `true` before the first reward.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.ring.is_empty()
    }

    /// `true` once `capacity` rewards are kept (every push then evicts the oldest).
    #[inline]
    pub fn is_full(&self) -> bool {
        self.ring.len() == self.capacity
    }

    /// The position in the ring the next reward goes to (the oldest reward's, once full).
    #[inline]
    pub fn head(&self) -> usize {
        self.head
    }

    /// The rewards by ring position (not in arrival order once the ring has wrapped).
    #[inline]
    pub fn values(&self) -> &[T] {
        &self.ring
    }

    /// The reward at a ring position.
    ///
    /// # Panics
    /// When `position >= len()`.
    #[inline]
    pub fn get(&self, position: usize) -> T {
        self.ring[position]
    }

    /// The rewards in arrival order, oldest first.
    pub fn iter_oldest_first(&self) -> impl Iterator<Item = T> + '_ {
        let split = if self.is_full() { self.head } else { 0 };
        self.ring[split..].iter().chain(&self.ring[..split]).copied()
    }

    /// The mean/variance accumulator.
    pub fn accumulator(&self) -> &T::Acc {
        &self.acc
    }

    #[inline]
    fn at(&self, position: u32) -> T {
        self.ring[position as usize]
    }

    fn rebuild_queues(&mut self) {
        let positions: Vec<u32> = if self.is_full() {
            (self.head..self.capacity).chain(0..self.head).map(|p| p as u32).collect()
        } else {
            (0..self.ring.len()).map(|p| p as u32).collect()
        };
        self.max_queue.clear();
        self.min_queue.clear();
        for p in positions {
            self.enqueue(p);
        }
    }

    #[inline]
    fn enqueue(&mut self, position: u32) {
        let x = self.at(position);
        while self.max_queue.back().is_some_and(|&p| self.at(p) <= x) {
            self.max_queue.pop_back();
        }
        while self.min_queue.back().is_some_and(|&p| self.at(p) >= x) {
            self.min_queue.pop_back();
        }
        self.max_queue.push_back(position);
        self.min_queue.push_back(position);
    }
}

impl<T: Reward> Statistics<T> for ReplayStats<T> {
    #[inline]
    fn push(&mut self, x: T) -> Result<(), Error> {
        if !x.is_finite() {
            return Err(Error::NonFinite);
        }
        let pos = self.head;
        if self.ring.len() == self.capacity {
            let old = self.ring[pos];
            self.acc.pop(old);
            let p = pos as u32;
            if self.max_queue.front() == Some(&p) {
                self.max_queue.pop_front();
            }
            if self.min_queue.front() == Some(&p) {
                self.min_queue.pop_front();
            }
            self.ring[pos] = x;
        } else {
            if self.ring.len() == self.ring.capacity() {
                // Past what `new` or a load reserved: double, up to the capacity.
                let len = self.ring.len();
                self.ring.reserve_exact(len.max(16).min(self.capacity - len));
            }
            self.ring.push(x);
        }
        self.head = if pos + 1 == self.capacity { 0 } else { pos + 1 };
        self.enqueue(pos as u32);
        self.acc.push(x);
        if T::Acc::DRIFTS {
            self.since_rebuild += 1;
            let periodic = self.since_rebuild >= self.capacity;
            let early = self.since_rebuild * 16 >= self.ring.len() && self.acc.ill_conditioned();
            if periodic || early {
                self.acc = T::Acc::of_slice(&self.ring);
                self.since_rebuild = 0;
            }
        }
        Ok(())
    }

    #[inline]
    fn count(&self) -> u64 {
        self.ring.len() as u64
    }

    #[inline]
    fn summary(&self) -> Option<Summary<T>> {
        let max = self.at(*self.max_queue.front()?);
        let min = self.at(*self.min_queue.front()?);
        Some(Summary {
            count: self.count(),
            // Rounding may put the mean a hair outside the extremes.
            mean: self.acc.mean().max(min).min(max),
            std: self.acc.std(),
            min,
            max,
        })
    }

    #[inline]
    fn std(&self) -> Option<T> {
        (!self.ring.is_empty()).then(|| self.acc.std())
    }

    fn clear(&mut self) {
        self.ring.clear();
        self.head = 0;
        self.acc = T::Acc::empty();
        self.since_rebuild = 0;
        self.max_queue.clear();
        self.min_queue.clear();
    }
}

impl<T: Reward> PartialEq for ReplayStats<T> {
    /// Same capacity, same rewards in the same ring positions, same accumulator state.
    fn eq(&self, other: &Self) -> bool {
        self.capacity == other.capacity
            && self.head == other.head
            && self.since_rebuild == other.since_rebuild
            && self.acc == other.acc
            && self.ring == other.ring
    }
}
