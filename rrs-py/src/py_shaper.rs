//! `rrs.Shaper`: the stream shaper of [`crate::stream`] for Python, in four reward types.

use std::path::PathBuf;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyTuple};
use rrs_core::fixed::types::{I16F16, I32F32};
use rrs_core::{Real, Statistics};
use serde::{Deserialize, Serialize};

use crate::convert::{DType, in_place, read, to_reward, write, write_out};
use crate::options::{Options, summary_dict};
use crate::persist::Persistent;
use crate::spec::AlphaSpec;
use crate::stream::Stream;

/// The stream in its reward type.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum AnyStream {
    /// float32.
    F32(Stream<f32>),
    /// float64.
    F64(Stream<f64>),
    /// Q16.16.
    I16F16(Stream<I16F16>),
    /// Q32.32.
    I32F32(Stream<I32F32>),
}

/// `$body` with `$s` bound to the stream, whatever its type.
macro_rules! each {
    ($e:expr, $s:ident => $body:expr) => {
        match $e {
            AnyStream::F32($s) => $body,
            AnyStream::F64($s) => $body,
            AnyStream::I16F16($s) => $body,
            AnyStream::I32F32($s) => $body,
        }
    };
}

impl AnyStream {
    fn dtype(&self) -> DType {
        match self {
            Self::F32(_) => DType::F32,
            Self::F64(_) => DType::F64,
            Self::I16F16(_) => DType::I16F16,
            Self::I32F32(_) => DType::I32F32,
        }
    }
}

/// Rational Reward Shaping for one reward stream (rrs-core's shaper).
///
/// `Shaper(dtype="float32", *, alpha="auto", alpha_window=100000, alpha_min=0.5,
/// alpha_max=1.0, scale="max", eps=None, activation=None, window=None)`: statistics of every
/// reward observed, or exact ones of the last `window`; methods take 1-D float32/float64
/// arrays and return the input's dtype.
///
/// ```text
/// >>> import numpy as np, rrs
/// >>> s = rrs.Shaper("float64", alpha=1.0, window=100)
/// >>> s.observe(np.array([1.0, 2.0, 3.0]))
/// >>> s.shape(np.array([1.0, 3.0])).round(4)
/// array([0.2255, 0.509 ])
/// >>> s.summary()["mean"], s.count
/// (2.0, 3)
///
/// ```
#[pyclass(module = "rrs._rrs", name = "Shaper")]
pub struct Shaper {
    inner: AnyStream,
}

