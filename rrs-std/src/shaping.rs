//! Batch shaping of sampled rewards from the replay buffer's statistics (docs/algorithm.md §7
//! and §8).
//!
//! The buffer stores raw rewards; at each critic update the sampled batch's rewards are mapped
//! with the statistics and alpha of that moment:
//!
//! ```text
//! y = shaped(r) + gamma * (1 - terminated) * Q_target(s', a')
//! ```
//!
//! One learner step is: push the transition, [`BatchShaper::step`] (the auto-alpha rule, once),
//! sample, [`BatchShaper::shape_batch`].

use rrs_core::normalize::normalize;
use rrs_core::{
    Activation, AlphaRule, AlphaState, Config, Error, Real, Scale, Statistics, Summary,
};
use serde::{Deserialize, Serialize};

/// Which reward transformation a learner uses.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Variant<T> {
    /// The raw reward (baseline).
    None,
    /// Reward centering: `r - mean_D`.
    Centering,
    /// Normalization only: `(r - mean_D) / scale_D` (docs/algorithm.md §2).
    Normalize,
    /// RRS with a constant alpha: `f_alpha((r - mean_D) / scale_D)`; RRS(0.5), RRS(1).
    RrsFixed {
        /// The activation's alpha (> 0).
        alpha: T,
    },
    /// RRS with the adaptive alpha rule (docs/algorithm.md §6), RRS(auto).
    RrsAuto {
        /// Steps per alpha update (reference 100_000).
        window: u32,
        /// Lower bound (reference 0.5).
        alpha_min: T,
        /// Upper bound and initial alpha (reference 1.0).
        alpha_max: T,
    },
}

impl<T: Real> Variant<T> {
    /// RRS(auto) with the paper's parameters: window 100_000, alpha in `[0.5, 1]`.
    pub const RRS_AUTO: Self =
        Self::RrsAuto { window: 100_000, alpha_min: T::HALF, alpha_max: T::ONE };

    fn alpha_rule(&self) -> Option<AlphaRule<T>> {
        match *self {
            Self::None | Self::Centering | Self::Normalize => None,
            Self::RrsFixed { alpha } => Some(AlphaRule::Fixed(alpha)),
            Self::RrsAuto { window, alpha_min, alpha_max } => {
                Some(AlphaRule::Adaptive(rrs_core::Adaptive {
                    window,
                    min: alpha_min,
                    max: alpha_max,
                }))
            }
        }
    }
}

/// `serde` mirror of [`rrs_core::Scale`].
#[derive(Serialize, Deserialize)]
#[serde(remote = "Scale")]
enum ScaleDef {
    Max,
    MaxAbs,
    Std,
}

/// `serde` mirror of [`rrs_core::Activation`].
#[derive(Serialize, Deserialize)]
#[serde(remote = "Activation")]
enum ActivationDef {
    Exact,
    Rational,
}

/// Shapes sampled batches with the replay buffer's statistics: configuration (variant, scale,
/// eps, activation) and the alpha rule's state, nothing else.
///
/// # Examples
/// ```
/// use rrs_core::Statistics;
/// use rrs_std::{BatchShaper, ReplayStats, Variant};
///
/// let mut stats = ReplayStats::<f32>::new(100).unwrap();
/// let mut shaper = BatchShaper::new(Variant::RrsAuto { window: 10, alpha_min: 0.5, alpha_max: 1.0 }).unwrap();
/// for t in 0..50 {
///     stats.push((t % 7) as f32).unwrap(); // one environment step
///     shaper.step(&stats);                 // one learner step: the alpha rule
/// }
/// let mut rewards = [0.0, 3.0, 6.0];
/// shaper.shape_batch(&stats, &mut rewards).unwrap();
/// assert!(0.0 < rewards[0] && rewards[0] < rewards[1] && rewards[1] < rewards[2]);
/// assert!(shaper.alpha().unwrap() > 0.75);
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound(
    serialize = "T: Serialize, T::Sum: Serialize, T::Work: Serialize",
    deserialize = "T: Deserialize<'de>, T::Sum: Deserialize<'de>, T::Work: Deserialize<'de>"
))]
#[serde(try_from = "Unchecked<T>")]
pub struct BatchShaper<T: Real> {
    variant: Variant<T>,
    #[serde(with = "ScaleDef")]
    scale: Scale,
    eps: T,
    #[serde(with = "ActivationDef")]
    activation: Activation,
    alpha: AlphaState<T>,
}

/// The shaper as decoded, before its configuration and alpha state are checked (a checkpoint
/// may hold any bits).
#[derive(Deserialize)]
#[serde(bound(
    deserialize = "T: Deserialize<'de>, T::Sum: Deserialize<'de>, T::Work: Deserialize<'de>"
))]
struct Unchecked<T: Real> {
    variant: Variant<T>,
    #[serde(with = "ScaleDef")]
    scale: Scale,
    eps: T,
    #[serde(with = "ActivationDef")]
    activation: Activation,
    alpha: AlphaState<T>,
}

impl<T: Real> TryFrom<Unchecked<T>> for BatchShaper<T> {
    type Error = String;

