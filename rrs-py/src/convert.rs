//! NumPy arrays in and out: the accepted dtypes and shapes, conversion to the shaper's reward
//! type with its range checks, and rrs errors as Python exceptions.

use numpy::{PyArray1, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use rrs_core::{Error, Real};

/// rrs-core's error as a `ValueError` with its message.
pub fn value_error(e: Error) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Rewards copied from a NumPy array in its own dtype (one copy, which stays valid while the
/// GIL is released); the result comes back in that dtype.
pub enum Input {
    /// From a float32 array.
    F32(Vec<f32>),
    /// From a float64 array.
    F64(Vec<f64>),
}

impl Input {
    /// Number of rewards.
    pub fn len(&self) -> usize {
        match self {
            Self::F32(v) => v.len(),
            Self::F64(v) => v.len(),
        }
    }

    /// Never: [`read`] refuses empty arrays.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether the input was float32.
    pub fn is_f32(&self) -> bool {
        matches!(self, Self::F32(_))
    }
}

/// The array as a 1-D float32 or float64 array, or the error naming what it is instead.
fn checked_1d<'a, 'py>(
    rewards: &'a Bound<'py, PyAny>,
    name: &str,
) -> PyResult<&'a Bound<'py, PyUntypedArray>> {
    let Ok(array) = rewards.cast::<PyUntypedArray>() else {
        let kind = rewards.get_type().name()?;
        return Err(PyTypeError::new_err(format!(
            "{name} must be a numpy.ndarray of float32 or float64, not {kind} (use np.asarray)"
        )));
    };
    if array.ndim() != 1 {
        return Err(PyValueError::new_err(format!(
            "{name} must be a 1-D array, got shape {:?} (use .ravel())",
            array.shape()
        )));
    }
    Ok(array)
}

/// Copies a contiguous array with one `memcpy`, any other element by element.
fn copied<T: numpy::Element + Copy>(a: &Bound<'_, PyArray1<T>>) -> Vec<T> {
    a.to_vec().unwrap_or_else(|_| a.readonly().as_array().iter().copied().collect())
}

/// Reads a 1-D, non-empty float32 or float64 array.
///
/// # Errors
/// `TypeError` for anything else than such an array (a list, a float, another dtype),
/// `ValueError` for another number of dimensions or an empty array.
pub fn read(rewards: &Bound<'_, PyAny>) -> PyResult<Input> {
    let array = checked_1d(rewards, "rewards")?;
    if array.len() == 0 {
        return Err(PyValueError::new_err("rewards is an empty array"));
    }
    if let Ok(a) = array.cast::<PyArray1<f32>>() {
        return Ok(Input::F32(copied(a)));
    }
    if let Ok(a) = array.cast::<PyArray1<f64>>() {
        return Ok(Input::F64(copied(a)));
    }
    Err(PyTypeError::new_err(format!(
        "rewards must have dtype float32 or float64, not {}",
        array.dtype()
    )))
}

/// Converts exactly where the type can hold the value: NaN and infinities give
/// [`Error::NonFinite`] (rrs-core's message), a finite value beyond the type's range
/// `OutOfRange` with the range; float64 to float32 rounds to nearest.
pub fn to_reward<T: Real>(input: &Input) -> Result<Vec<T>, String> {
    let (lo, hi) = (T::MIN.to_f64(), T::MAX.to_f64());
    let one = |x: f64| {
        if !x.is_finite() {
            Err(Error::NonFinite.to_string())
        } else if x < lo || x > hi {
            Err(format!("reward {x} is outside the range of {} [{lo}, {hi}]", T::NAME))
        } else {
            Ok(T::from_f64(x))
        }
    };
    match input {
        Input::F32(v) => v.iter().map(|&x| one(f64::from(x))).collect(),
        Input::F64(v) => v.iter().map(|&x| one(x)).collect(),
    }
}

/// A result array in the input's dtype.
pub fn write<'py, T: Real>(py: Python<'py>, values: &[T], f32: bool) -> Bound<'py, PyAny> {
    if f32 {
        PyArray1::from_vec(py, values.iter().map(|v| v.to_f64() as f32).collect()).into_any()
    } else {
        PyArray1::from_vec(py, values.iter().map(|v| v.to_f64()).collect()).into_any()
    }
}

