//! C API of [`rrs_core`]: Rational Reward Shaping for C firmware.
//!
//! * The shaper lives in memory the caller provides ([`RRS_STATE_SIZE`] bytes aligned to
//!   [`RRS_STATE_ALIGN`]); nothing is allocated.
//! * Every function returns an error code ([`RRS_OK`] or a negative `RRS_ERR_*`) and writes its
//!   result through an out-pointer; none panics.
//! * Two number formats: `float` (`rrs_f32_*`) and Q16.16 fixed point in an `int32_t`
//!   (`rrs_q16_*`, rrs-core's `I16F16`: the choice for cores without an FPU).
//!
//! The header `include/rrs.h` is generated from this file by cbindgen; the test
//! `tests/header.rs` fails when it is stale.
#![cfg_attr(not(test), no_std)]

#[cfg(not(target_os = "none"))]
extern crate std;

use core::ffi::c_void;
use core::mem::{align_of, size_of};

use rrs_core::fixed::types::I16F16;
use rrs_core::{Activation, Config, ConfigError, Error, Real, Scale, Shaper};

/// Success.
pub const RRS_OK: i32 = 0;
/// A pointer argument was NULL.
pub const RRS_ERR_NULL: i32 = -1;
/// The state memory is smaller than [`RRS_STATE_SIZE`].
pub const RRS_ERR_SIZE: i32 = -2;
/// The state memory is not aligned to [`RRS_STATE_ALIGN`].
pub const RRS_ERR_ALIGN: i32 = -3;
/// The configuration is invalid (a non-positive alpha or eps, reversed alpha bounds, a zero
/// window, an unknown scale or activation code, or the exact activation in fixed point).
pub const RRS_ERR_CONFIG: i32 = -4;
/// A reward was NaN or infinite (`float` only); nothing changed.
pub const RRS_ERR_NON_FINITE: i32 = -5;
/// Shaping needs statistics: observe a reward first.
pub const RRS_ERR_EMPTY: i32 = -6;
/// The state memory was not initialized by the `init` function of this number format.
pub const RRS_ERR_UNINIT: i32 = -7;

/// Bytes of state memory a shaper needs (either number format, any target).
pub const RRS_STATE_SIZE: usize = 144;
/// Alignment of the state memory, in bytes.
pub const RRS_STATE_ALIGN: usize = 16;

/// `scale_D = max_D`, the paper's (with the guard `max(|min_D|, |max_D|)` when `max_D <= 0`).
pub const RRS_SCALE_MAX: u32 = 0;
/// `scale_D = max(|min_D|, |max_D|)`.
pub const RRS_SCALE_MAX_ABS: u32 = 1;
/// `scale_D = std_D`, the population standard deviation.
pub const RRS_SCALE_STD: u32 = 2;

/// Alpha is `alpha` and never changes: RRS(0.5), RRS(1).
pub const RRS_ALPHA_FIXED: u32 = 0;
/// The adaptive rule over `window` steps within `[alpha_min, alpha_max]`: RRS(auto).
pub const RRS_ALPHA_ADAPTIVE: u32 = 1;

/// The type's default: exact (libm) for `float`, rational for Q16.16.
pub const RRS_ACTIVATION_DEFAULT: u32 = 0;
/// Closed form through libm (`float` only).
pub const RRS_ACTIVATION_EXACT: u32 = 1;
/// Exp/log-free polynomial form: no libm call, the choice on cores without an FPU.
pub const RRS_ACTIVATION_RATIONAL: u32 = 2;

