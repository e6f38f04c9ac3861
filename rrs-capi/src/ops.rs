//! The bodies of the C functions, generic over the number format: argument checks, then the
//! state checked and copied in, rrs-core's arithmetic, results checked, the state copied out.

use core::ffi::c_void;
use core::mem::size_of;

use rrs_core::{AlphaState, Error, RunningStats, Statistics, Summary};

use crate::config::encode;
use crate::format::Format;
use crate::state::{Loaded, fresh, load, store};
use crate::{
    RRS_ERR_ALIGN, RRS_ERR_CONFIG, RRS_ERR_CORRUPT, RRS_ERR_EMPTY, RRS_ERR_NON_FINITE,
    RRS_ERR_NULL, RRS_ERR_OVERLAP, RRS_ERR_RANGE, RRS_ERR_SIZE, RRS_OK, RRS_STATE_ALIGN,
    RRS_STATE_SIZE, RrsConfig,
};

/// Whether `len` bytes at `p` overlap the `RRS_STATE_SIZE` bytes of the state at `mem` (both
/// ranges are known not to wrap around the address space).
fn overlaps(mem: *const c_void, p: *const c_void, len: usize) -> bool {
    let (m, a) = (mem.addr(), p.addr());
    a < m + RRS_STATE_SIZE && m < a + len
}

/// NULL and alignment of the state memory.
fn check_mem(mem: *const c_void) -> Result<(), i32> {
    if mem.is_null() {
        return Err(RRS_ERR_NULL);
    }
    // `RRS_STATE_SIZE` bytes from an aligned address below `usize::MAX - RRS_STATE_SIZE` are
    // what the contract promises; an address closer to the end cannot hold them.
    if !mem.addr().is_multiple_of(RRS_STATE_ALIGN) || mem.addr() > usize::MAX - RRS_STATE_SIZE {
        return Err(RRS_ERR_ALIGN);
    }
    Ok(())
}

/// NULL and overlap of an output pointer.
fn check_out<C>(mem: *const c_void, out: *mut C) -> Result<(), i32> {
    if out.is_null() {
        return Err(RRS_ERR_NULL);
    }
    if out.addr() > usize::MAX - size_of::<C>() || overlaps(mem, out.cast(), size_of::<C>()) {
        return Err(RRS_ERR_OVERLAP);
    }
    Ok(())
}

/// The code of an rrs-core error from a checked state.
fn error_code(e: Error) -> i32 {
    match e {
        Error::NonFinite => RRS_ERR_NON_FINITE,
        Error::Empty => RRS_ERR_EMPTY,
        Error::OutOfRange => RRS_ERR_RANGE,
        // The configuration and alpha were checked on load: only a damaged state gets here.
        _ => RRS_ERR_CORRUPT,
    }
}

/// Checks memory and configuration, then writes a fresh state.
///
/// # Safety
/// `mem` is NULL or valid for writes of `len` bytes; `config` is NULL or readable.
pub(crate) unsafe fn init<T: Format>(
    mem: *mut c_void,
    len: usize,
    config: *const RrsConfig,
) -> i32 {
    if mem.is_null() || config.is_null() {
        return RRS_ERR_NULL;
    }
    if len < RRS_STATE_SIZE {
        return RRS_ERR_SIZE;
    }
    if let Err(e) = check_mem(mem) {
        return e;
    }
    // SAFETY: non-NULL and readable by the contract; plain integers and floats: any bits are
    // valid.
    let c = unsafe { config.read_unaligned() };
    let Some(codes) = encode::<T>(&c) else {
        return RRS_ERR_CONFIG;
    };
    let Some(cfg) = crate::config::decode::<T>(&codes) else {
        return RRS_ERR_CONFIG;
    };
    // SAFETY: non-NULL, aligned, `RRS_STATE_SIZE >= size_of::<Slot<T>>()` writable bytes
    // (checked above, asserted in `state`); `write` does not read or drop the old contents.
    unsafe { mem.cast::<crate::state::Slot<T>>().write(fresh(codes, &cfg)) };
    RRS_OK
}

