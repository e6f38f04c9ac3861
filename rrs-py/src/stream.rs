//! The stream shaper behind `rrs.Shaper`: rrs-core's [`Config`], [`AlphaState`] and moments
//! composed exactly as `rrs_core::Shaper` composes them, over running statistics or rrs-std's
//! exact windowed statistics, with a state that serializes.
//!
//! Why not `rrs_core::Shaper` itself: its running state (`RunningStats`, the alpha rule inside
//! `State`) can be read but not restored, so a pickled shaper could not resume bit-identically.
//! [`Running`] is `RunningStats`' three fields (rrs-core's moments accumulator and the
//! extremes) with its push, summary and std; the tests compare every result, bit for bit, with
//! `rrs_core::Shaper<T, RunningStats<T>>`.

use rrs_core::stats::moments::Moments;
use rrs_core::{AlphaState, Config, Error, Statistics, Summary};
use rrs_std::{ReplayStats, Reward};
use serde::{Deserialize, Serialize};

use crate::spec::Spec;

/// Count, mean, std, min and max of every reward pushed: rrs-core's `RunningStats`, with its
/// fields in the open so that they serialize.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound(serialize = "T::Moments: Serialize", deserialize = "T::Moments: Deserialize<'de>"))]
pub struct Running<T: Reward> {
    moments: T::Moments,
    min: T,
    max: T,
}

impl<T: Reward> Default for Running<T> {
    fn default() -> Self {
        Self { moments: <T::Moments as Moments<T>>::EMPTY, min: T::MAX, max: T::MIN }
    }
}

impl<T: Reward> Statistics<T> for Running<T> {
    #[inline]
    fn push(&mut self, x: T) -> Result<(), Error> {
        if !x.is_finite() {
            return Err(Error::NonFinite);
        }
        let mut moments = self.moments;
        moments.push(x);
        if !moments.is_finite() {
            return Err(Error::OutOfRange);
        }
        self.moments = moments;
        self.min = self.min.min(x);
        self.max = self.max.max(x);
        Ok(())
    }

    #[inline]
    fn count(&self) -> u64 {
        self.moments.count()
    }

    #[inline]
    fn summary(&self) -> Option<Summary<T>> {
        (self.count() > 0).then(|| {
            let (mean, std) = self.moments.mean_std();
            Summary {
                count: self.count(),
                mean: mean.max(self.min).min(self.max),
                std,
                min: self.min,
                max: self.max,
            }
        })
    }

    #[inline]
    fn std(&self) -> Option<T> {
        (self.count() > 0).then(|| self.moments.std())
    }

    fn clear(&mut self) {
        *self = Self::default();
    }
}

/// Running statistics or the exact statistics of the last `window` rewards.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound(serialize = "T::Moments: Serialize", deserialize = "T::Moments: Deserialize<'de>"))]
pub enum Stats<T: Reward> {
    /// Every reward observed.
    Running(Running<T>),
    /// rrs-std's ring statistics, exact under eviction.
    Window(ReplayStats<T>),
}

impl<T: Reward> Stats<T> {
    fn push(&mut self, x: T) -> Result<(), Error> {
        match self {
            Self::Running(s) => s.push(x),
            Self::Window(s) => s.push(x),
        }
    }

    /// The statistics now, `None` when empty.
    pub fn summary(&self) -> Option<Summary<T>> {
        match self {
            Self::Running(s) => s.summary(),
            Self::Window(s) => s.summary(),
        }
    }

    fn clear(&mut self) {
        match self {
            Self::Running(s) => s.clear(),
            Self::Window(s) => s.clear(),
        }
    }

    /// The window's length, `None` for running statistics.
    pub fn window(&self) -> Option<usize> {
        match self {
            Self::Running(_) => None,
            Self::Window(s) => Some(s.capacity()),
        }
    }
}

/// Largest magnitude a windowed `f64` statistic takes: beyond it the `f64` sums of squares
/// of rrs-std's ring could overflow ([`Error::OutOfRange`] instead).
pub const WINDOW_F64_LIMIT: f64 = 1e150;

/// One reward stream's shaper: configuration, statistics and the alpha rule's state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound(
    serialize = "T::Moments: Serialize, T::Sum: Serialize, T::Work: Serialize",
    deserialize = "T::Moments: Deserialize<'de>, T::Sum: Deserialize<'de>, T::Work: Deserialize<'de>"
))]
pub struct Stream<T: Reward> {
    spec: Spec,
    #[serde(skip, default = "Config::new")]
    config: Config<T>,
    stats: Stats<T>,
    alpha: AlphaState<T>,
}