/// The shaper's configuration. [`rrs_config_default`] fills in the paper's defaults.
///
/// Values are `float` for both number formats; Q16.16 rounds them to nearest once, in `init`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RrsConfig {
    /// `RRS_SCALE_*`.
    pub scale: u32,
    /// `RRS_ALPHA_*`.
    pub alpha_mode: u32,
    /// Steps per alpha update (adaptive rule; at least 1).
    pub window: u32,
    /// `RRS_ACTIVATION_*`.
    pub activation: u32,
    /// The constant alpha (fixed rule; > 0).
    pub alpha: f32,
    /// Lower alpha bound (adaptive rule; > 0).
    pub alpha_min: f32,
    /// Upper alpha bound and initial alpha (adaptive rule; >= `alpha_min`).
    pub alpha_max: f32,
    /// Floor of `scale_D`; 0 selects the type's default (`1e-8`, or one LSB of Q16.16).
    pub eps: f32,
}

/// Memory layout of an initialized state: a tag saying which `init` wrote it, then the shaper.
#[repr(C)]
struct Slot<T: Real> {
    tag: u32,
    shaper: Shaper<T>,
}

const TAG_F32: u32 = u32::from_le_bytes(*b"RRSf");
const TAG_Q16: u32 = u32::from_le_bytes(*b"RRSq");

// The advertised size and alignment hold on every target this is built for.
const _: () = {
    assert!(size_of::<Slot<f32>>() <= RRS_STATE_SIZE);
    assert!(size_of::<Slot<I16F16>>() <= RRS_STATE_SIZE);
    assert!(align_of::<Slot<f32>>() <= RRS_STATE_ALIGN);
    assert!(align_of::<Slot<I16F16>>() <= RRS_STATE_ALIGN);
};

fn error_code(e: Error) -> i32 {
    match e {
        Error::NonFinite => RRS_ERR_NON_FINITE,
        Error::Empty => RRS_ERR_EMPTY,
        _ => RRS_ERR_CONFIG,
    }
}

/// The rrs-core configuration of a C one, in `T`.
fn to_config<T: Real>(c: &RrsConfig) -> Result<Config<T>, ConfigError> {
    let scale = match c.scale {
        RRS_SCALE_MAX => Scale::Max,
        RRS_SCALE_MAX_ABS => Scale::MaxAbs,
        RRS_SCALE_STD => Scale::Std,
        _ => return Err(ConfigError::EpsNotPositive),
    };
    let activation = match c.activation {
        RRS_ACTIVATION_DEFAULT => Activation::default_for::<T>(),
        RRS_ACTIVATION_EXACT => Activation::Exact,
        RRS_ACTIVATION_RATIONAL => Activation::Rational,
        _ => return Err(ConfigError::ExactNeedsFloat),
    };
    let real = |x: f32| T::from_f64(f64::from(x));
    let eps = if c.eps == 0.0 { T::DEFAULT_EPS } else { real(c.eps) };
    let config = Config::<T>::new().with_scale(scale).with_eps(eps).with_activation(activation);
    let config = match c.alpha_mode {
        RRS_ALPHA_FIXED => config.with_fixed_alpha(real(c.alpha)),
        RRS_ALPHA_ADAPTIVE => {
            config.with_adaptive_alpha(c.window, real(c.alpha_min), real(c.alpha_max))
        }
        _ => return Err(ConfigError::ZeroWindow),
    };
    config.validate()?;
    Ok(config)
}

/// Checks size and alignment, then writes an initialized slot.
///
/// # Safety
/// `mem` is NULL or valid for writes of `len` bytes.
unsafe fn init<T: Real>(tag: u32, mem: *mut c_void, len: usize, config: *const RrsConfig) -> i32 {
    if mem.is_null() || config.is_null() {
        return RRS_ERR_NULL;
    }
    if len < RRS_STATE_SIZE {
        return RRS_ERR_SIZE;
    }
    if !mem.addr().is_multiple_of(RRS_STATE_ALIGN) {
        return RRS_ERR_ALIGN;
    }
    // SAFETY: `config` is non-NULL and, by the contract of the public functions, points to a
    // readable `RrsConfig` (plain integers and floats: every bit pattern is valid).
    let c = unsafe { config.read_unaligned() };
    let shaper = match to_config::<T>(&c).map_err(Error::from).and_then(Shaper::new) {
        Ok(s) => s,
        Err(e) => return error_code(e),
    };
    // SAFETY: `mem` is non-NULL, aligned to RRS_STATE_ALIGN >= align_of::<Slot<T>>() and valid
    // for RRS_STATE_SIZE >= size_of::<Slot<T>>() bytes of writes (checked above and asserted at
    // compile time); `write` does not read or drop the old contents.
    unsafe { mem.cast::<Slot<T>>().write(Slot { tag, shaper }) };
    RRS_OK
}

