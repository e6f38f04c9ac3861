//! Pickling, bytes and files of the Python classes' states, once for every class: the
//! [`Persistent`] trait, through rrs-std's checkpoint format (magic, version, length, CRC-32,
//! postcard payload; files written atomically).
//!
//! A class implements [`Persistent`] (its state and how to wrap one) and its `#[pymethods]`
//! block delegates `to_bytes`, `from_bytes`, `save`, `load`, `__reduce__` and `__eq__` to it in
//! one line each (PyO3 takes a class's Python methods from that one block only). A state
//! validates itself when it is deserialized, so a loaded object is as good as a constructed one.

use std::path::PathBuf;

use pyo3::PyTypeInfo;
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyTuple};
use rrs_std::checkpoint::{self, CheckpointError};
use serde::Serialize;
use serde::de::DeserializeOwned;

fn py_err(e: CheckpointError) -> PyErr {
    match e {
        CheckpointError::Io { .. } => PyOSError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// A Python class whose whole state is one serializable value.
pub trait Persistent: Sized {
    /// The state: compared by `__eq__`, checkpointed by the other methods.
    type State: Serialize + DeserializeOwned + PartialEq;

    /// The state now.
    fn state(&self) -> &Self::State;

    /// The object of a (deserialized, hence validated) state.
    fn from_state(state: Self::State) -> Self;

    /// `to_bytes()`: the state's checkpoint bytes.
    ///
    /// # Errors
    /// `ValueError` when encoding fails.
    fn checkpoint_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        Ok(PyBytes::new(py, &checkpoint::to_bytes(self.state()).map_err(py_err)?))
    }

    /// `from_bytes(data)`: the object of checkpoint bytes.
    ///
    /// # Errors
    /// `ValueError` naming what is wrong with the bytes.
    fn from_checkpoint_bytes(data: &[u8]) -> PyResult<Self> {
        checkpoint::from_bytes(data).map(Self::from_state).map_err(py_err)
    }

    /// `save(path)`: writes the checkpoint to a file, atomically.
    ///
    /// # Errors
    /// `OSError` when the file cannot be written.
    fn save_checkpoint(&self, path: PathBuf) -> PyResult<()> {
        checkpoint::save(path, self.state()).map_err(py_err)
    }

    /// `load(path)`: the object of a file written by `save`.
    ///
    /// # Errors
    /// `OSError` when the file cannot be read, `ValueError` when it is not such a checkpoint.
    fn load_checkpoint(path: PathBuf) -> PyResult<Self> {
        checkpoint::load(path).map(Self::from_state).map_err(py_err)
    }

    /// `__reduce__`: pickles as `Class.from_bytes(self.to_bytes())`.
    ///
    /// # Errors
    /// As [`checkpoint_bytes`](Self::checkpoint_bytes).
    fn reduce<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>>
    where
        Self: PyTypeInfo,
    {
        let from_bytes = Self::type_object(py).getattr("from_bytes")?;
        (from_bytes, (self.checkpoint_bytes(py)?,)).into_pyobject(py)
    }

    /// `__eq__`: the same state.
    fn same_state(&self, other: &Self) -> bool {
        self.state() == other.state()
    }
}
