//! The keyword options shared by `rrs.Shaper` and `rrs.ReplayStats`, parsed into a [`Spec`].

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use rrs_core::Real;
use rrs_core::fixed::types::{I16F16, I32F32};

use crate::convert::DType;
use crate::spec::{ActivationCode, AlphaSpec, ScaleCode, Spec};

/// The options as Python gave them.
pub struct Options<'a, 'py> {
    /// `"auto"` (also `None`) or a positive float.
    pub alpha: Option<&'a Bound<'py, PyAny>>,
    /// Steps per update of the adaptive rule.
    pub alpha_window: u32,
    /// Lower bound of the adaptive alpha.
    pub alpha_min: f64,
    /// Upper bound (and initial value) of the adaptive alpha.
    pub alpha_max: f64,
    /// `"max"`, `"max_abs"` or `"std"`.
    pub scale: &'a str,
    /// Floor of the scale, `None` for the type's default.
    pub eps: Option<f64>,
    /// `"exact"`, `"rational"`, or `None` for the type's default.
    pub activation: Option<&'a str>,
}

impl Options<'_, '_> {
    fn alpha(alpha: &Bound<'_, PyAny>, auto: AlphaSpec) -> PyResult<AlphaSpec> {
        if let Ok(s) = alpha.extract::<String>() {
            if s == "auto" {
                return Ok(auto);
            }
            return Err(PyValueError::new_err(format!(
                "alpha must be 'auto' or a positive number, not {s:?}"
            )));
        }
        if alpha.is_instance_of::<pyo3::types::PyBool>() {
            return Err(PyTypeError::new_err(
                "alpha must be 'auto' or a positive number, not bool",
            ));
        }
        alpha
            .extract::<f64>()
            .map(AlphaSpec::Fixed)
            .map_err(|_| PyTypeError::new_err("alpha must be 'auto' or a positive number"))
    }

    /// The spec for rewards of `dtype`.
    ///
    /// # Errors
    /// `TypeError` for an alpha that is neither `"auto"` nor a number, `ValueError` for an
    /// unknown name or a value rrs-core refuses (with its message).
    pub fn spec(&self, dtype: DType) -> PyResult<Spec> {
        let auto = AlphaSpec::Adaptive {
            window: self.alpha_window,
            min: self.alpha_min,
            max: self.alpha_max,
        };
        let alpha = if let Some(alpha) = self.alpha.filter(|a| !a.is_none()) {
            Self::alpha(alpha, auto)?
        } else {
            auto
        };
        let scale = ScaleCode::parse(self.scale).map_err(PyValueError::new_err)?;
        let activation = match dtype {
            DType::F32 => ActivationCode::parse::<f32>(self.activation),
            DType::F64 => ActivationCode::parse::<f64>(self.activation),
            DType::I16F16 => ActivationCode::parse::<I16F16>(self.activation),
            DType::I32F32 => ActivationCode::parse::<I32F32>(self.activation),
        }
        .map_err(PyValueError::new_err)?;
        let spec = Spec { scale, eps: self.eps, alpha, activation };
        let checked = match dtype {
            DType::F32 => spec.config::<f32>().map(|_| ()),
            DType::F64 => spec.config::<f64>().map(|_| ()),
            DType::I16F16 => spec.config::<I16F16>().map(|_| ()),
            DType::I32F32 => spec.config::<I32F32>().map(|_| ()),
        };
        checked.map_err(crate::convert::value_error)?;
        Ok(spec)
    }
}

/// A summary as a Python dict: count, mean, std (population), min, max.
pub fn summary_dict<'py, T: Real>(
    py: Python<'py>,
    s: Option<rrs_core::Summary<T>>,
) -> PyResult<Option<Bound<'py, pyo3::types::PyDict>>> {
    let Some(s) = s else { return Ok(None) };
    let d = pyo3::types::PyDict::new(py);
    d.set_item("count", s.count)?;
    d.set_item("mean", s.mean.to_f64())?;
    d.set_item("std", s.std.to_f64())?;
    d.set_item("min", s.min.to_f64())?;
    d.set_item("max", s.max.to_f64())?;
    Ok(Some(d))
}