/// The shaper in `mem`, if `mem` holds an initialized slot with this tag.
///
/// # Safety
/// `mem` is NULL, or points to `RRS_STATE_SIZE` readable bytes aligned to `RRS_STATE_ALIGN`
/// that were initialized by `init` (any tag) or zero-filled, and not accessed through any other
/// pointer during the returned borrow.
unsafe fn slot<'a, T: Real>(tag: u32, mem: *const c_void) -> Result<&'a Shaper<T>, i32> {
    if mem.is_null() {
        return Err(RRS_ERR_NULL);
    }
    if !mem.addr().is_multiple_of(RRS_STATE_ALIGN) {
        return Err(RRS_ERR_ALIGN);
    }
    // SAFETY: non-NULL and aligned (checked), and by the contract the first 4 bytes are
    // initialized (written by `init`, or zero).
    if unsafe { mem.cast::<u32>().read() } != tag {
        return Err(RRS_ERR_UNINIT);
    }
    // SAFETY: the tag says `init::<T>` wrote a `Slot<T>` here; aliasing is the caller's
    // contract.
    Ok(unsafe { &(*mem.cast::<Slot<T>>()).shaper })
}

/// Mutable counterpart of [`slot`].
///
/// # Safety
/// As for [`slot`], and the memory is writable.
unsafe fn slot_mut<'a, T: Real>(tag: u32, mem: *mut c_void) -> Result<&'a mut Shaper<T>, i32> {
    // SAFETY: same contract as `slot`, which checks the tag.
    unsafe { slot::<T>(tag, mem)? };
    // SAFETY: `slot` verified that an initialized `Slot<T>` is here; the caller guarantees
    // exclusive, writable access for the borrow.
    Ok(unsafe { &mut (*mem.cast::<Slot<T>>()).shaper })
}

/// Writes `value` through `out`, or reports NULL.
///
/// # Safety
/// `out` is NULL or valid for a write of `T`.
unsafe fn put<T>(out: *mut T, value: T) -> i32 {
    if out.is_null() {
        return RRS_ERR_NULL;
    }
    // SAFETY: non-NULL, and writable by the caller's contract (alignment: C pointers to
    // float/int32_t are aligned).
    unsafe { out.write(value) };
    RRS_OK
}

/// Fills `config` with the paper's defaults: scale `max_D`, adaptive alpha with window 100000
/// in `[0.5, 1.0]`, the type's default eps and activation.
///
/// # Safety
/// `config` is NULL or valid for a write of an `RrsConfig`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_config_default(config: *mut RrsConfig) -> i32 {
    let value = RrsConfig {
        scale: RRS_SCALE_MAX,
        alpha_mode: RRS_ALPHA_ADAPTIVE,
        window: 100_000,
        activation: RRS_ACTIVATION_DEFAULT,
        alpha: 1.0,
        alpha_min: 0.5,
        alpha_max: 1.0,
        eps: 0.0,
    };
    // SAFETY: forwarded contract.
    unsafe { put(config, value) }
}

/// Adds a reward (the body of the `observe` functions).
///
/// # Safety
/// The contract of [`slot_mut`].
unsafe fn observe<T: Real>(tag: u32, mem: *mut c_void, r: T) -> i32 {
    // SAFETY: forwarded contract.
    match unsafe { slot_mut::<T>(tag, mem) } {
        Ok(s) => s.observe(r).map_or_else(error_code, |()| RRS_OK),
        Err(e) => e,
    }
}

