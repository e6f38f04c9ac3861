//! Support for the firmware binaries of this crate: host files over semihosting, the raw
//! encoding of the numeric types, the panic handler, and the tiny input generator of the
//! footprint binaries.
//!
//! The on-target test protocol (all integers little-endian) is written by `host/` and read by
//! `src/bin/qemu-tests.rs`; `host/src/protocol.rs` is its other half. Input file `rrs-in.bin`,
//! a sequence of cases until end of file:
//!
//! ```text
//! case   := header (8 x u32) params (3 x u64) step{n}
//! header := MAGIC kind scale stats alpha_mode window n 0
//! params := a b eps        (fixed alpha: a; adaptive: a = alpha_min, b = alpha_max)
//! step   := r lo hi        (the reward and the accepted range of the shaped value)
//! ```
//!
//! Every value is the type's raw encoding ([`Raw`]). Output file `rrs-out.bin`: for every
//! case `MAGIC index n 0` (4 x u32), then per step `y alpha status` (3 x u64), where status is
//! [`STATUS_OK`], [`STATUS_OUT_OF_RANGE`] or [`STATUS_ERROR`].
#![no_std]

use core::panic::PanicInfo;

// The runtime (reset handler, `entry`) and semihosting of the architecture: cortex-m-rt and
// cortex-m-semihosting on Arm, riscv-rt and riscv-semihosting (the same API) on RISC-V.
#[cfg(target_arch = "arm")]
pub use cortex_m_rt::entry;
#[cfg(target_arch = "arm")]
pub use cortex_m_semihosting::{self as semihosting, hprintln};
#[cfg(target_arch = "riscv32")]
use riscv as _;
#[cfg(target_arch = "riscv32")]
pub use riscv_rt::entry;
#[cfg(target_arch = "riscv32")]
pub use riscv_semihosting::{self as semihosting, hprintln}; // its critical-section implementation (single hart)

use rrs_core::Real;
use rrs_core::fixed::types::{I16F16, I32F32};
use semihosting::debug;

/// First word of every case header: "RRS1".
pub const MAGIC: u32 = u32::from_le_bytes(*b"RRS1");
/// The shaped value lies in the host's range.
pub const STATUS_OK: u64 = 0;
/// The shaped value lies outside the host's range.
pub const STATUS_OUT_OF_RANGE: u64 = 1;
/// `observe` or `shape` returned an error.
pub const STATUS_ERROR: u64 = 2;

/// A numeric type with a 64-bit raw encoding: fixed-point bits sign-extended, `f32` bits
/// zero-extended.
pub trait Raw: Real {
    /// The value with these raw bits.
    fn from_raw(raw: u64) -> Self;
    /// The raw bits of the value.
    fn to_raw(self) -> u64;
}

impl Raw for I16F16 {
    fn from_raw(raw: u64) -> Self {
        I16F16::from_bits(raw as u32 as i32)
    }
    fn to_raw(self) -> u64 {
        self.to_bits() as i64 as u64
    }
}

impl Raw for I32F32 {
    fn from_raw(raw: u64) -> Self {
        I32F32::from_bits(raw as i64)
    }
    fn to_raw(self) -> u64 {
        self.to_bits() as u64
    }
}

impl Raw for f32 {
    fn from_raw(raw: u64) -> Self {
        f32::from_bits(raw as u32)
    }
    fn to_raw(self) -> u64 {
        u64::from(self.to_bits())
    }
}

/// A file on the host, opened through semihosting (QEMU's `target=native`: paths are
/// relative to QEMU's working directory).
pub struct HostFile(usize);

/// SYS_OPEN modes (ARM semihosting specification, table "Value of mode").
const MODE_READ_BINARY: usize = 1;
const MODE_WRITE_BINARY: usize = 5;

impl HostFile {
    fn open(path: &[u8], mode: usize) -> Option<Self> {
        // SYS_OPEN wants a NUL-terminated name and its length without the NUL.
        let len = path.len().checked_sub(1)?;
        if path[len] != 0 {
            return None;
        }
        // SAFETY: SYS_OPEN reads `len + 1` bytes from `path`, which is a live slice of that
        // length, and writes no guest memory.
        let handle = unsafe { semihosting::syscall!(OPEN, path.as_ptr(), mode, len) };
        (handle != usize::MAX).then_some(Self(handle))
    }

    /// Opens `path` (NUL-terminated) for reading.
    pub fn open_read(path: &[u8]) -> Option<Self> {
        Self::open(path, MODE_READ_BINARY)
    }

    /// Creates or truncates `path` (NUL-terminated) for writing.
    pub fn create(path: &[u8]) -> Option<Self> {
        Self::open(path, MODE_WRITE_BINARY)
    }

    /// Reads up to `buf.len()` bytes; returns how many were read (0 at end of file).
    pub fn read(&mut self, buf: &mut [u8]) -> usize {
        // SAFETY: SYS_READ writes at most `buf.len()` bytes into `buf`, a live exclusive
        // slice; it returns the number of bytes *not* read.
        let not_read = unsafe { semihosting::syscall!(READ, self.0, buf.as_mut_ptr(), buf.len()) };
        buf.len().saturating_sub(not_read)
    }

    /// Fills `buf` completely; `false` at end of file or on a short read.
    pub fn read_exact(&mut self, buf: &mut [u8]) -> bool {
        let mut done = 0;
        while done < buf.len() {
            let n = self.read(&mut buf[done..]);
            if n == 0 {
                return false;
            }
            done += n;
        }
        true
    }

    /// Writes all of `buf`; `false` on error.
    pub fn write_all(&mut self, buf: &[u8]) -> bool {
        // SAFETY: SYS_WRITE reads `buf.len()` bytes from `buf`, a live slice; it returns the
        // number of bytes *not* written.
        let not_written = unsafe { semihosting::syscall!(WRITE, self.0, buf.as_ptr(), buf.len()) };
        not_written == 0
    }
}

impl Drop for HostFile {
    fn drop(&mut self) {
        // SAFETY: SYS_CLOSE takes the handle that SYS_OPEN returned and touches no guest memory.
        unsafe {
            semihosting::syscall!(CLOSE, self.0);
        }
    }
}

/// Ends the QEMU run with a pass (`true`) or fail exit code.
pub fn exit(pass: bool) -> ! {
    debug::exit(if pass { debug::EXIT_SUCCESS } else { debug::EXIT_FAILURE });
    // Only reached without a debugger or semihosting host.
    loop {
        core::hint::spin_loop();
    }
}

/// A 32-bit linear congruential generator (Numerical Recipes constants): the footprint
/// binaries' source of rewards, the same in the firmware with and without the shaper.
#[inline(always)]
pub fn lcg(state: &mut u32) -> u32 {
    *state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
    *state
}

/// Steps the footprint and instruction-count binaries run before they exit.
pub const FOOTPRINT_STEPS: u32 = 1000;

#[panic_handler]
fn panic(_: &PanicInfo) -> ! {
    exit(false)
}