/// Checks and copies in the state.
///
/// # Safety
/// `mem` is NULL or valid for reads of `RRS_STATE_SIZE` bytes.
unsafe fn loaded<T: Format>(mem: *const c_void) -> Result<Loaded<T>, i32> {
    check_mem(mem)?;
    // SAFETY: non-NULL and aligned (checked), readable by the contract.
    unsafe { load::<T>(mem) }
}

/// The statistics of a state, in range (see [`Format::in_range`]; a damaged state may hold
/// others).
fn summary<T: Format>(stats: &RunningStats<T>) -> Result<Summary<T>, i32> {
    let s = stats.summary().ok_or(RRS_ERR_EMPTY)?;
    if T::in_range(&s) { Ok(s) } else { Err(RRS_ERR_RANGE) }
}

/// Adds `r` to the statistics and steps the alpha rule; the new statistics, or nothing changed.
fn observe_in<T: Format>(s: &mut Loaded<T>, r: T) -> Result<Summary<T>, i32> {
    let mut stats = s.stats;
    stats.push(r).map_err(error_code)?;
    // Statistics out of range would spoil every later result until reset: refuse the reward.
    let summary = summary(&stats)?;
    s.alpha.step(&s.config.alpha, Some(summary.std), s.config.activation);
    s.stats = stats;
    Ok(summary)
}

/// Shapes `r`; a non-finite result is an error.
fn shape_in<T: Format>(s: &Loaded<T>, stats: &Summary<T>, r: T) -> Result<T, i32> {
    let y = s.config.shape_with(stats, s.alpha.alpha(), r).map_err(error_code)?;
    if y.is_finite() { Ok(y) } else { Err(RRS_ERR_RANGE) }
}

/// The body of `observe`.
///
/// # Safety
/// `mem` is NULL or valid for reads and writes of `RRS_STATE_SIZE` bytes.
pub(crate) unsafe fn observe<T: Format>(mem: *mut c_void, r: T) -> i32 {
    // SAFETY: forwarded contract.
    let mut s = match unsafe { loaded::<T>(mem) } {
        Ok(s) => s,
        Err(e) => return e,
    };
    match observe_in(&mut s, r) {
        Ok(_) => {
            // SAFETY: checked by `loaded`; writable by the contract.
            unsafe { store(mem, &s.stats, &s.alpha) };
            RRS_OK
        }
        Err(e) => e,
    }
}

/// The body of `shape`.
///
/// # Safety
/// `mem` as for [`observe`] (read only); `out` is NULL or valid for a write.
pub(crate) unsafe fn shape<T: Format, C>(
    mem: *const c_void,
    r: T,
    out: *mut C,
    to: fn(T) -> C,
) -> i32 {
    // SAFETY: forwarded contract.
    let result = unsafe { loaded::<T>(mem) }.and_then(|s| {
        check_out(mem, out)?;
        shape_in(&s, &summary(&s.stats)?, r)
    });
    match result {
        // SAFETY: non-NULL and outside the state (checked), writable by the contract.
        Ok(y) => unsafe { out.write(to(y)) },
        Err(e) => return e,
    }
    RRS_OK
}

/// The body of `step`: observe, then shape; on any error nothing changed.
///
/// # Safety
/// As for [`shape`], and `mem` writable.
pub(crate) unsafe fn step<T: Format, C>(
    mem: *mut c_void,
    r: T,
    out: *mut C,
    to: fn(T) -> C,
) -> i32 {
    // SAFETY: forwarded contract.
    let result = unsafe { loaded::<T>(mem) }.and_then(|mut s| {
        check_out(mem, out)?;
        let stats = observe_in(&mut s, r)?;
        shape_in(&s, &stats, r).map(|y| (s, y))
    });
    match result {
        Ok((s, y)) => {
            // SAFETY: checked; writable by the contract; `out` lies outside the state.
            unsafe {
                store(mem, &s.stats, &s.alpha);
                out.write(to(y));
            }
            RRS_OK
        }
        Err(e) => e,
    }
}