/// Shapes a reward (the body of the `shape` functions).
///
/// # Safety
/// The contract of [`slot`]; `out` is NULL or writable.
unsafe fn shape<T: Real, C>(
    tag: u32,
    mem: *const c_void,
    r: T,
    out: *mut C,
    from: fn(T) -> C,
) -> i32 {
    // SAFETY: forwarded contract.
    match unsafe { slot::<T>(tag, mem) } {
        Ok(s) => match s.shape(r) {
            // SAFETY: forwarded contract.
            Ok(y) => unsafe { put(out, from(y)) },
            Err(e) => error_code(e),
        },
        Err(e) => e,
    }
}

/// Observes, then shapes (the body of the `step` functions).
///
/// # Safety
/// The contract of [`slot_mut`]; `out` is NULL or writable.
unsafe fn step<T: Real, C>(tag: u32, mem: *mut c_void, r: T, out: *mut C, from: fn(T) -> C) -> i32 {
    if out.is_null() {
        return RRS_ERR_NULL;
    }
    // SAFETY: forwarded contract.
    match unsafe { slot_mut::<T>(tag, mem) } {
        Ok(s) => match s.step(r) {
            // SAFETY: forwarded contract.
            Ok(y) => unsafe { put(out, from(y)) },
            Err(e) => error_code(e),
        },
        Err(e) => e,
    }
}

/// Shapes `n` values in place (the body of the `shape_batch` functions).
///
/// # Safety
/// The contract of [`slot`]; `rewards` is NULL or points to `n` writable values of a type with
/// the layout of `T`, not aliased by `mem`.
unsafe fn shape_batch<T: Real>(tag: u32, mem: *const c_void, rewards: *mut T, n: usize) -> i32 {
    // SAFETY: forwarded contract.
    let s = match unsafe { slot::<T>(tag, mem) } {
        Ok(s) => s,
        Err(e) => return e,
    };
    let values: &mut [T] = if n == 0 {
        &mut []
    } else if rewards.is_null() {
        return RRS_ERR_NULL;
    } else {
        // SAFETY: non-NULL, `n` values of `T`'s layout, writable and unaliased by the contract.
        unsafe { core::slice::from_raw_parts_mut(rewards, n) }
    };
    s.shape_batch(values).map_or_else(error_code, |()| RRS_OK)
}

/// Reads something of the shaper (the body of the `alpha` and `count` functions).
///
/// # Safety
/// The contract of [`slot`]; `out` is NULL or writable.
unsafe fn query<T: Real, C>(
    tag: u32,
    mem: *const c_void,
    out: *mut C,
    get: fn(&Shaper<T>) -> C,
) -> i32 {
    // SAFETY: forwarded contract.
    match unsafe { slot::<T>(tag, mem) } {
        // SAFETY: forwarded contract.
        Ok(s) => unsafe { put(out, get(s)) },
        Err(e) => e,
    }
}

/// Forgets every reward (the body of the `reset` functions).
///
/// # Safety
/// The contract of [`slot_mut`].
unsafe fn reset<T: Real>(tag: u32, mem: *mut c_void) -> i32 {
    // SAFETY: forwarded contract.
    match unsafe { slot_mut::<T>(tag, mem) } {
        Ok(s) => {
            s.reset();
            RRS_OK
        }
        Err(e) => e,
    }
}

fn count<T: Real>(s: &Shaper<T>) -> u64 {
    use rrs_core::Statistics;
    s.stats().count()
}

// Q16.16 values cross the boundary as `int32_t`; `I16F16` is a transparent `i32`.
const _: () =
    assert!(size_of::<i32>() == size_of::<I16F16>() && align_of::<i32>() == align_of::<I16F16>());

/// Initializes a `float` shaper in `mem`: `len` bytes, at least [`RRS_STATE_SIZE`], aligned to
/// [`RRS_STATE_ALIGN`].
///
/// Returns [`RRS_OK`], [`RRS_ERR_NULL`], [`RRS_ERR_SIZE`], [`RRS_ERR_ALIGN`] or
/// [`RRS_ERR_CONFIG`]; on an error `mem` is unchanged.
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
    unsafe { init::<f32>(TAG_F32, mem, len, config) }
}