#[pymethods]
impl Shaper {
    #[new]
    #[pyo3(signature = (dtype = "float32", *, alpha = None, alpha_window = 100_000, alpha_min = 0.5,
        alpha_max = 1.0, scale = "max", eps = None, activation = None, window = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        dtype: &str,
        alpha: Option<&Bound<'_, PyAny>>,
        alpha_window: u32,
        alpha_min: f64,
        alpha_max: f64,
        scale: &str,
        eps: Option<f64>,
        activation: Option<&str>,
        window: Option<u64>,
    ) -> PyResult<Self> {
        let dtype = DType::parse(dtype)?;
        let options = Options { alpha, alpha_window, alpha_min, alpha_max, scale, eps, activation };
        let spec = options.spec(dtype)?;
        let window = match window {
            Some(n) if n == 0 || n > u64::from(u32::MAX) => {
                return Err(PyValueError::new_err(format!(
                    "window must be between 1 and {}, not {n}",
                    u32::MAX
                )));
            }
            w => w.map(|n| n as usize),
        };
        let err = crate::convert::value_error;
        let inner = match dtype {
            DType::F32 => AnyStream::F32(Stream::new(spec, window).map_err(err)?),
            DType::F64 => AnyStream::F64(Stream::new(spec, window).map_err(err)?),
            DType::I16F16 => AnyStream::I16F16(Stream::new(spec, window).map_err(err)?),
            DType::I32F32 => AnyStream::I32F32(Stream::new(spec, window).map_err(err)?),
        };
        Ok(Self { inner })
    }

    /// Adds every reward (1-D float32/float64 array) to the statistics, in order, with one
    /// step of the alpha rule each. On error nothing changes.
    fn observe(&mut self, py: Python<'_>, rewards: &Bound<'_, PyAny>) -> PyResult<()> {
        let input = read(rewards)?;
        each!(&mut self.inner, s => crate::convert::run(py, input.len(), || -> Result<(), String> {
            let v = to_reward(&input)?;
            s.observe(&v).map_err(|e| e.to_string())
        }))
        .map_err(PyValueError::new_err)
    }

    /// The rewards shaped with the current statistics and alpha, in the input's dtype; changes
    /// nothing. With `out` (a writeable 1-D array of the rewards' dtype and length, `rewards`
    /// itself for in place) the results go there and `out` is returned.
    #[pyo3(signature = (rewards, out = None))]
    fn shape<'py>(
        &self,
        py: Python<'py>,
        rewards: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        // SB3's minibatch, shaped in place: no copy (rrs-core checks the batch before it
        // writes, so an error leaves it untouched).
        let done = match &self.inner {
            AnyStream::F32(s) => in_place(rewards, out, |v: &mut [f32]| s.shape(v)),
            AnyStream::F64(s) => in_place(rewards, out, |v: &mut [f64]| s.shape(v)),
            _ => None,
        };
        if let Some(result) = done {
            result.map_err(crate::convert::value_error)?;
            return Ok(rewards.clone());
        }
        let input = read(rewards)?;
        each!(&self.inner, s => {
            let shaped = crate::convert::run(py, input.len(), || -> Result<_, String> {
                let mut v = to_reward(&input)?;
                s.shape(&mut v).map_err(|e| e.to_string())?;
                Ok(v)
            }).map_err(PyValueError::new_err)?;
            write_out(py, &shaped, &input, out)
        })
    }

    /// For each reward in order: observe it, then shape it with the statistics and alpha
    /// after it. Returns the shaped rewards; on error nothing changes.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        rewards: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let input = read(rewards)?;
        each!(&mut self.inner, s => {
            let out = crate::convert::run(py, input.len(), || -> Result<_, String> {
                let mut v = to_reward(&input)?;
                s.step(&mut v).map_err(|e| e.to_string())?;
                Ok(v)
            }).map_err(PyValueError::new_err)?;
            Ok(write(py, &out, input.is_f32()))
        })
    }

    /// Forgets every reward and restarts the alpha rule.
    fn reset(&mut self) {
        each!(&mut self.inner, s => s.reset());
    }

    /// count, mean, std (population), min and max of the statistics, or None when empty.
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        each!(&self.inner, s => summary_dict(py, s.stats().summary()))
    }

    /// The current alpha.
    #[getter]
    fn alpha(&self) -> f64 {
        each!(&self.inner, s => s.alpha().to_f64())
    }

    /// Number of rewards the statistics hold.
    #[getter]
    fn count(&self) -> u64 {
        each!(&self.inner, s => s.stats().count())
    }

    /// The reward type: "float32", "float64", "i16f16" or "i32f32".
    #[getter]
    fn dtype(&self) -> &'static str {
        self.inner.dtype().name()
    }

    /// The window of the statistics, None for running statistics.
    #[getter]
    fn window(&self) -> Option<usize> {
        each!(&self.inner, s => s.stats().window())
    }

    /// The state as bytes (rrs-std's checkpoint format); `Shaper.from_bytes` restores it.
    fn to_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        self.checkpoint_bytes(py)
    }

    /// A shaper from `to_bytes`'s bytes; it continues bit-identically.
    #[staticmethod]
    fn from_bytes(data: &[u8]) -> PyResult<Self> {
        Self::from_checkpoint_bytes(data)
    }

    /// Writes the state to a file (atomically: a crash leaves the old file or the new one).
    fn save(&self, path: PathBuf) -> PyResult<()> {
        self.save_checkpoint(path)
    }

    /// A shaper from a file written by `save`.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        Self::load_checkpoint(path)
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        self.reduce(py)
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.same_state(other)
    }

    fn __repr__(&self) -> String {
        each!(&self.inner, s => {
            let spec = s.spec();
            let alpha = match spec.alpha {
                AlphaSpec::Fixed(a) => format!("{a}"),
                AlphaSpec::Adaptive { window, min, max } => {
                    format!("'auto', alpha_window={window}, alpha_min={min}, alpha_max={max}")
                }
            };
            format!(
                "rrs.Shaper('{}', alpha={alpha}, scale='{}', activation='{}', window={}, count={})",
                self.inner.dtype().name(),
                spec.scale.name(),
                spec.activation.name(),
                s.stats().window().map_or("None".to_string(), |w| w.to_string()),
                s.stats().count(),
            )
        })
    }
}

impl Persistent for Shaper {
    type State = AnyStream;

    fn state(&self) -> &AnyStream {
        &self.inner
    }

    fn from_state(inner: AnyStream) -> Self {
        Self { inner }
    }
}
