//! The options a Python user picks, as plain serializable values, and their translation to
//! rrs-core's [`Config`] and rrs-std's [`Variant`].

use rrs_core::{Activation, Adaptive, AlphaRule, Config, Error, Real, Scale};
use rrs_std::Variant;
use serde::{Deserialize, Serialize};

/// `scale_D`: `"max"` (the paper's, default), `"max_abs"` or `"std"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ScaleCode {
    /// [`Scale::Max`].
    Max,
    /// [`Scale::MaxAbs`].
    MaxAbs,
    /// [`Scale::Std`].
    Std,
}

impl ScaleCode {
    /// From the Python name.
    pub fn parse(name: &str) -> Result<Self, String> {
        match name {
            "max" => Ok(Self::Max),
            "max_abs" => Ok(Self::MaxAbs),
            "std" => Ok(Self::Std),
            _ => Err(format!("scale must be 'max', 'max_abs' or 'std', not {name:?}")),
        }
    }

    /// The Python name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Max => "max",
            Self::MaxAbs => "max_abs",
            Self::Std => "std",
        }
    }

    /// rrs-core's value.
    pub fn scale(self) -> Scale {
        match self {
            Self::Max => Scale::Max,
            Self::MaxAbs => Scale::MaxAbs,
            Self::Std => Scale::Std,
        }
    }
}

/// The activation's evaluation: `"exact"` (floats only) or `"rational"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ActivationCode {
    /// [`Activation::Exact`].
    Exact,
    /// [`Activation::Rational`].
    Rational,
}

impl ActivationCode {
    /// From the Python name; `None` picks the type's default (exact in floats, rational in
    /// fixed point).
    pub fn parse<T: Real>(name: Option<&str>) -> Result<Self, String> {
        match name {
            None if T::HAS_EXACT => Ok(Self::Exact),
            None => Ok(Self::Rational),
            Some("exact") => Ok(Self::Exact),
            Some("rational") => Ok(Self::Rational),
            Some(other) => Err(format!("activation must be 'exact' or 'rational', not {other:?}")),
        }
    }

    /// The Python name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Exact => "exact",
            Self::Rational => "rational",
        }
    }

    /// rrs-core's value.
    pub fn activation(self) -> Activation {
        match self {
            Self::Exact => Activation::Exact,
            Self::Rational => Activation::Rational,
        }
    }
}

/// How alpha is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum AlphaSpec {
    /// A constant alpha.
    Fixed(f64),
    /// The adaptive window rule (docs/algorithm.md §6).
    Adaptive {
        /// Steps per update.
        window: u32,
        /// Lower bound.
        min: f64,
        /// Upper bound and initial alpha.
        max: f64,
    },
}

/// The shaping options, in the units the user gave them (`f64`), converted to `T` on use, so
/// that one serialized form serves every reward type.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Spec {
    /// `scale_D`.
    pub scale: ScaleCode,
    /// Floor of `scale_D`; `None`: the type's default (`1e-8`, or one LSB in fixed point).
    pub eps: Option<f64>,
    /// The alpha rule.
    pub alpha: AlphaSpec,
    /// The activation's evaluation.
    pub activation: ActivationCode,
}

impl Spec {
    /// rrs-core's configuration in `T`, validated.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] for a parameter rrs-core refuses.
    pub fn config<T: Real>(&self) -> Result<Config<T>, Error> {
        let alpha = match self.alpha {
            AlphaSpec::Fixed(a) => AlphaRule::Fixed(T::from_f64(a)),
            AlphaSpec::Adaptive { window, min, max } => AlphaRule::Adaptive(Adaptive {
                window,
                min: T::from_f64(min),
                max: T::from_f64(max),
            }),
        };
        let config = Config {
            scale: self.scale.scale(),
            eps: self.eps.map_or(T::DEFAULT_EPS, T::from_f64),
            alpha,
            activation: self.activation.activation(),
        };
        // from_f64 maps NaN to 0 and saturates: check the values given, then rrs-core's rules.
        let finite = |x: f64| x.is_finite();
        let given_ok = match self.alpha {
            AlphaSpec::Fixed(a) => finite(a),
            AlphaSpec::Adaptive { min, max, .. } => finite(min) && finite(max),
        };
        if !given_ok {
            return Err(rrs_core::ConfigError::AlphaNotPositive.into());
        }
        if !self.eps.is_none_or(finite) {
            return Err(rrs_core::ConfigError::EpsNotPositive.into());
        }
        config.validate()?;
        Ok(config)
    }
}

/// Which transformation a replay buffer's sampled rewards get (rrs-std's [`Variant`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum VariantCode {
    /// The raw reward.
    None,
    /// `r - mean_D`.
    Centering,
    /// `(r - mean_D) / scale_D`.
    Normalize,
    /// RRS with the spec's alpha rule.
    Rrs,
}

impl VariantCode {
    /// From the Python name.
    pub fn parse(name: &str) -> Result<Self, String> {
        match name {
            "none" => Ok(Self::None),
            "centering" => Ok(Self::Centering),
            "normalize" => Ok(Self::Normalize),
            "rrs" => Ok(Self::Rrs),
            _ => Err(format!(
                "variant must be 'rrs', 'normalize', 'centering' or 'none', not {name:?}"
            )),
        }
    }

    /// The Python name.
    pub fn name(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Centering => "centering",
            Self::Normalize => "normalize",
            Self::Rrs => "rrs",
        }
    }

    /// rrs-std's variant in `T` with the spec's alpha rule.
    pub fn variant<T: Real>(self, alpha: AlphaSpec) -> Variant<T> {
        match (self, alpha) {
            (Self::None, _) => Variant::None,
            (Self::Centering, _) => Variant::Centering,
            (Self::Normalize, _) => Variant::Normalize,
            (Self::Rrs, AlphaSpec::Fixed(a)) => Variant::RrsFixed { alpha: T::from_f64(a) },
            (Self::Rrs, AlphaSpec::Adaptive { window, min, max }) => Variant::RrsAuto {
                window,
                alpha_min: T::from_f64(min),
                alpha_max: T::from_f64(max),
            },
        }
    }
}
