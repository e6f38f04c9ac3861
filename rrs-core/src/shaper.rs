//! The shaper: configuration apart from running state; `observe`, `shape`, `shape_batch`.

use crate::activation::{Activation, f_alpha_inv, inverse};
use crate::alpha::{Adaptive, AlphaRule, AlphaState};
use crate::error::{ConfigError, Error};
use crate::normalize::{Scale, normalize, normalize_with};
use crate::num::Real;
use crate::stats::{RunningStats, Statistics, Summary};

/// Rewards per block of the batch loop (see [`Config::shape_batch_with`]).
const BATCH_BLOCK: usize = 16;

/// Everything that is chosen, nothing that runs: scale mode, scale floor, alpha rule and
/// activation. The statistics kind is the shaper's type parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config<T> {
    /// How `scale_D` is computed (default [`Scale::Max`], the paper's).
    pub scale: Scale,
    /// Floor of `scale_D` (default [`Real::DEFAULT_EPS`]: `1e-8`, or one LSB).
    pub eps: T,
    /// Fixed or adaptive alpha (default [`AlphaRule::REFERENCE`]).
    pub alpha: AlphaRule<T>,
    /// Evaluation of the activation (default exact in floats, rational in fixed point).
    pub activation: Activation,
}

impl<T: Real> Config<T> {
    /// The paper's defaults: scale `max_D`, eps `1e-8` (one LSB in fixed point), adaptive alpha
    /// with window 100_000 in `[0.5, 1.0]`.
    pub const fn new() -> Self {
        Self {
            scale: Scale::Max,
            eps: T::DEFAULT_EPS,
            alpha: AlphaRule::REFERENCE,
            activation: Activation::default_for::<T>(),
        }
    }

    /// With this scale mode.
    #[must_use]
    pub const fn with_scale(mut self, scale: Scale) -> Self {
        self.scale = scale;
        self
    }

    /// With this scale floor.
    #[must_use]
    pub const fn with_eps(mut self, eps: T) -> Self {
        self.eps = eps;
        self
    }

    /// With a constant alpha.
    #[must_use]
    pub const fn with_fixed_alpha(mut self, alpha: T) -> Self {
        self.alpha = AlphaRule::Fixed(alpha);
        self
    }

    /// With the adaptive rule over `window` steps within `[min, max]`.
    #[must_use]
    pub const fn with_adaptive_alpha(mut self, window: u32, min: T, max: T) -> Self {
        self.alpha = AlphaRule::Adaptive(Adaptive { window, min, max });
        self
    }

    /// With this evaluation of the activation.
    #[must_use]
    pub const fn with_activation(mut self, activation: Activation) -> Self {
        self.activation = activation;
        self
    }

    /// Checks every parameter.
    ///
    /// # Errors
    /// A [`ConfigError`] naming the first bad parameter.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(self.eps.is_finite() && self.eps > T::ZERO) {
            return Err(ConfigError::EpsNotPositive);
        }
        if self.activation == Activation::Exact && !T::HAS_EXACT {
            return Err(ConfigError::ExactNeedsFloat);
        }
        self.alpha.validate()
    }

    /// Shapes `r` with given statistics and alpha: `f_alpha((r - mean_D) / scale_D)`. This is the
    /// stateless heart of [`Shaper::shape`], for callers that keep statistics elsewhere (a
    /// replay buffer).
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a NaN or infinite `r`;
    /// [`ConfigError::AlphaNotPositive`] (as [`Error::InvalidConfig`]) for an `alpha` that is not
    /// finite and `> 0`.
    #[inline]
    pub fn shape_with(&self, stats: &Summary<T>, alpha: T, r: T) -> Result<T, Error> {
        if !crate::activation::alpha_valid(alpha) {
            return Err(ConfigError::AlphaNotPositive.into());
        }
        if !r.is_finite() {
            return Err(Error::NonFinite);
        }
        Ok(self.shape_finite(stats, alpha, inverse(alpha), r))
    }

    /// Shapes a batch in place with given statistics and alpha, like [`shape_with`] for each
    /// reward, but with the scale and `1 / alpha` computed once: with the rational activation in
    /// floats the loop has no branch and no call, and vectorizes.
    ///
    /// [`shape_with`]: Self::shape_with
    ///
    /// # Errors
    /// [`Error::NonFinite`] if any reward is NaN or infinite, [`ConfigError::AlphaNotPositive`]
    /// (as [`Error::InvalidConfig`]) for an invalid `alpha`; the slice is then left untouched.
    pub fn shape_batch_with(
        &self,
        stats: &Summary<T>,
        alpha: T,
        rewards: &mut [T],
    ) -> Result<(), Error> {
        if !crate::activation::alpha_valid(alpha) {
            return Err(ConfigError::AlphaNotPositive.into());
        }
        self.shape_batch_inv(stats, alpha, inverse(alpha), rewards)
    }

    fn shape_batch_inv(
        &self,
        stats: &Summary<T>,
        alpha: T,
        inv_alpha: T::Work,
        rewards: &mut [T],
    ) -> Result<(), Error> {
        if !T::all_finite(rewards) {
            return Err(Error::NonFinite);
        }
        let (mean, scale) = (stats.mean, self.scale.of(stats, self.eps));
        let x = |r: T| normalize_with(r, mean, scale);
        // One loop per activation, so that the choice is not made inside the loop.
        match self.activation {
            Activation::Exact => {
                for r in rewards {
                    *r = f_alpha_inv(x(*r), alpha, inv_alpha, Activation::Exact);
                }
            }
            Activation::Rational => {
                // Blocks of BATCH_BLOCK: the compiler vectorizes the inner loop into several
                // vectors whose long dependency chains (two polynomials, two divisions)
                // interleave. Each reward's arithmetic is unchanged.
                let shape =
                    |r: &mut T| *r = f_alpha_inv(x(*r), alpha, inv_alpha, Activation::Rational);
                let (blocks, rest) = rewards.as_chunks_mut::<BATCH_BLOCK>();
                for block in blocks {
                    block.iter_mut().for_each(shape);
                }
                rest.iter_mut().for_each(shape);
            }
        }
        Ok(())
    }

    /// `shape_with` for a finite reward and a precomputed `1 / alpha`.
    #[cfg_attr(not(target_pointer_width = "32"), inline(always))]
    #[cfg_attr(target_pointer_width = "32", inline)]
    fn shape_finite(&self, stats: &Summary<T>, alpha: T, inv_alpha: T::Work, r: T) -> T {
        let x = normalize(r, stats, self.scale, self.eps);
        f_alpha_inv(x, alpha, inv_alpha, self.activation)
    }
}

