#![doc = include_str!("../README.md")]

pub mod convert;
pub mod gather;
pub mod options;
pub mod persist;
pub mod py_replay;
pub mod py_shaper;
pub mod replay;
pub mod spec;
pub mod stream;

use pyo3::prelude::*;

/// The extension module `rrs._rrs`; the package `rrs` re-exports it.
#[pymodule]
#[pyo3(name = "_rrs")]
fn rrs_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<py_shaper::Shaper>()?;
    m.add_class::<py_replay::ReplayStats>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