/// The body of `shape_batch`: `n` values at `rewards` shaped in place.
///
/// # Safety
/// `mem` as for [`shape`]; `rewards` is NULL or valid for reads and writes of `n` values.
pub(crate) unsafe fn shape_batch<T: Format>(mem: *const c_void, rewards: *mut T, n: usize) -> i32 {
    // SAFETY: forwarded contract.
    let s = match unsafe { loaded::<T>(mem) } {
        Ok(s) => s,
        Err(e) => return e,
    };
    if n == 0 {
        return RRS_OK;
    }
    if rewards.is_null() {
        return RRS_ERR_NULL;
    }
    // A slice may not be longer than isize::MAX bytes nor wrap around the address space.
    let bytes = match n.checked_mul(size_of::<T>()) {
        Some(b) if b <= isize::MAX as usize && rewards.addr().checked_add(b).is_some() => b,
        _ => return RRS_ERR_SIZE,
    };
    if !rewards.addr().is_multiple_of(align_of::<T>()) {
        return RRS_ERR_ALIGN;
    }
    if overlaps(mem, rewards.cast(), bytes) {
        return RRS_ERR_OVERLAP;
    }
    // SAFETY: non-NULL, aligned, `n` values within isize::MAX bytes (checked), readable and
    // writable by the contract, and no other reference to them or to the state exists.
    let values = unsafe { core::slice::from_raw_parts_mut(rewards, n) };
    match batch_in(&s, values) {
        Ok(()) => RRS_OK,
        Err(e) => e,
    }
}

/// Shapes `values` in place, or leaves them untouched on an error.
fn batch_in<T: Format>(s: &Loaded<T>, values: &mut [T]) -> Result<(), i32> {
    let stats = summary(&s.stats)?;
    if !T::all_finite(values) {
        return Err(RRS_ERR_NON_FINITE);
    }
    // Shaping is non-decreasing in the reward, so the results lie between those of the smallest
    // and the largest reward: when both are finite, all are.
    let (lo, hi) =
        values.iter().fold((values[0], values[0]), |(lo, hi), &r| (lo.min(r), hi.max(r)));
    shape_in(s, &stats, lo)?;
    shape_in(s, &stats, hi)?;
    s.config.shape_batch_with(&stats, s.alpha.alpha(), values).map_err(error_code)
}

/// The body of the queries (`alpha`, `count`).
///
/// # Safety
/// As for [`shape`].
pub(crate) unsafe fn query<T: Format, C>(
    mem: *const c_void,
    out: *mut C,
    get: fn(&Loaded<T>) -> C,
) -> i32 {
    // SAFETY: forwarded contract.
    match unsafe { loaded::<T>(mem) }.and_then(|s| check_out(mem, out).map(|()| get(&s))) {
        // SAFETY: non-NULL and outside the state (checked), writable by the contract.
        Ok(v) => unsafe { out.write(v) },
        Err(e) => return e,
    }
    RRS_OK
}

/// The body of `reset`: empty statistics, the alpha rule restarted, the configuration kept.
///
/// # Safety
/// As for [`observe`].
pub(crate) unsafe fn reset<T: Format>(mem: *mut c_void) -> i32 {
    // SAFETY: forwarded contract.
    match unsafe { loaded::<T>(mem) } {
        Ok(s) => {
            // SAFETY: checked; writable by the contract.
            unsafe { store(mem, &RunningStats::new(), &AlphaState::new(&s.config.alpha)) };
            RRS_OK
        }
        Err(e) => e,
    }
}

/// The count of a state.
pub(crate) fn count<T: Format>(s: &Loaded<T>) -> u64 {
    s.stats.count()
}