impl<T: Reward> Stream<T> {
    /// A shaper with empty statistics: running ones for `window = None`.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] for a bad option; a window of 0 or above `u32::MAX` is one too
    /// (as a zero window).
    pub fn new(spec: Spec, window: Option<usize>) -> Result<Self, Error> {
        let config = spec.config::<T>()?;
        let stats = match window {
            None => Stats::Running(Running::default()),
            Some(n) => {
                Stats::Window(ReplayStats::new(n).map_err(|_| rrs_core::ConfigError::ZeroWindow)?)
            }
        };
        Ok(Self { spec, config, stats, alpha: AlphaState::new(&config.alpha) })
    }

    /// After deserializing: the configuration from the spec (checked again).
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] for a spec that does not validate.
    pub fn restore(mut self) -> Result<Self, Error> {
        self.config = self.spec.config::<T>()?;
        Ok(self)
    }

    /// The options.
    pub fn spec(&self) -> &Spec {
        &self.spec
    }

    /// The statistics.
    pub fn stats(&self) -> &Stats<T> {
        &self.stats
    }

    /// The current alpha.
    pub fn alpha(&self) -> T {
        self.alpha.alpha()
    }

    /// Checks a batch before anything is pushed: finite, and within a float window's range.
    fn check(&self, rewards: &[T]) -> Result<(), Error> {
        if !T::all_finite(rewards) {
            return Err(Error::NonFinite);
        }
        if self.stats.window().is_some()
            && rewards.iter().any(|r| r.to_f64().abs() > WINDOW_F64_LIMIT)
        {
            return Err(Error::OutOfRange);
        }
        Ok(())
    }

    /// Observes one reward: statistics, then one step of the alpha rule with their std
    /// (`rrs_core::Shaper::observe`). Returns the statistics after it.
    fn observe_one(&mut self, r: T) -> Result<Summary<T>, Error> {
        self.stats.push(r)?;
        let summary = self.stats.summary().ok_or(Error::Empty)?;
        self.alpha.step(&self.config.alpha, Some(summary.std), self.config.activation);
        Ok(summary)
    }

    /// Runs `f` on `self`; on error restores the state it had before (statistics and alpha).
    fn atomic<R>(&mut self, f: impl FnOnce(&mut Self) -> Result<R, Error>) -> Result<R, Error> {
        let saved = match &self.stats {
            // Small and Copy: keep a copy. A window's pushes cannot fail after `check`.
            Stats::Running(s) => Some((*s, self.alpha)),
            Stats::Window(_) => None,
        };
        let result = f(self);
        if result.is_err()
            && let Some((stats, alpha)) = saved
        {
            self.stats = Stats::Running(stats);
            self.alpha = alpha;
        }
        result
    }

    /// Observes every reward in order.
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::OutOfRange`]: nothing changed.
    pub fn observe(&mut self, rewards: &[T]) -> Result<(), Error> {
        self.check(rewards)?;
        self.atomic(|s| rewards.iter().try_for_each(|&r| s.observe_one(r).map(|_| ())))
    }

    /// Shapes every reward in place with the statistics and alpha now; changes no state.
    ///
    /// # Errors
    /// [`Error::Empty`] before the first observation, [`Error::NonFinite`]; `rewards` is then
    /// untouched.
    pub fn shape(&self, rewards: &mut [T]) -> Result<(), Error> {
        let summary = self.stats.summary().ok_or(Error::Empty)?;
        self.config.shape_batch_with(&summary, self.alpha.alpha(), rewards)
    }

    /// For each reward in order: observe it, then shape it with the statistics and alpha after
    /// it (`rrs_core::Shaper::step`). In place.
    ///
    /// # Errors
    /// As [`observe`](Self::observe): nothing changed, `rewards` untouched.
    pub fn step(&mut self, rewards: &mut [T]) -> Result<(), Error> {
        self.check(rewards)?;
        let mut out = rewards.to_vec();
        self.atomic(|s| {
            for y in &mut out {
                let summary = s.observe_one(*y)?;
                *y = s.config.shape_with(&summary, s.alpha.alpha(), *y)?;
            }
            Ok(())
        })?;
        rewards.copy_from_slice(&out);
        Ok(())
    }

    /// Forgets every reward and restarts the alpha rule.
    pub fn reset(&mut self) {
        self.stats.clear();
        self.alpha = AlphaState::new(&self.config.alpha);
    }
}