    /// The configuration as [`BatchShaper::with_options`] checks it; the alpha state as the
    /// rule can reach it: the initial state for the fixed rules, and for the adaptive one an
    /// alpha within its bounds with its own `1 / alpha`, fewer steps than the window, and a sum
    /// `Xi` that gives a finite alpha (probed by ending the window now).
    fn try_from(u: Unchecked<T>) -> Result<Self, String> {
        let mut s = Self::with_options(u.variant, u.scale, u.eps, u.activation)
            .map_err(|e| format!("batch shaper: {e}"))?;
        let rule = u.variant.alpha_rule().unwrap_or(AlphaRule::Fixed(T::ONE));
        let consistent = match rule {
            AlphaRule::Fixed(_) => u.alpha == s.alpha,
            AlphaRule::Adaptive(rrs_core::Adaptive { window, min, max }) => {
                let (a, n) = (u.alpha.alpha(), u.alpha.steps_in_window());
                let in_bounds = |x: T| x.is_finite() && min <= x && x <= max;
                let inverse = AlphaState::new(&AlphaRule::Fixed(a)).inv_alpha();
                // `n < window` first: the probe's window `n + 1` cannot overflow.
                n < window && in_bounds(a) && u.alpha.inv_alpha() == inverse && {
                    let mut probe = u.alpha;
                    let end = AlphaRule::Adaptive(rrs_core::Adaptive { window: n + 1, min, max });
                    probe.step(&end, None, u.activation);
                    in_bounds(probe.alpha())
                }
            }
        };
        if !consistent {
            return Err("batch shaper: the alpha state does not fit its rule".into());
        }
        s.alpha = u.alpha;
        Ok(s)
    }
}

impl<T: Real> BatchShaper<T> {
    /// A shaper with the paper's scale `max_D`, the default eps (`1e-8`, one LSB in fixed point)
    /// and the type's default activation.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] for a non-positive alpha, reversed bounds or a zero window.
    pub fn new(variant: Variant<T>) -> Result<Self, Error> {
        Self::with_options(variant, Scale::Max, T::DEFAULT_EPS, Activation::default_for::<T>())
    }

    /// A shaper with every option chosen.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] when the resulting [`Config`] is invalid.
    pub fn with_options(
        variant: Variant<T>,
        scale: Scale,
        eps: T,
        activation: Activation,
    ) -> Result<Self, Error> {
        let rule = variant.alpha_rule().unwrap_or(AlphaRule::Fixed(T::ONE));
        let config = Config { scale, eps, alpha: rule, activation };
        config.validate()?;
        Ok(Self { variant, scale, eps, activation, alpha: AlphaState::new(&rule) })
    }

    /// The variant.
    pub fn variant(&self) -> Variant<T> {
        self.variant
    }

    /// The `rrs-core` configuration the RRS variants shape with.
    pub fn config(&self) -> Config<T> {
        Config {
            scale: self.scale,
            eps: self.eps,
            alpha: self.variant.alpha_rule().unwrap_or(AlphaRule::Fixed(T::ONE)),
            activation: self.activation,
        }
    }

    /// The current alpha for the RRS variants, `None` for the others.
    pub fn alpha(&self) -> Option<T> {
        self.variant.alpha_rule().map(|_| self.alpha.alpha())
    }

    /// One step of the adaptive alpha rule, with the standard deviation of the statistics now
    /// (after the step's new reward). Call it once per new reward stored (one environment
    /// step, random-start steps included: docs/algorithm.md §6 counts steps by rewards observed),
    /// whether or not a gradient step follows. Does nothing for the other variants.
    #[inline]
    pub fn step<S: Statistics<T>>(&mut self, stats: &S) {
        if let Some(rule @ AlphaRule::Adaptive(_)) = self.variant.alpha_rule() {
            self.alpha.step(&rule, stats.std(), self.activation);
        }
    }

    /// Shapes one reward with a snapshot of the statistics.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a NaN or infinite reward.
    #[inline]
    pub fn shape(&self, summary: &Summary<T>, r: T) -> Result<T, Error> {
        if !r.is_finite() {
            return Err(Error::NonFinite);
        }
        Ok(self.shape_finite(summary, &self.config(), r))
    }

    #[inline]
    fn shape_finite(&self, summary: &Summary<T>, config: &Config<T>, r: T) -> T {
        match self.variant {
            Variant::None => r,
            Variant::Centering => r.sat_sub(summary.mean),
            Variant::Normalize => normalize(r, summary, self.scale, self.eps),
            Variant::RrsFixed { .. } | Variant::RrsAuto { .. } => {
                // Finite by the caller's check: shape_with cannot fail.
                config.shape_with(summary, self.alpha.alpha(), r).unwrap_or(r)
            }
        }
    }

    /// Shapes a batch of sampled rewards in place with the statistics now.
    ///
    /// # Errors
    /// [`Error::Empty`] when the statistics are empty, [`Error::NonFinite`] when a reward is NaN
    /// or infinite; the batch is then left untouched.
    pub fn shape_batch<S: Statistics<T>>(&self, stats: &S, rewards: &mut [T]) -> Result<(), Error> {
        let summary = stats.summary().ok_or(Error::Empty)?;
        let config = self.config();
        if let Some(alpha) = self.alpha() {
            // RRS: the core's batch kernel (checks the batch first; scale and 1/alpha once;
            // vectorizes with the rational activation in floats).
            return config.shape_batch_with(&summary, alpha, rewards);
        }
        if !T::all_finite(rewards) {
            return Err(Error::NonFinite);
        }
        for r in rewards {
            *r = self.shape_finite(&summary, &config, *r);
        }
        Ok(())
    }
}
