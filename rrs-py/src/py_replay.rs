//! `rrs.ReplayStats`: rrs-std's exact replay statistics and batch shaper for Python.

use std::path::PathBuf;

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyTuple};
use rrs_core::Real;
use rrs_core::fixed::types::{I16F16, I32F32};
use serde::{Deserialize, Serialize};

use crate::convert::{DType, in_place, read, to_reward, write, write_out};
use crate::gather::shape_at;
use crate::options::{Options, summary_dict};
use crate::persist::Persistent;
use crate::replay::Replay;
use crate::spec::VariantCode;

/// The statistics in their reward type.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum AnyReplay {
    /// float32 (what a replay buffer stores).
    F32(Replay<f32>),
    /// float64.
    F64(Replay<f64>),
    /// Q16.16.
    I16F16(Replay<I16F16>),
    /// Q32.32.
    I32F32(Replay<I32F32>),
}

macro_rules! each {
    ($e:expr, $s:ident => $body:expr) => {
        match $e {
            AnyReplay::F32($s) => $body,
            AnyReplay::F64($s) => $body,
            AnyReplay::I16F16($s) => $body,
            AnyReplay::I32F32($s) => $body,
        }
    };
}

impl AnyReplay {
    fn dtype(&self) -> DType {
        match self {
            Self::F32(_) => DType::F32,
            Self::F64(_) => DType::F64,
            Self::I16F16(_) => DType::I16F16,
            Self::I32F32(_) => DType::I32F32,
        }
    }
}

/// Exact statistics of a ring buffer's last `capacity` rewards, and the shaping of sampled
/// batches with them (rrs-std's `ReplayStats` and `BatchShaper`).
///
/// `ReplayStats(capacity, dtype="float32", *, variant="rrs", alpha="auto", ...)`: `push`
/// stores rewards in arrival order (the oldest evicted once full), one alpha-rule step each;
/// `shape` maps sampled rewards with the statistics now.
///
/// ```text
/// >>> import numpy as np, rrs
/// >>> stats = rrs.ReplayStats(3, alpha=1.0)
/// >>> stats.push(np.array([10.0, 1.0, 2.0, 3.0], dtype=np.float32))
/// >>> stats.summary()["max"], len(stats), stats.values()
/// (3.0, 3, array([1., 2., 3.], dtype=float32))
///
/// ```
#[pyclass(module = "rrs._rrs", name = "ReplayStats")]
pub struct ReplayStats {
    inner: AnyReplay,
}

