//! The panic handler of bare-metal builds (`target_os = "none"`, feature `panic-handler`).
//!
//! No code path of this crate panics (the tests drive every entry point with arbitrary state
//! memory and arguments). Should one ever do, the handler calls `rrs_panic_hook`, which the
//! firmware may define (`void rrs_panic_hook(void)`, must not return: log, reset, halt). The
//! library's own definition is weak and executes a permanently undefined instruction (`udf`), so
//! the core takes a HardFault the firmware sees, rather than spinning silently.

unsafe extern "C" {
    /// Bare-metal ARM builds only: called should the library ever panic (no code path does).
    /// Define it in the firmware to log, reset or halt; it must not return. The library's own
    /// definition is weak and executes an undefined instruction (`udf`): the core takes a
    /// HardFault instead of spinning silently.
    pub fn rrs_panic_hook() -> !;
}

#[cfg(target_arch = "arm")]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    // SAFETY: a C function without arguments that does not return (its contract).
    unsafe { rrs_panic_hook() }
}

/// Other bare-metal architectures: a plain loop.
#[cfg(not(target_arch = "arm"))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {
        core::hint::spin_loop();
    }
}

// The weak default: UDF (HardFault), and should the fault handler return, again.
#[cfg(target_arch = "arm")]
core::arch::global_asm!(
    ".pushsection .text.rrs_panic_hook,\"ax\",%progbits",
    ".syntax unified",
    ".thumb",
    ".weak rrs_panic_hook",
    ".type rrs_panic_hook,%function",
    ".thumb_func",
    "rrs_panic_hook:",
    "udf #0",
    "b rrs_panic_hook",
    ".size rrs_panic_hook, . - rrs_panic_hook",
    ".popsection",
);