/// Adds a reward to the statistics and takes one step of the alpha rule.
///
/// Returns [`RRS_OK`], [`RRS_ERR_NON_FINITE`] (nothing changed), [`RRS_ERR_NULL`],
/// [`RRS_ERR_ALIGN`] or [`RRS_ERR_UNINIT`].
///
/// # Safety
/// `mem` is NULL, zero-filled ([`RRS_ERR_UNINIT`]) or initialized by `rrs_f32_init` (an
/// aligned state of another number format also gives [`RRS_ERR_UNINIT`]), and no other call
/// uses it at the same time.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_f32_observe(mem: *mut c_void, reward: f32) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { observe(TAG_F32, mem, reward) }
}

/// Shapes a reward with the current statistics and alpha into `*out`; changes nothing.
///
/// Returns [`RRS_OK`], [`RRS_ERR_EMPTY`] (no reward observed yet), [`RRS_ERR_NON_FINITE`],
/// [`RRS_ERR_NULL`], [`RRS_ERR_ALIGN`] or [`RRS_ERR_UNINIT`]; `*out` is written only on success.
///
/// # Safety
/// `mem` as for `rrs_f32_observe`; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_f32_shape(mem: *const c_void, reward: f32, out: *mut f32) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { shape(TAG_F32, mem, reward, out, |y| y) }
}

/// One stream step: observes the reward, then shapes it into `*out`.
///
/// Returns the codes of `rrs_f32_observe` and `rrs_f32_shape`; with `out` NULL nothing is
/// observed.
///
/// # Safety
/// `mem` as for `rrs_f32_observe`; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_f32_step(mem: *mut c_void, reward: f32, out: *mut f32) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { step(TAG_F32, mem, reward, out, |y| y) }
}

/// Shapes `n` rewards in place with the current statistics and alpha.
///
/// Returns [`RRS_OK`], or with the array untouched [`RRS_ERR_EMPTY`], [`RRS_ERR_NON_FINITE`]
/// (if any reward is), [`RRS_ERR_NULL`], [`RRS_ERR_ALIGN`] or [`RRS_ERR_UNINIT`]. `rewards` may
/// be NULL when `n` is 0.
///
/// # Safety
/// `mem` as for `rrs_f32_observe`; `rewards` is NULL or points to `n` writable values that do
/// not overlap the state.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_f32_shape_batch(
    mem: *const c_void,
    rewards: *mut f32,
    n: usize,
) -> i32 {
    // SAFETY: forwarded contract; `f32` has the layout of `f32`.
    unsafe { shape_batch::<f32>(TAG_F32, mem, rewards, n) }
}

/// The current alpha into `*out`.
///
/// # Safety
/// `mem` as for `rrs_f32_observe`; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_f32_alpha(mem: *const c_void, out: *mut f32) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { query(TAG_F32, mem, out, |s: &Shaper<f32>| s.alpha()) }
}

/// The number of rewards observed into `*out`.
///
/// # Safety
/// `mem` as for `rrs_f32_observe`; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_f32_count(mem: *const c_void, out: *mut u64) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { query(TAG_F32, mem, out, count::<f32>) }
}

/// Forgets every reward and restarts the alpha rule; the configuration stays.
///
/// # Safety
/// `mem` as for `rrs_f32_observe`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_f32_reset(mem: *mut c_void) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { reset::<f32>(TAG_F32, mem) }
}

/// Initializes a Q16.16 (`int32_t`, value = raw / 65536) shaper in `mem`: `len` bytes, at least [`RRS_STATE_SIZE`], aligned to
/// [`RRS_STATE_ALIGN`].
///
/// Returns [`RRS_OK`], [`RRS_ERR_NULL`], [`RRS_ERR_SIZE`], [`RRS_ERR_ALIGN`] or
/// [`RRS_ERR_CONFIG`]; on an error `mem` is unchanged.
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
    unsafe { init::<I16F16>(TAG_Q16, mem, len, config) }
}

