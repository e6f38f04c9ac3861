//! The state memory: its layout, the tag that says which build wrote it, and the checks that
//! every use makes before it trusts a byte of it.
//!
//! Layout (`repr(C)`, [`Slot`]): a header of four words — the format's magic, the layout word
//! (`VERSION << 16 | size_of::<Slot<T>>()`), a checksum of magic, layout word and
//! configuration, one reserved word (0) — then the configuration as [`Codes`], then the running
//! state: rrs-core's `RunningStats<T>` and `AlphaState<T>`.
//!
//! Why no bit pattern is undefined behaviour: the header and the configuration are plain
//! `u32`s, and the configuration is decoded (and rejected when invalid) on every use, never
//! read as a Rust enum. The running state is read by value: its types consist of integers,
//! `f32`s and Q16.16 numbers only (rrs-core's `Welford`/`ExactMoments32`, `CompensatedSum`/
//! `ExactSum64`, the extremes, alpha, `1 / alpha` and a `u32` step count), for which every bit
//! pattern is a valid value; the code that uses them is rrs-core's, which has no `unsafe`.
//! No reference into the caller's memory is ever formed: it is copied in and out.

use core::ffi::c_void;
use core::mem::{align_of, size_of};

use rrs_core::{AlphaState, Config, RunningStats};

use crate::config::{Codes, alpha_in_range, decode};
use crate::format::Format;
use crate::{RRS_ERR_CORRUPT, RRS_ERR_UNINIT, RRS_STATE_ALIGN, RRS_STATE_SIZE};

/// Version of the layout; part of the layout word. Version 1 was the tag followed by rrs-core's
/// `Shaper` (before issue 17).
pub(crate) const VERSION: u32 = 2;

/// The first four words of a state.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Header {
    pub magic: u32,
    pub layout: u32,
    pub check: u32,
    pub reserved: u32,
}

/// Memory layout of an initialized state.
#[repr(C)]
pub(crate) struct Slot<T: Format> {
    pub header: Header,
    pub codes: Codes,
    pub stats: RunningStats<T>,
    pub alpha: AlphaState<T>,
}

// The advertised size and alignment hold on every target this is built for, and the layout
// word has room for the size.
const _: () = {
    assert!(size_of::<Slot<f32>>() <= RRS_STATE_SIZE);
    assert!(size_of::<Slot<rrs_core::fixed::types::I16F16>>() <= RRS_STATE_SIZE);
    assert!(align_of::<Slot<f32>>() <= RRS_STATE_ALIGN);
    assert!(align_of::<Slot<rrs_core::fixed::types::I16F16>>() <= RRS_STATE_ALIGN);
    assert!(RRS_STATE_SIZE < 1 << 16);
};

/// The layout word of format `T`.
pub(crate) const fn layout<T: Format>() -> u32 {
    (VERSION << 16) | size_of::<Slot<T>>() as u32
}

/// FNV-1a (32 bits) of the little-endian bytes of `words`: every change of one to three bytes
/// changes it, any other change with probability `1 - 2^-32`.
pub(crate) fn checksum(words: &[u32]) -> u32 {
    let mut h: u32 = 0x811c_9dc5;
    for w in words {
        for b in w.to_le_bytes() {
            h = (h ^ u32::from(b)).wrapping_mul(0x0100_0193);
        }
    }
    h
}

/// The checksum of a header's magic and layout word and of the configuration.
pub(crate) fn check_of(magic: u32, layout: u32, codes: &Codes) -> u32 {
    let c = codes.words();
    checksum(&[magic, layout, c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]])
}

/// A state read from memory and found valid.
pub(crate) struct Loaded<T: Format> {
    pub config: Config<T>,
    pub stats: RunningStats<T>,
    pub alpha: AlphaState<T>,
}

/// A fresh state: header, configuration and empty running state.
pub(crate) fn fresh<T: Format>(codes: Codes, config: &Config<T>) -> Slot<T> {
    let (magic, layout) = (T::MAGIC, layout::<T>());
    Slot {
        header: Header { magic, layout, check: check_of(magic, layout, &codes), reserved: 0 },
        codes,
        stats: RunningStats::new(),
        alpha: AlphaState::new(&config.alpha),
    }
}

/// Reads and checks the state in `mem`.
///
/// # Safety
/// `mem` is non-NULL, aligned to `RRS_STATE_ALIGN` and valid for reads of `RRS_STATE_SIZE`
/// bytes (any contents).
pub(crate) unsafe fn load<T: Format>(mem: *const c_void) -> Result<Loaded<T>, i32> {
    let slot = mem.cast::<Slot<T>>();
    // SAFETY: in bounds and aligned by the contract (`Slot<T>` fits, see the assertions); a
    // `Header` is four `u32`s: any bits are valid.
    let header = unsafe { slot.cast::<Header>().read() };
    if header.magic != T::MAGIC {
        return Err(RRS_ERR_UNINIT);
    }
    // SAFETY: as above; `Codes` is eight `u32`s.
    let codes = unsafe { (&raw const (*slot).codes).read() };
    if header.layout != layout::<T>()
        || header.reserved != 0
        || header.check != check_of(header.magic, header.layout, &codes)
    {
        return Err(RRS_ERR_CORRUPT);
    }
    let config = decode::<T>(&codes).ok_or(RRS_ERR_CORRUPT)?;
    // SAFETY: in bounds and aligned; the running state's types hold only integers, `f32`s and
    // Q16.16 numbers, for which any bits are a valid value (see the module documentation).
    let (stats, alpha) =
        unsafe { ((&raw const (*slot).stats).read(), (&raw const (*slot).alpha).read()) };
    if !alpha_in_range(alpha.alpha()) {
        return Err(RRS_ERR_CORRUPT);
    }
    Ok(Loaded { config, stats, alpha })
}

/// Writes back the running state (the header and configuration stay as they are).
///
/// # Safety
/// As for [`load`], and writable.
pub(crate) unsafe fn store<T: Format>(
    mem: *mut c_void,
    stats: &RunningStats<T>,
    alpha: &AlphaState<T>,
) {
    let slot = mem.cast::<Slot<T>>();
    // SAFETY: in bounds, aligned and writable by the contract; plain values, nothing dropped.
    unsafe {
        (&raw mut (*slot).stats).write(*stats);
        (&raw mut (*slot).alpha).write(*alpha);
    }
}

/// Offset of the running state (what `observe` and `reset` write), for the tests.
#[cfg(test)]
pub(crate) const fn running_offset<T: Format>() -> usize {
    core::mem::offset_of!(Slot<T>, stats)
}