#[pymethods]
impl ReplayStats {
    #[new]
    #[pyo3(signature = (capacity, dtype = "float32", *, variant = "rrs", alpha = None,
        alpha_window = 100_000, alpha_min = 0.5, alpha_max = 1.0, scale = "max", eps = None,
        activation = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        capacity: u64,
        dtype: &str,
        variant: &str,
        alpha: Option<&Bound<'_, PyAny>>,
        alpha_window: u32,
        alpha_min: f64,
        alpha_max: f64,
        scale: &str,
        eps: Option<f64>,
        activation: Option<&str>,
    ) -> PyResult<Self> {
        let dtype = DType::parse(dtype)?;
        let variant = VariantCode::parse(variant).map_err(PyValueError::new_err)?;
        let options = Options { alpha, alpha_window, alpha_min, alpha_max, scale, eps, activation };
        let spec = options.spec(dtype)?;
        let capacity = usize::try_from(capacity).unwrap_or(usize::MAX);
        let inner = match dtype {
            DType::F32 => Replay::new(capacity, spec, variant).map(AnyReplay::F32),
            DType::F64 => Replay::new(capacity, spec, variant).map(AnyReplay::F64),
            DType::I16F16 => Replay::new(capacity, spec, variant).map(AnyReplay::I16F16),
            DType::I32F32 => Replay::new(capacity, spec, variant).map(AnyReplay::I32F32),
        }
        .map_err(PyValueError::new_err)?;
        Ok(Self { inner })
    }

    /// Stores every reward (1-D float32/float64 array) in order, evicting the oldest once
    /// full, with one step of the alpha rule after each. On error nothing changes.
    fn push(&mut self, py: Python<'_>, rewards: &Bound<'_, PyAny>) -> PyResult<()> {
        let input = read(rewards)?;
        each!(&mut self.inner, s => crate::convert::run(py, input.len(), || -> Result<(), String> {
            let v = to_reward(&input)?;
            s.push(&v).map_err(|e| e.to_string())
        }))
        .map_err(PyValueError::new_err)
    }

    /// Sampled rewards shaped with the statistics and alpha now, in the input's dtype;
    /// changes nothing. With `out` (a writeable 1-D array of the rewards' dtype and length,
    /// `rewards` itself for in place) the results go there and `out` is returned.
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
            AnyReplay::F32(s) => in_place(rewards, out, |v: &mut [f32]| s.shape(v)),
            AnyReplay::F64(s) => in_place(rewards, out, |v: &mut [f64]| s.shape(v)),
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

    /// `rewards[rows, cols]` shaped with the statistics and alpha now, as a new `(len, 1)`
    /// array: a replay buffer's `(size, n_envs)` reward array read at a minibatch's indices
    /// (1-D int64 arrays, negative ones from the end as in NumPy) and shaped in one call.
    /// Equals `shape(rewards[rows, cols]).reshape(-1, 1)` bit for bit. float32 and float64
    /// statistics, `rewards` of their dtype; changes nothing.
    fn shape_at<'py>(
        &self,
        py: Python<'py>,
        rewards: &Bound<'py, PyAny>,
        rows: &Bound<'py, PyAny>,
        cols: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        match &self.inner {
            AnyReplay::F32(s) => Ok(shape_at(py, rewards, rows, cols, |v| s.shape(v))?.into_any()),
            AnyReplay::F64(s) => Ok(shape_at(py, rewards, rows, cols, |v| s.shape(v))?.into_any()),
            _ => Err(PyTypeError::new_err(format!(
                "shape_at needs float32 or float64 statistics, not {} (use shape)",
                self.inner.dtype().name()
            ))),
        }
    }

    /// count, mean, std (population), min and max of the rewards held, or None when empty.
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        each!(&self.inner, s => summary_dict(py, s.summary()))
    }

    /// The rewards held, oldest first (float64 for the fixed-point types).
    fn values<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let f32 = self.inner.dtype() == DType::F32;
        each!(&self.inner, s => {
            let v: Vec<_> = s.stats().iter_oldest_first().collect();
            write(py, &v, f32)
        })
    }

    /// Forgets every reward and restarts the alpha rule.
    fn clear(&mut self) {
        each!(&mut self.inner, s => s.clear());
    }

    fn __len__(&self) -> usize {
        each!(&self.inner, s => s.stats().len())
    }

    /// The largest number of rewards held.
    #[getter]
    fn capacity(&self) -> usize {
        each!(&self.inner, s => s.stats().capacity())
    }

    /// The ring position the next reward goes to (the oldest reward's once full).
    #[getter]
    fn head(&self) -> usize {
        each!(&self.inner, s => s.stats().head())
    }

    /// The current alpha, None for the variants without one.
    #[getter]
    fn alpha(&self) -> Option<f64> {
        each!(&self.inner, s => s.alpha().map(Real::to_f64))
    }

    /// "rrs", "normalize", "centering" or "none".
    #[getter]
    fn variant(&self) -> &'static str {
        each!(&self.inner, s => s.variant().name())
    }

    /// The reward type: "float32", "float64", "i16f16" or "i32f32".
    #[getter]
    fn dtype(&self) -> &'static str {
        self.inner.dtype().name()
    }

    /// The state as bytes (rrs-std's checkpoint format); `ReplayStats.from_bytes` restores it.
    fn to_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        self.checkpoint_bytes(py)
    }

    /// Statistics from `to_bytes`'s bytes; they continue bit-identically.
    #[staticmethod]
    fn from_bytes(data: &[u8]) -> PyResult<Self> {
        Self::from_checkpoint_bytes(data)
    }

    /// Writes the state to a file (atomically: a crash leaves the old file or the new one).
    fn save(&self, path: PathBuf) -> PyResult<()> {
        self.save_checkpoint(path)
    }

    /// Statistics from a file written by `save`.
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
        each!(&self.inner, s => format!(
            "rrs.ReplayStats(capacity={}, dtype='{}', variant='{}', len={})",
            s.stats().capacity(),
            self.inner.dtype().name(),
            s.variant().name(),
            s.stats().len(),
        ))
    }
}

impl Persistent for ReplayStats {
    type State = AnyReplay;

    fn state(&self) -> &AnyReplay {
        &self.inner
    }

    fn from_state(inner: AnyReplay) -> Self {
        Self { inner }
    }
}
