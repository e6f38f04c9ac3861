//! The engine behind `rrs.ReplayStats`: rrs-std's [`ReplayStats`] (the exact statistics of a
//! ring buffer's rewards under eviction) and its [`BatchShaper`], used as rrs-std's learner
//! step uses them: push a reward, one step of the alpha rule; shape sampled batches with the
//! statistics of that moment.

use rrs_core::{Error, Statistics, Summary};
use rrs_std::{BatchShaper, ReplayStats, Reward};
use serde::{Deserialize, Serialize};

use crate::spec::{Spec, VariantCode};
use crate::stream::WINDOW_F64_LIMIT;

/// A replay buffer's reward statistics and the shaper of its sampled batches.
///
/// Deserializing checks that the stored options still make a valid shaper, and the same one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Unchecked<T>")]
#[serde(bound(
    serialize = "T::Sum: Serialize, T::Work: Serialize",
    deserialize = "T::Sum: Deserialize<'de>, T::Work: Deserialize<'de>"
))]
pub struct Replay<T: Reward> {
    spec: Spec,
    variant: VariantCode,
    stats: ReplayStats<T>,
    shaper: BatchShaper<T>,
}

/// A deserialized [`Replay`] before its check.
#[derive(Deserialize)]
#[serde(bound(deserialize = "T::Sum: Deserialize<'de>, T::Work: Deserialize<'de>"))]
struct Unchecked<T: Reward> {
    spec: Spec,
    variant: VariantCode,
    stats: ReplayStats<T>,
    shaper: BatchShaper<T>,
}

impl<T: Reward> TryFrom<Unchecked<T>> for Replay<T> {
    type Error = String;

    fn try_from(u: Unchecked<T>) -> Result<Self, String> {
        let fresh = Self::shaper(&u.spec, u.variant).map_err(|e| e.to_string())?;
        if fresh.config() != u.shaper.config() || fresh.variant() != u.shaper.variant() {
            return Err("replay statistics: the stored options do not match the shaper".into());
        }
        Ok(Self { spec: u.spec, variant: u.variant, stats: u.stats, shaper: u.shaper })
    }
}

impl<T: Reward> Replay<T> {
    /// Empty statistics over at most `capacity` rewards.
    ///
    /// # Errors
    /// A message for a capacity of 0 or above `u32::MAX`, or an option rrs-core refuses.
    pub fn new(capacity: usize, spec: Spec, variant: VariantCode) -> Result<Self, String> {
        let stats = ReplayStats::new(capacity).map_err(|e| e.to_string())?;
        let shaper = Self::shaper(&spec, variant).map_err(|e| e.to_string())?;
        Ok(Self { spec, variant, stats, shaper })
    }

    fn shaper(spec: &Spec, variant: VariantCode) -> Result<BatchShaper<T>, Error> {
        let config = spec.config::<T>()?;
        BatchShaper::with_options(
            variant.variant(spec.alpha),
            config.scale,
            config.eps,
            config.activation,
        )
    }

    /// The options.
    pub fn spec(&self) -> &Spec {
        &self.spec
    }

    /// The variant.
    pub fn variant(&self) -> VariantCode {
        self.variant
    }

    /// The statistics.
    pub fn stats(&self) -> &ReplayStats<T> {
        &self.stats
    }

    /// The current alpha (`None` for the variants without one).
    pub fn alpha(&self) -> Option<T> {
        self.shaper.alpha()
    }

    /// Pushes every reward in order, evicting the oldest once full, and after each one takes
    /// one step of the alpha rule.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for NaN or an infinity, [`Error::OutOfRange`] for an `f64` reward
    /// beyond `1e150`: checked first, so nothing changed.
    pub fn push(&mut self, rewards: &[T]) -> Result<(), Error> {
        if !T::all_finite(rewards) {
            return Err(Error::NonFinite);
        }
        if rewards.iter().any(|r| r.to_f64().abs() > WINDOW_F64_LIMIT) {
            return Err(Error::OutOfRange);
        }
        for &r in rewards {
            // Cannot fail: every reward is finite.
            self.stats.push(r)?;
            self.shaper.step(&self.stats);
        }
        Ok(())
    }

    /// Shapes sampled rewards in place with the statistics and alpha now.
    ///
    /// # Errors
    /// [`Error::Empty`] for empty statistics, [`Error::NonFinite`]: `rewards` untouched.
    pub fn shape(&self, rewards: &mut [T]) -> Result<(), Error> {
        self.shaper.shape_batch(&self.stats, rewards)
    }

    /// The statistics now.
    pub fn summary(&self) -> Option<Summary<T>> {
        self.stats.summary()
    }

    /// Forgets every reward and restarts the alpha rule.
    ///
    /// # Panics
    /// Never: the options were valid at construction.
    pub fn clear(&mut self) {
        self.stats.clear();
        self.shaper = Self::shaper(&self.spec, self.variant).expect("validated at construction");
    }
}
