//! The stream shaper behind `rrs.Shaper`: `rrs_core::Shaper` itself, over running statistics
//! (rrs-core's `RunningStats`) or rrs-std's exact statistics of the last `window` rewards,
//! with the options it was made from, so that it serializes and resumes bit-identically
//! (through rrs-core's serde derives and `Shaper::from_state`).

use rrs_core::{Error, RunningStats, Shaper, State, Statistics, Summary};
use rrs_std::{ReplayStats, Reward};
use serde::{Deserialize, Serialize};

use crate::spec::Spec;

/// Running statistics or the exact statistics of the last `window` rewards.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound(serialize = "T::Moments: Serialize", deserialize = "T::Moments: Deserialize<'de>"))]
pub enum Stats<T: Reward> {
    /// Every reward observed: rrs-core's running statistics.
    Running(RunningStats<T>),
    /// rrs-std's ring statistics, exact under eviction.
    Window(ReplayStats<T>),
}

impl<T: Reward> Stats<T> {
    /// The window's length, `None` for running statistics.
    pub fn window(&self) -> Option<usize> {
        match self {
            Self::Running(_) => None,
            Self::Window(s) => Some(s.capacity()),
        }
    }
}

impl<T: Reward> Statistics<T> for Stats<T> {
    #[inline]
    fn push(&mut self, x: T) -> Result<(), Error> {
        match self {
            Self::Running(s) => s.push(x),
            Self::Window(s) => s.push(x),
        }
    }

    #[inline]
    fn count(&self) -> u64 {
        match self {
            Self::Running(s) => s.count(),
            Self::Window(s) => s.count(),
        }
    }

    #[inline]
    fn summary(&self) -> Option<Summary<T>> {
        match self {
            Self::Running(s) => s.summary(),
            Self::Window(s) => s.summary(),
        }
    }

    #[inline]
    fn std(&self) -> Option<T> {
        match self {
            Self::Running(s) => s.std(),
            Self::Window(s) => s.std(),
        }
    }

    fn clear(&mut self) {
        match self {
            Self::Running(s) => s.clear(),
            Self::Window(s) => s.clear(),
        }
    }
}

/// Largest magnitude a windowed `f64` statistic takes: beyond it the `f64` sums of squares
/// of rrs-std's ring could overflow ([`Error::OutOfRange`] instead).
pub const WINDOW_F64_LIMIT: f64 = 1e150;

/// One reward stream's shaper: rrs-core's `Shaper` and the options it was made from.
///
/// Serialized as the options and the shaper's running [`State`] (statistics and alpha rule);
/// deserializing validates the options again and resumes with `Shaper::from_state`.
#[derive(Clone, Debug, Deserialize)]
#[serde(try_from = "Parts<T>")]
#[serde(bound(deserialize = "T::Moments: Deserialize<'de>, T::Sum: Deserialize<'de>, \
                             T::Work: Deserialize<'de>"))]
pub struct Stream<T: Reward> {
    spec: Spec,
    shaper: Shaper<T, Stats<T>>,
}

/// What a serialized [`Stream`] holds.
#[derive(Deserialize)]
#[serde(bound(deserialize = "T::Moments: Deserialize<'de>, T::Sum: Deserialize<'de>, \
                             T::Work: Deserialize<'de>"))]
struct Parts<T: Reward> {
    spec: Spec,
    state: State<T, Stats<T>>,
}

/// [`Parts`] borrowed from a stream, to serialize it without a copy.
#[derive(Serialize)]
#[serde(bound(serialize = "T::Moments: Serialize, T::Sum: Serialize, T::Work: Serialize"))]
struct PartsRef<'a, T: Reward> {
    spec: &'a Spec,
    state: &'a State<T, Stats<T>>,
}

impl<T: Reward> Serialize for Stream<T>
where
    T::Moments: Serialize,
    T::Sum: Serialize,
    T::Work: Serialize,
{
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        PartsRef { spec: &self.spec, state: self.shaper.state() }.serialize(serializer)
    }
}