impl<T: Real> Default for Config<T> {
    fn default() -> Self {
        Self::new()
    }
}

/// The running state: statistics and the alpha rule (no configuration).
///
/// For `Shaper<f32>` (running statistics) this is 48 bytes, for `I16F16` 56 (the tests assert
/// `f32` within 64 bytes, `embedded/check-size` `I16F16` under 64 on the Cortex-M0).
///
/// With the `serde` feature it serializes (statistics `S` permitting), and
/// [`Shaper::from_state`] resumes a shaper from it.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "S: serde::Serialize, T: serde::Serialize, T::Sum: serde::Serialize, \
                     T::Work: serde::Serialize",
        deserialize = "S: serde::Deserialize<'de>, T: serde::Deserialize<'de>, \
                       T::Sum: serde::Deserialize<'de>, T::Work: serde::Deserialize<'de>"
    ))
)]
pub struct State<T: Real, S> {
    /// The reward statistics.
    pub stats: S,
    /// The alpha rule's state.
    pub alpha: AlphaState<T>,
}

/// Rational Reward Shaping for one reward stream.
///
/// Contract for one step of the stream: [`observe`](Self::observe) the reward `r_t` (statistics
/// and alpha now include it), then [`shape`](Self::shape) it; [`step`](Self::step) does both.
/// `shape` and [`shape_batch`](Self::shape_batch) change nothing, so a learner can shape any
/// number of sampled batches between observations.
///
/// # Examples
/// ```
/// use rrs_core::{Config, Shaper};
///
/// let mut shaper = Shaper::<f32>::new(Config::new().with_adaptive_alpha(4, 0.5, 1.0)).unwrap();
/// for r in [0.5, 1.0, -0.25, 2.0, 1.5] {
///     let shaped = shaper.step(r).unwrap();
///     assert!(shaped > 0.0);
/// }
/// let mut batch = [0.0, 1.0, 2.0];
/// shaper.shape_batch(&mut batch).unwrap();
/// assert!(batch[0] < batch[1] && batch[1] < batch[2]);
/// assert!(shaper.alpha() > 0.75 && shaper.alpha() <= 1.0);
/// ```
///
/// Fixed point, for cores without an FPU:
/// ```
/// use fixed::types::I16F16;
/// use rrs_core::{Config, Shaper, WindowStats};
///
/// let config = Config::<I16F16>::new().with_fixed_alpha(I16F16::ONE);
/// let mut shaper = Shaper::<I16F16, WindowStats<I16F16, 64>>::new(config).unwrap();
/// let y = shaper.step(I16F16::from_num(3)).unwrap();
/// assert!(y > I16F16::ZERO);
/// ```
#[derive(Clone, Debug)]
pub struct Shaper<T: Real, S = RunningStats<T>> {
    config: Config<T>,
    state: State<T, S>,
}

impl<T: Real, S: Statistics<T> + Default> Shaper<T, S> {
    /// A shaper with empty statistics.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] when [`Config::validate`] fails.
    pub fn new(config: Config<T>) -> Result<Self, Error> {
        Self::with_stats(config, S::default())
    }
}