/// Adds a reward to the statistics and takes one step of the alpha rule.
///
/// Returns [`RRS_OK`], [`RRS_ERR_NON_FINITE`] (nothing changed), [`RRS_ERR_NULL`],
/// [`RRS_ERR_ALIGN`] or [`RRS_ERR_UNINIT`].
///
/// # Safety
/// `mem` is NULL, zero-filled ([`RRS_ERR_UNINIT`]) or initialized by `rrs_q16_init` (an
/// aligned state of another number format also gives [`RRS_ERR_UNINIT`]), and no other call
/// uses it at the same time.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_q16_observe(mem: *mut c_void, reward: i32) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { observe(TAG_Q16, mem, I16F16::from_bits(reward)) }
}

/// Shapes a reward with the current statistics and alpha into `*out`; changes nothing.
///
/// Returns [`RRS_OK`], [`RRS_ERR_EMPTY`] (no reward observed yet), [`RRS_ERR_NON_FINITE`],
/// [`RRS_ERR_NULL`], [`RRS_ERR_ALIGN`] or [`RRS_ERR_UNINIT`]; `*out` is written only on success.
///
/// # Safety
/// `mem` as for `rrs_q16_observe`; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_q16_shape(mem: *const c_void, reward: i32, out: *mut i32) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { shape(TAG_Q16, mem, I16F16::from_bits(reward), out, I16F16::to_bits) }
}

/// One stream step: observes the reward, then shapes it into `*out`.
///
/// Returns the codes of `rrs_q16_observe` and `rrs_q16_shape`; with `out` NULL nothing is
/// observed.
///
/// # Safety
/// `mem` as for `rrs_q16_observe`; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_q16_step(mem: *mut c_void, reward: i32, out: *mut i32) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { step(TAG_Q16, mem, I16F16::from_bits(reward), out, I16F16::to_bits) }
}

/// Shapes `n` rewards in place with the current statistics and alpha.
///
/// Returns [`RRS_OK`], or with the array untouched [`RRS_ERR_EMPTY`], [`RRS_ERR_NON_FINITE`]
/// (if any reward is), [`RRS_ERR_NULL`], [`RRS_ERR_ALIGN`] or [`RRS_ERR_UNINIT`]. `rewards` may
/// be NULL when `n` is 0.
///
/// # Safety
/// `mem` as for `rrs_q16_observe`; `rewards` is NULL or points to `n` writable values that do
/// not overlap the state.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_q16_shape_batch(
    mem: *const c_void,
    rewards: *mut i32,
    n: usize,
) -> i32 {
    // SAFETY: forwarded contract; `i32` has the layout of `I16F16`.
    unsafe { shape_batch::<I16F16>(TAG_Q16, mem, rewards.cast::<I16F16>(), n) }
}

/// The current alpha into `*out`.
///
/// # Safety
/// `mem` as for `rrs_q16_observe`; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_q16_alpha(mem: *const c_void, out: *mut i32) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { query(TAG_Q16, mem, out, |s: &Shaper<I16F16>| s.alpha().to_bits()) }
}

/// The number of rewards observed into `*out`.
///
/// # Safety
/// `mem` as for `rrs_q16_observe`; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_q16_count(mem: *const c_void, out: *mut u64) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { query(TAG_Q16, mem, out, count::<I16F16>) }
}

/// Forgets every reward and restarts the alpha rule; the configuration stays.
///
/// # Safety
/// `mem` as for `rrs_q16_observe`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_q16_reset(mem: *mut c_void) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { reset::<I16F16>(TAG_Q16, mem) }
}

#[cfg(all(target_os = "none", feature = "panic-handler", not(test)))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    // Unreachable: no code path of this crate panics. Halting beats undefined behaviour.
    loop {
        core::hint::spin_loop();
    }
}

#[cfg(test)]
mod tests;
