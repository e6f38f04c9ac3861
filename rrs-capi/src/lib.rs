//! C API of [`rrs_core`]: Rational Reward Shaping for C firmware.
//!
//! * The shaper lives in memory the caller provides ([`RRS_STATE_SIZE`] bytes aligned to
//!   [`RRS_STATE_ALIGN`]); nothing is allocated.
//! * Every function returns an error code ([`RRS_OK`] or a negative `RRS_ERR_*`) and writes its
//!   result through an out-pointer; none panics.
//! * Two number formats: `float` (`rrs_f32_*`) and Q16.16 fixed point in an `int32_t`
//!   (`rrs_q16_*`, rrs-core's `I16F16`: the choice for cores without an FPU).
//!
//! * No bit pattern of the state memory is undefined behaviour: every call checks the state's
//!   tag, layout word, checksum and configuration before use (see `state`, and the README's
//!   Reliability section).
//!
//! The header `include/rrs.h` is generated from this crate by cbindgen; the test
//! `tests/header.rs` fails when it is stale.
#![cfg_attr(not(test), no_std)]

#[cfg(not(target_os = "none"))]
extern crate std;

mod api;
mod config;
mod format;
mod ops;
#[cfg(all(target_os = "none", feature = "panic-handler", not(test)))]
mod panic;
mod state;

pub use api::*;

/// Success. Every other code is negative. The functions that take a state return a *state
/// error* for unusable state memory: [`RRS_ERR_NULL`], [`RRS_ERR_ALIGN`], [`RRS_ERR_UNINIT`] or
/// [`RRS_ERR_CORRUPT`]; on any error nothing changed and no output was written.
pub const RRS_OK: i32 = 0;
/// A pointer argument was NULL.
pub const RRS_ERR_NULL: i32 = -1;
/// The state memory is smaller than [`RRS_STATE_SIZE`], or a batch is longer than `PTRDIFF_MAX`
/// bytes or runs past the end of the address space.
pub const RRS_ERR_SIZE: i32 = -2;
/// The state memory is not aligned to [`RRS_STATE_ALIGN`].
pub const RRS_ERR_ALIGN: i32 = -3;
/// The configuration is invalid: an unknown scale, alpha rule or activation code, the exact
/// activation in fixed point, a zero window, an alpha value (`alpha`, or `alpha_min` and
/// `alpha_max`) outside `[RRS_ALPHA_LOWEST, RRS_ALPHA_HIGHEST]` or NaN, `alpha_min > alpha_max`,
/// or an `eps` that is not 0 and not in `(0, RRS_EPS_HIGHEST]`, or rounds to 0 in the number
/// format. The same rules for both formats: values are checked as `float`s before rounding.
pub const RRS_ERR_CONFIG: i32 = -4;
/// A reward was NaN or infinite (`float` only); nothing changed.
pub const RRS_ERR_NON_FINITE: i32 = -5;
/// Shaping needs statistics: observe a reward first.
pub const RRS_ERR_EMPTY: i32 = -6;
/// The state memory was not initialized by the `init` function of this number format: its tag
/// is missing (zero-filled or never initialized memory) or is the other format's.
pub const RRS_ERR_UNINIT: i32 = -7;
/// The state memory has this format's tag, but is not a state of this build of the library, or
/// is damaged: its layout word (state size and layout version) differs, its configuration
/// checksum does not match, a configuration code or value is out of range, or its running alpha
/// is invalid. It was not used and nothing changed; initialize it again. A state kept in
/// retained RAM across a firmware update, or partly overwritten, gives this.
pub const RRS_ERR_CORRUPT: i32 = -8;
/// An output pointer or the batch array overlaps the state memory (its `RRS_STATE_SIZE` bytes);
/// nothing changed.
pub const RRS_ERR_OVERLAP: i32 = -9;
/// The result would not be finite (`float` only): a shaped value, or the statistics after an
/// observed reward (for example 2e38 after -2e38), would be infinite or NaN. Nothing changed and
/// no output was written.
pub const RRS_ERR_RANGE: i32 = -10;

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

/// Smallest accepted alpha value (`2^-10`; exact in both number formats).
pub const RRS_ALPHA_LOWEST: f32 = 0.0009765625;
/// Largest accepted alpha value (`2^10`).
pub const RRS_ALPHA_HIGHEST: f32 = 1024.0;
/// Largest accepted `eps` (`2^14`; Q16.16 holds up to `32768 - 2^-16`).
pub const RRS_EPS_HIGHEST: f32 = 16384.0;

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
    /// The constant alpha (fixed rule; in `[RRS_ALPHA_LOWEST, RRS_ALPHA_HIGHEST]`).
    pub alpha: f32,
    /// Lower alpha bound (adaptive rule; in `[RRS_ALPHA_LOWEST, RRS_ALPHA_HIGHEST]`).
    pub alpha_min: f32,
    /// Upper alpha bound and initial alpha (adaptive rule; `alpha_min <= alpha_max <=
    /// RRS_ALPHA_HIGHEST`).
    pub alpha_max: f32,
    /// Floor of `scale_D`: 0 selects the type's default (`1e-8`, or one LSB of Q16.16), else in
    /// `(0, RRS_EPS_HIGHEST]` and not rounding to 0 in the number format.
    pub eps: f32,
}

/// Fills `config` with the paper's defaults: scale `max_D`, adaptive alpha with window 100000
/// in `[0.5, 1.0]`, the type's default eps and activation.
///
/// # Safety
/// `config` is NULL or valid for a write of an `RrsConfig`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rrs_config_default(config: *mut RrsConfig) -> i32 {
    if config.is_null() {
        return RRS_ERR_NULL;
    }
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
    // SAFETY: non-NULL, and writable by the caller's contract (C pointers to structs are
    // aligned).
    unsafe { config.write(value) };
    RRS_OK
}

#[cfg(test)]
mod tests;