impl<T: Real, S: Statistics<T>> Shaper<T, S> {
    /// A shaper starting from existing statistics (alpha starts afresh).
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] when [`Config::validate`] fails.
    pub fn with_stats(config: Config<T>, stats: S) -> Result<Self, Error> {
        config.validate()?;
        Ok(Self { state: State { stats, alpha: AlphaState::new(&config.alpha) }, config })
    }

    /// A shaper resuming from a running state that [`state`](Self::state) returned (a
    /// checkpoint's, for example): it continues exactly where that shaper was, provided
    /// `config` is the one it ran with.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] when [`Config::validate`] fails, [`Error::StateMismatch`] when
    /// the state's alpha rule cannot come from `config`'s: another alpha than the fixed one, or
    /// for the adaptive rule an alpha that is not finite and `> 0` or a step count past the
    /// window.
    ///
    /// # Examples
    /// ```
    /// use rrs_core::{Config, Shaper};
    ///
    /// let config = Config::<f32>::new().with_adaptive_alpha(3, 0.5, 1.0);
    /// let mut a = Shaper::<f32>::new(config).unwrap();
    /// for r in [1.0, 2.0, 4.0, 8.0] {
    ///     a.observe(r).unwrap();
    /// }
    /// let mut b = Shaper::<f32>::from_state(config, a.state().clone()).unwrap();
    /// assert_eq!(a.step(3.0), b.step(3.0));
    /// assert_eq!(a.alpha(), b.alpha());
    /// ```
    pub fn from_state(config: Config<T>, state: State<T, S>) -> Result<Self, Error> {
        config.validate()?;
        let (alpha, n) = (state.alpha.alpha(), state.alpha.steps_in_window());
        let fits = match config.alpha {
            AlphaRule::Fixed(a) => alpha == a && n == 0,
            AlphaRule::Adaptive(Adaptive { window, .. }) => {
                crate::activation::alpha_valid(alpha) && n < window
            }
        };
        if !fits {
            return Err(Error::StateMismatch);
        }
        Ok(Self { config, state })
    }

    /// Adds a reward to the statistics and takes one step of the alpha rule.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for NaN or an infinity, [`Error::OutOfRange`] for a float reward too
    /// large for the statistics' sums: nothing changes.
    #[inline]
    pub fn observe(&mut self, r: T) -> Result<(), Error> {
        self.observe_summary(r).map(|_| ())
    }

    /// `observe`, returning the statistics it computed (computed once per step: in fixed point
    /// they cost divisions). Always inlined: returned through memory, the summary's fields
    /// (written by scalar stores, read back by wider loads) missed store forwarding, which
    /// cost a windowed `f32` step about a third of its time.
    #[inline(always)]
    fn observe_summary(&mut self, r: T) -> Result<Summary<T>, Error> {
        self.state.stats.push(r)?;
        let stats = self.state.stats.summary().ok_or(Error::Empty)?;
        self.state.alpha.step(&self.config.alpha, Some(stats.std), self.config.activation);
        Ok(stats)
    }

    /// Shapes a reward with the current statistics and alpha; changes nothing.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for NaN or an infinity; [`Error::Empty`] before the first
    /// observation.
    #[inline]
    pub fn shape(&self, r: T) -> Result<T, Error> {
        let stats = self.shape_stats()?;
        self.shape_summary(&stats, r)
    }

    /// The statistics that shaping reads: without the standard deviation unless the scale is
    /// [`Scale::Std`] (in fixed point the root and a division are most of a summary's cost).
    #[inline]
    fn shape_stats(&self) -> Result<Summary<T>, Error> {
        let stats = if self.config.scale == Scale::Std {
            self.state.stats.summary()
        } else {
            self.state.stats.summary_without_std()
        };
        stats.ok_or(Error::Empty)
    }

    #[inline(always)]
    fn shape_summary(&self, stats: &Summary<T>, r: T) -> Result<T, Error> {
        if !r.is_finite() {
            return Err(Error::NonFinite);
        }
        let alpha = &self.state.alpha;
        Ok(self.config.shape_finite(stats, alpha.alpha(), alpha.inv_alpha(), r))
    }

    /// Shapes every reward of a slice in place with the current statistics and alpha.
    ///
    /// # Errors
    /// [`Error::NonFinite`] if any reward is NaN or infinite, [`Error::Empty`] before the first
    /// observation; in both cases the slice is left untouched.
    pub fn shape_batch(&self, rewards: &mut [T]) -> Result<(), Error> {
        let stats = self.shape_stats()?;
        let alpha = &self.state.alpha;
        self.config.shape_batch_inv(&stats, alpha.alpha(), alpha.inv_alpha(), rewards)
    }

    /// One stream step: observe `r`, then shape it.
    ///
    /// # Errors
    /// As [`observe`](Self::observe): nothing changes.
    #[inline]
    pub fn step(&mut self, r: T) -> Result<T, Error> {
        let stats = self.observe_summary(r)?;
        self.shape_summary(&stats, r)
    }

    /// The current alpha.
    #[inline]
    pub fn alpha(&self) -> T {
        self.state.alpha.alpha()
    }

    /// The reward statistics.
    pub fn stats(&self) -> &S {
        &self.state.stats
    }

    /// The configuration.
    pub fn config(&self) -> &Config<T> {
        &self.config
    }

    /// The running state (statistics and alpha rule).
    pub fn state(&self) -> &State<T, S> {
        &self.state
    }

    /// Forgets every reward and restarts the alpha rule.
    pub fn reset(&mut self) {
        self.state.stats.clear();
        self.state.alpha = AlphaState::new(&self.config.alpha);
    }
}
