//! Bytes and files of a state, through rrs-std's checkpoint format (magic, version, length,
//! CRC-32, postcard payload; files written atomically).

use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use rrs_std::checkpoint::{self, CheckpointError};
use serde::Serialize;
use serde::de::DeserializeOwned;

fn py_err(e: CheckpointError) -> PyErr {
    match e {
        CheckpointError::Io { .. } => PyOSError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// The checkpoint bytes of a state.
///
/// # Errors
/// `ValueError` when encoding fails.
pub fn to_bytes<T: Serialize>(value: &T) -> PyResult<Vec<u8>> {
    checkpoint::to_bytes(value).map_err(py_err)
}

/// A state from checkpoint bytes.
///
/// # Errors
/// `ValueError` naming what is wrong with the bytes.
pub fn from_bytes<T: DeserializeOwned>(bytes: &[u8]) -> PyResult<T> {
    checkpoint::from_bytes(bytes).map_err(py_err)
}

/// Writes a state's checkpoint to a file, atomically.
///
/// # Errors
/// `OSError` when the file cannot be written.
pub fn save<T: Serialize>(path: std::path::PathBuf, value: &T) -> PyResult<()> {
    checkpoint::save(path, value).map_err(py_err)
}

/// Reads a state's checkpoint from a file.
///
/// # Errors
/// `OSError` when the file cannot be read, `ValueError` when it is not such a checkpoint.
pub fn load<T: DeserializeOwned>(path: std::path::PathBuf) -> PyResult<T> {
    checkpoint::load(path).map_err(py_err)
}