impl<T: Reward> TryFrom<Parts<T>> for Stream<T> {
    type Error = String;

    fn try_from(p: Parts<T>) -> Result<Self, String> {
        let config = p.spec.config::<T>().map_err(|e| e.to_string())?;
        let shaper = Shaper::from_state(config, p.state)
            .map_err(|e| format!("shaper state does not fit its options: {e}"))?;
        Ok(Self { spec: p.spec, shaper })
    }
}

impl<T: Reward> PartialEq for Stream<T> {
    /// Same options and the same running state (the configuration follows from the options).
    fn eq(&self, other: &Self) -> bool {
        self.spec == other.spec && self.shaper.state() == other.shaper.state()
    }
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
            None => Stats::Running(RunningStats::new()),
            Some(n) => {
                Stats::Window(ReplayStats::new(n).map_err(|_| rrs_core::ConfigError::ZeroWindow)?)
            }
        };
        Ok(Self { spec, shaper: Shaper::with_stats(config, stats)? })
    }

    /// The options.
    pub fn spec(&self) -> &Spec {
        &self.spec
    }

    /// The statistics.
    pub fn stats(&self) -> &Stats<T> {
        self.shaper.stats()
    }

    /// The running state (statistics and alpha rule), as it serializes.
    pub fn state(&self) -> &State<T, Stats<T>> {
        self.shaper.state()
    }

    /// The current alpha.
    pub fn alpha(&self) -> T {
        self.shaper.alpha()
    }

    /// Checks a batch before anything is pushed: finite, and within a float window's range.
    fn check(&self, rewards: &[T]) -> Result<(), Error> {
        if !T::all_finite(rewards) {
            return Err(Error::NonFinite);
        }
        if self.stats().window().is_some()
            && rewards.iter().any(|r| r.to_f64().abs() > WINDOW_F64_LIMIT)
        {
            return Err(Error::OutOfRange);
        }
        Ok(())
    }

    /// Runs `f` on the shaper; on error restores the state it had before.
    fn atomic<R>(
        &mut self,
        f: impl FnOnce(&mut Shaper<T, Stats<T>>) -> Result<R, Error>,
    ) -> Result<R, Error> {
        // Running statistics are small (no heap): keep a copy, for a reward whose sums would
        // overflow. A window's pushes cannot fail after `check`.
        let saved = matches!(self.stats(), Stats::Running(_)).then(|| self.shaper.clone());
        let result = f(&mut self.shaper);
        if result.is_err()
            && let Some(shaper) = saved
        {
            self.shaper = shaper;
        }
        result
    }

    /// Observes every reward in order (`rrs_core::Shaper::observe` each).
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::OutOfRange`]: nothing changed.
    pub fn observe(&mut self, rewards: &[T]) -> Result<(), Error> {
        self.check(rewards)?;
        self.atomic(|s| rewards.iter().try_for_each(|&r| s.observe(r)))
    }

    /// Shapes every reward in place with the statistics and alpha now; changes no state.
    ///
    /// # Errors
    /// [`Error::Empty`] before the first observation, [`Error::NonFinite`]; `rewards` is then
    /// untouched.
    pub fn shape(&self, rewards: &mut [T]) -> Result<(), Error> {
        self.shaper.shape_batch(rewards)
    }

    /// For each reward in order: observe it, then shape it with the statistics and alpha after
    /// it (`rrs_core::Shaper::step`). In place.
    ///
    /// # Errors
    /// As [`observe`](Self::observe): nothing changed, `rewards` untouched.
    pub fn step(&mut self, rewards: &mut [T]) -> Result<(), Error> {
        self.check(rewards)?;
        let mut out = rewards.to_vec();
        self.atomic(|s| out.iter_mut().try_for_each(|y| s.step(*y).map(|v| *y = v)))?;
        rewards.copy_from_slice(&out);
        Ok(())
    }

    /// Forgets every reward and restarts the alpha rule.
    pub fn reset(&mut self) {
        self.shaper.reset();
    }
}