/// The results of `input` either in a new array (`out = None`) or written into `out`, which
/// must be a writeable 1-D array of the input's dtype and length (the input itself may be it:
/// in-place shaping); returns the array written.
///
/// # Errors
/// `TypeError` or `ValueError` for an `out` that does not fit; nothing is written then.
pub fn write_out<'py, T: Real>(
    py: Python<'py>,
    values: &[T],
    input: &Input,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let Some(out) = out else { return Ok(write(py, values, input.is_f32())) };
    let array = checked_1d(out, "out")?;
    if array.len() != values.len() {
        return Err(PyValueError::new_err(format!(
            "out has {} elements, rewards {}",
            array.len(),
            values.len()
        )));
    }
    let not_writeable = |e| PyValueError::new_err(format!("out is not writeable: {e}"));
    match input {
        Input::F32(_) if let Ok(a) = array.cast::<PyArray1<f32>>() => {
            let mut a = a.try_readwrite().map_err(not_writeable)?;
            let mut view = a.as_array_mut();
            view.iter_mut().zip(values).for_each(|(d, v)| *d = v.to_f64() as f32);
        }
        Input::F64(_) if let Ok(a) = array.cast::<PyArray1<f64>>() => {
            let mut a = a.try_readwrite().map_err(not_writeable)?;
            let mut view = a.as_array_mut();
            view.iter_mut().zip(values).for_each(|(d, v)| *d = v.to_f64());
        }
        _ => {
            let want = if input.is_f32() { "float32" } else { "float64" };
            return Err(PyTypeError::new_err(format!(
                "out must have the dtype of rewards ({want}), not {}",
                array.dtype()
            )));
        }
    }
    Ok(out.clone())
}

/// The reward types, by their Python names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DType {
    /// `"float32"`.
    F32,
    /// `"float64"`.
    F64,
    /// `"i16f16"`: Q16.16 fixed point, as firmware without an FPU runs it.
    I16F16,
    /// `"i32f32"`: Q32.32 fixed point.
    I32F32,
}

impl DType {
    /// From the Python name.
    ///
    /// # Errors
    /// `ValueError` naming the accepted ones.
    pub fn parse(name: &str) -> PyResult<Self> {
        match name {
            "float32" => Ok(Self::F32),
            "float64" => Ok(Self::F64),
            "i16f16" => Ok(Self::I16F16),
            "i32f32" => Ok(Self::I32F32),
            _ => Err(PyValueError::new_err(format!(
                "dtype must be 'float32', 'float64', 'i16f16' or 'i32f32', not {name:?}"
            ))),
        }
    }

    /// The Python name.
    pub fn name(self) -> &'static str {
        match self {
            Self::F32 => "float32",
            Self::F64 => "float64",
            Self::I16F16 => "i16f16",
            Self::I32F32 => "i32f32",
        }
    }
}

/// Batches at least this long are processed with the GIL released; for shorter ones releasing
/// and re-acquiring it costs more than the work (a single reward's push is about a microsecond).
pub const DETACH_MIN: usize = 64;

/// Runs `f` with the GIL released when the batch has [`DETACH_MIN`] rewards or more.
pub fn run<R, F>(py: Python<'_>, len: usize, f: F) -> R
where
    F: pyo3::marker::Ungil + FnOnce() -> R,
    R: pyo3::marker::Ungil,
{
    if len >= DETACH_MIN { py.detach(f) } else { f() }
}

/// In-place batches of at most this many rewards are shaped right in the array's memory, with
/// the GIL held: a minibatch's shaping (256 rewards: about 8 us with the exact activation)
/// costs little more than copying it out, releasing the GIL and copying it back would add.
pub const IN_PLACE_MAX: usize = 4096;

/// `f` on the array's own memory when `out` is `rewards` itself, a contiguous, writeable 1-D
/// array of the shaper's reward type `T` with 1 to [`IN_PLACE_MAX`] elements; `None` (and
/// nothing done) otherwise, for the general path to handle, errors included.
pub fn in_place<T: numpy::Element, R>(
    rewards: &Bound<'_, PyAny>,
    out: Option<&Bound<'_, PyAny>>,
    f: impl FnOnce(&mut [T]) -> R,
) -> Option<R> {
    if !out.is_some_and(|o| o.is(rewards)) {
        return None;
    }
    let array = rewards.cast::<PyArray1<T>>().ok()?;
    if array.len() == 0 || array.len() > IN_PLACE_MAX {
        return None;
    }
    let mut borrowed = array.try_readwrite().ok()?;
    Some(f(borrowed.as_slice_mut().ok()?))
}
