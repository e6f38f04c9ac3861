//! The C functions: `rrs_f32_*` (`float`) and `rrs_q16_*` (Q16.16 in an `int32_t`).
//!
//! Common to every function that takes a state `mem`: [`RRS_ERR_NULL`] for NULL,
//! [`RRS_ERR_ALIGN`] when it is not aligned to [`RRS_STATE_ALIGN`], [`RRS_ERR_UNINIT`] without
//! this format's tag, [`RRS_ERR_CORRUPT`] when the tag is there but the state is stale or
//! damaged, [`RRS_ERR_OVERLAP`] when an output lies inside the state's [`RRS_STATE_SIZE`]
//! bytes. On any error nothing changed and no output was written. Any contents of the state
//! memory are safe to pass (no bit pattern is undefined behaviour); a state must not be used by
//! two calls at the same time.

use core::ffi::c_void;
use core::mem::{align_of, size_of};

use rrs_core::fixed::types::I16F16;

use crate::ops;
use crate::state::Loaded;
#[allow(unused_imports)] // the documentation's links
use crate::*;

// Q16.16 values cross the boundary as `int32_t`; `I16F16` is a transparent `i32`.
const _: () =
    assert!(size_of::<i32>() == size_of::<I16F16>() && align_of::<i32>() == align_of::<I16F16>());

/// Initializes a `float` shaper in `mem`: `len` bytes, at least [`RRS_STATE_SIZE`], aligned to
/// [`RRS_STATE_ALIGN`].
///
/// Returns [`RRS_OK`], [`RRS_ERR_NULL`], [`RRS_ERR_SIZE`], [`RRS_ERR_ALIGN`] or
/// [`RRS_ERR_CONFIG`] (the same rules for both number formats); on an error `mem` is unchanged.
///
/// # Safety
/// `mem` is NULL or valid for writes of `len` bytes; `config` is NULL or points to an
/// `RrsConfig`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_f32_init(
    mem: *mut c_void,
    len: usize,
    config: *const RrsConfig,
) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { ops::init::<f32>(mem, len, config) }
}

/// Adds a reward to the statistics and takes one step of the alpha rule.
///
/// Returns [`RRS_OK`]; [`RRS_ERR_NON_FINITE`] for a NaN or infinite reward, [`RRS_ERR_RANGE`]
/// when the statistics would no longer be finite (`float`); or a state error:
/// [`RRS_ERR_NULL`], [`RRS_ERR_ALIGN`], [`RRS_ERR_UNINIT`] or [`RRS_ERR_CORRUPT`]. On an error nothing changed.
///
/// # Safety
/// `mem` is NULL or valid for reads and writes of [`RRS_STATE_SIZE`] bytes, whatever they hold
/// (state memory not written by `rrs_f32_init` gives [`RRS_ERR_UNINIT`] or [`RRS_ERR_CORRUPT`]),
/// and no other call uses it at the same time.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_f32_observe(mem: *mut c_void, reward: f32) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { ops::observe(mem, reward) }
}

/// Shapes a reward with the current statistics and alpha into `*out`; changes nothing.
///
/// Returns [`RRS_OK`]; [`RRS_ERR_EMPTY`] (no reward observed yet), [`RRS_ERR_NON_FINITE`],
/// [`RRS_ERR_RANGE`] when the shaped value would not be finite (`float`), [`RRS_ERR_NULL`] or
/// [`RRS_ERR_OVERLAP`] for `out`; or a state error. `*out` is written only on success.
///
/// # Safety
/// `mem` as for `rrs_f32_observe`; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_f32_shape(mem: *const c_void, reward: f32, out: *mut f32) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { ops::shape(mem, reward, out, |y| y) }
}

/// One stream step: observes the reward, then shapes it into `*out`.
///
/// Returns the codes of `rrs_f32_observe` and `rrs_f32_shape`; on any error (a shaped value
/// that would not be finite, a NULL or overlapping `out`) nothing is observed.
///
/// # Safety
/// `mem` as for `rrs_f32_observe`; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_f32_step(mem: *mut c_void, reward: f32, out: *mut f32) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { ops::step(mem, reward, out, |y| y) }
}

