//! A minibatch's rewards read from a replay buffer's reward array by index and shaped in the
//! same call: what `RRSReplayBuffer._get_samples` uses instead of NumPy's
//! `rewards[rows, cols].reshape(-1, 1)` followed by a reward hook (one call into Rust, one
//! new array, no pass over the minibatch in Python).

use numpy::ndarray::{Array2, ArrayView1, ArrayView2};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::{PyIndexError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use rrs_core::Error;

use crate::convert::IN_PLACE_MAX;

/// The index arrays as 1-D int64 (`np.intp`, what `np.random.randint` draws) arrays of one
/// non-zero length.
///
/// # Errors
/// `TypeError` for anything else than 1-D int64 arrays, `ValueError` for different lengths or
/// none.
pub fn indices<'py>(
    rows: &Bound<'py, PyAny>,
    cols: &Bound<'py, PyAny>,
) -> PyResult<(PyReadonlyArray1<'py, i64>, PyReadonlyArray1<'py, i64>)> {
    let one = |a: &Bound<'py, PyAny>, name: &str| {
        a.cast::<PyArray1<i64>>()
            .map(|a| a.readonly())
            .map_err(|_| PyTypeError::new_err(format!("{name} must be a 1-D int64 numpy.ndarray")))
    };
    let (r, c) = (one(rows, "rows")?, one(cols, "cols")?);
    let (n_r, n_c) = (r.as_array().len(), c.as_array().len());
    if n_r != n_c {
        return Err(PyValueError::new_err(format!("rows has {n_r} indices, cols {n_c}")));
    }
    if n_r == 0 {
        return Err(PyValueError::new_err("rows and cols are empty"));
    }
    Ok((r, c))
}

/// An index as NumPy takes it (negative ones count from the end), or `None` outside `size`.
#[inline(always)]
fn wrapped(i: i64, size: usize) -> Option<usize> {
    // `size` came from an array's length, so it fits in an i64.
    let j = if i < 0 { i.wrapping_add(size as i64) } else { i };
    usize::try_from(j).ok().filter(|&j| j < size)
}

/// NumPy's message for an index outside an axis.
#[cold]
fn out_of_bounds(i: i64, size: usize, axis: usize) -> PyErr {
    PyIndexError::new_err(format!("index {i} is out of bounds for axis {axis} with size {size}"))
}

/// `rewards[rows[k], cols[k]]` for every `k`, in order, into `out` (as long as `rows`).
///
/// # Errors
/// `IndexError` as NumPy's for an index outside the array; `out` may be partly written then.
pub fn gather<T: Copy>(
    rewards: ArrayView2<'_, T>,
    rows: ArrayView1<'_, i64>,
    cols: ArrayView1<'_, i64>,
    out: &mut [T],
) -> PyResult<()> {
    let (n_rows, n_cols) = rewards.dim();
    let at = |r: i64, c: i64| -> PyResult<(usize, usize)> {
        let row = wrapped(r, n_rows).ok_or_else(|| out_of_bounds(r, n_rows, 0))?;
        let col = wrapped(c, n_cols).ok_or_else(|| out_of_bounds(c, n_cols, 1))?;
        Ok((row, col))
    };
    match (rewards.as_slice(), rows.as_slice(), cols.as_slice()) {
        // SB3's arrays: C-contiguous rewards, fresh index arrays.
        (Some(flat), Some(rows), Some(cols)) => {
            for ((o, &r), &c) in out.iter_mut().zip(rows).zip(cols) {
                let (row, col) = at(r, c)?;
                *o = flat[row * n_cols + col];
            }
        }
        _ => {
            for ((o, &r), &c) in out.iter_mut().zip(rows).zip(cols) {
                *o = rewards[at(r, c)?];
            }
        }
    }
    Ok(())
}

/// `rewards[rows, cols]` shaped by `shape`, as a new `(len, 1)` array: SB3's reward column.
/// Up to [`IN_PLACE_MAX`] rewards are gathered and shaped right in the new array's memory
/// with the GIL held (a minibatch); longer batches are shaped with the GIL released.
///
/// # Errors
/// `TypeError` when `rewards` is not a 2-D array of `T` or the indices not 1-D int64 arrays,
/// `ValueError` for indices of different lengths, none, or rrs-core's refusal (empty
/// statistics, a non-finite reward), `IndexError` for an index outside `rewards`.
pub fn shape_at<'py, T, F>(
    py: Python<'py>,
    rewards: &Bound<'py, PyAny>,
    rows: &Bound<'py, PyAny>,
    cols: &Bound<'py, PyAny>,
    shape: F,
) -> PyResult<Bound<'py, PyArray2<T>>>
where
    T: numpy::Element + Copy + Send + Default,
    F: Fn(&mut [T]) -> Result<(), Error> + Sync,
{
    let (rows, cols) = indices(rows, cols)?;
    let rewards = rewards
        .cast::<PyArray2<T>>()
        .map_err(|_| {
            PyTypeError::new_err(format!(
                "rewards must be a 2-D numpy.ndarray of the statistics' dtype ({})",
                numpy::dtype::<T>(py)
            ))
        })?
        .readonly();
    let (view, r, c) = (rewards.as_array(), rows.as_array(), cols.as_array());
    let n = r.len();
    let error = |e: Error| PyValueError::new_err(e.to_string());
    if n <= IN_PLACE_MAX {
        let out = PyArray2::<T>::zeros(py, [n, 1], false);
        {
            let mut w = out.readwrite();
            let slice = w.as_slice_mut().expect("a new array is contiguous");
            gather(view, r, c, slice)?;
            shape(slice).map_err(error)?;
        }
        return Ok(out);
    }
    let mut v = vec![T::default(); n];
    gather(view, r, c, &mut v)?;
    py.detach(|| shape(&mut v)).map_err(error)?;
    let column = Array2::from_shape_vec((n, 1), v).expect("n rows of one column");
    Ok(PyArray2::from_owned_array(py, column))
}