/// Shapes `n` rewards in place with the current statistics and alpha.
///
/// Returns [`RRS_OK`], or with the array untouched: [`RRS_ERR_EMPTY`], [`RRS_ERR_NON_FINITE`]
/// (if any reward is), [`RRS_ERR_RANGE`] (if any shaped value would not be finite, `float`),
/// [`RRS_ERR_NULL`] (`rewards` NULL with `n > 0`), [`RRS_ERR_SIZE`] (`n` values are more than
/// `PTRDIFF_MAX` bytes or run past the end of the address space), [`RRS_ERR_ALIGN`] (`rewards`
/// misaligned), [`RRS_ERR_OVERLAP`] (the array overlaps the state), or a state error.
/// `rewards` may be NULL when `n` is 0.
///
/// # Safety
/// `mem` as for `rrs_f32_observe`; `rewards` is NULL or points to `n` readable and writable
/// values.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_f32_shape_batch(
    mem: *const c_void,
    rewards: *mut f32,
    n: usize,
) -> i32 {
    // SAFETY: forwarded contract; `f32` has the layout of `f32`.
    unsafe { ops::shape_batch::<f32>(mem, rewards, n) }
}

/// The current alpha into `*out`.
///
/// Returns [`RRS_OK`], [`RRS_ERR_NULL`] or [`RRS_ERR_OVERLAP`] for `out`, or a state error.
///
/// # Safety
/// `mem` as for `rrs_f32_observe`; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_f32_alpha(mem: *const c_void, out: *mut f32) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { ops::query(mem, out, |s: &Loaded<f32>| s.alpha.alpha()) }
}

/// The number of rewards observed into `*out`.
///
/// Returns [`RRS_OK`], [`RRS_ERR_NULL`] or [`RRS_ERR_OVERLAP`] for `out`, or a state error.
///
/// # Safety
/// `mem` as for `rrs_f32_observe`; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_f32_count(mem: *const c_void, out: *mut u64) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { ops::query(mem, out, ops::count::<f32>) }
}

/// Forgets every reward and restarts the alpha rule; the configuration stays.
///
/// Returns [`RRS_OK`] or a state error: a damaged state is not reset, initialize it again.
///
/// # Safety
/// `mem` as for `rrs_f32_observe`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_f32_reset(mem: *mut c_void) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { ops::reset::<f32>(mem) }
}

/// Initializes a Q16.16 (`int32_t`, value = raw / 65536) shaper in `mem`: `len` bytes, at
/// least [`RRS_STATE_SIZE`], aligned to [`RRS_STATE_ALIGN`].
///
/// Returns [`RRS_OK`], [`RRS_ERR_NULL`], [`RRS_ERR_SIZE`], [`RRS_ERR_ALIGN`] or
/// [`RRS_ERR_CONFIG`] (the same rules for both number formats); on an error `mem` is unchanged.
///
/// # Safety
/// `mem` is NULL or valid for writes of `len` bytes; `config` is NULL or points to an
/// `RrsConfig`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_q16_init(
    mem: *mut c_void,
    len: usize,
    config: *const RrsConfig,
) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { ops::init::<I16F16>(mem, len, config) }
}

/// Adds a reward to the statistics and takes one step of the alpha rule.
///
/// Returns [`RRS_OK`]; [`RRS_ERR_NON_FINITE`] for a NaN or infinite reward, [`RRS_ERR_RANGE`]
/// when the statistics would no longer be finite (`float`); or a state error:
/// [`RRS_ERR_NULL`], [`RRS_ERR_ALIGN`], [`RRS_ERR_UNINIT`] or [`RRS_ERR_CORRUPT`]. On an error nothing changed.
///
/// # Safety
/// `mem` is NULL or valid for reads and writes of [`RRS_STATE_SIZE`] bytes, whatever they hold
/// (state memory not written by `rrs_q16_init` gives [`RRS_ERR_UNINIT`] or [`RRS_ERR_CORRUPT`]),
/// and no other call uses it at the same time.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_q16_observe(mem: *mut c_void, reward: i32) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { ops::observe(mem, I16F16::from_bits(reward)) }
}

/// Shapes a reward with the current statistics and alpha into `*out`; changes nothing.
///
/// Returns [`RRS_OK`]; [`RRS_ERR_EMPTY`] (no reward observed yet), [`RRS_ERR_NON_FINITE`],
/// [`RRS_ERR_RANGE`] when the shaped value would not be finite (`float`), [`RRS_ERR_NULL`] or
/// [`RRS_ERR_OVERLAP`] for `out`; or a state error. `*out` is written only on success.
///
/// # Safety
/// `mem` as for `rrs_q16_observe`; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_q16_shape(mem: *const c_void, reward: i32, out: *mut i32) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { ops::shape(mem, I16F16::from_bits(reward), out, I16F16::to_bits) }
}

/// One stream step: observes the reward, then shapes it into `*out`.
///
/// Returns the codes of `rrs_q16_observe` and `rrs_q16_shape`; on any error (a shaped value
/// that would not be finite, a NULL or overlapping `out`) nothing is observed.
///
/// # Safety
/// `mem` as for `rrs_q16_observe`; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_q16_step(mem: *mut c_void, reward: i32, out: *mut i32) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { ops::step(mem, I16F16::from_bits(reward), out, I16F16::to_bits) }
}

/// Shapes `n` rewards in place with the current statistics and alpha.
///
/// Returns [`RRS_OK`], or with the array untouched: [`RRS_ERR_EMPTY`], [`RRS_ERR_NON_FINITE`]
/// (if any reward is), [`RRS_ERR_RANGE`] (if any shaped value would not be finite, `float`),
/// [`RRS_ERR_NULL`] (`rewards` NULL with `n > 0`), [`RRS_ERR_SIZE`] (`n` values are more than
/// `PTRDIFF_MAX` bytes or run past the end of the address space), [`RRS_ERR_ALIGN`] (`rewards`
/// misaligned), [`RRS_ERR_OVERLAP`] (the array overlaps the state), or a state error.
/// `rewards` may be NULL when `n` is 0.
///
/// # Safety
/// `mem` as for `rrs_q16_observe`; `rewards` is NULL or points to `n` readable and writable
/// values.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_q16_shape_batch(
    mem: *const c_void,
    rewards: *mut i32,
    n: usize,
) -> i32 {
    // SAFETY: forwarded contract; `i32` has the layout of `I16F16`.
    unsafe { ops::shape_batch::<I16F16>(mem, rewards.cast::<I16F16>(), n) }
}

/// The current alpha into `*out`.
///
/// Returns [`RRS_OK`], [`RRS_ERR_NULL`] or [`RRS_ERR_OVERLAP`] for `out`, or a state error.
///
/// # Safety
/// `mem` as for `rrs_q16_observe`; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_q16_alpha(mem: *const c_void, out: *mut i32) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { ops::query(mem, out, |s: &Loaded<I16F16>| s.alpha.alpha().to_bits()) }
}

/// The number of rewards observed into `*out`.
///
/// Returns [`RRS_OK`], [`RRS_ERR_NULL`] or [`RRS_ERR_OVERLAP`] for `out`, or a state error.
///
/// # Safety
/// `mem` as for `rrs_q16_observe`; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_q16_count(mem: *const c_void, out: *mut u64) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { ops::query(mem, out, ops::count::<I16F16>) }
}

/// Forgets every reward and restarts the alpha rule; the configuration stays.
///
/// Returns [`RRS_OK`] or a state error: a damaged state is not reset, initialize it again.
///
/// # Safety
/// `mem` as for `rrs_q16_observe`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_q16_reset(mem: *mut c_void) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { ops::reset::<I16F16>(mem) }
}
