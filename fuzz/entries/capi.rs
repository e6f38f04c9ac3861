//! Fuzz entry of the C API (rrs-capi) fed arbitrary state memory, configurations and
//! arguments: shared by `fuzz_targets/capi.rs` (libFuzzer under AddressSanitizer) and
//! rrs-capi's `tests/fuzz_corpus.rs` (stable replay). It extends the proptest model of
//! `rrs-capi/src/tests/fuzz.rs` with NULL, misaligned, short and overlapping pointers, state
//! damaged between calls, and memory allocated to its exact size, so that ASan sees any read
//! or write outside what the contract allows.
//!
//! Input: byte 0 picks the format (bit 0: Q16.16) and the start (bit 1: `init` from the next
//! 32 bytes, else the next `RRS_STATE_SIZE` bytes are the state memory); then calls, one
//! opcode byte and its arguments each, until the input ends (missing bytes read as 0).
//! Property: every call returns one of its documented codes; an error leaves the state memory
//! and outputs as they were; a success gives finite outputs and an alpha in range.

use core::ffi::c_void;

use rrs_capi::*;

/// Bytes of the input, read in order; 0 once it is exhausted.
struct Reader<'a>(&'a [u8]);

impl Reader<'_> {
    fn u8(&mut self) -> u8 {
        let (&b, rest) = self.0.split_first().unwrap_or((&0, &[]));
        self.0 = rest;
        b
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }
    fn config(&mut self) -> RrsConfig {
        // Small codes and windows most of the time, any bits otherwise.
        let code = |r: &mut Self| {
            let b = r.u8();
            if b < 200 { u32::from(b % 4) } else { r.u32() }
        };
        let value = |r: &mut Self| {
            const TYPICAL: [f32; 8] = [0.0, 0.5, 1.0, 2.0, 1e-3, 1024.0, 1e-6, 20000.0];
            let b = r.u8();
            if b < 160 { TYPICAL[usize::from(b % 8)] } else { f32::from_bits(r.u32()) }
        };
        RrsConfig {
            scale: code(self),
            alpha_mode: code(self) % 4,
            window: if self.u8() < 200 { u32::from(self.u8()) } else { self.u32() },
            activation: code(self),
            alpha: value(self),
            alpha_min: value(self),
            alpha_max: value(self),
            eps: value(self),
        }
    }
}

/// Memory of exactly `len` bytes (rounded up to 16), aligned to 16.
fn block(len: usize) -> Vec<u128> {
    vec![0u128; len.div_ceil(16).max(1)]
}

fn bytes(b: &mut [u128]) -> &mut [u8] {
    // SAFETY: u128 has no padding; any bytes are a valid u8.
    unsafe { core::slice::from_raw_parts_mut(b.as_mut_ptr().cast(), b.len() * 16) }
}

/// Runs one input; panics when the property is broken.
pub fn run(data: &[u8]) {
    let mut r = Reader(data);
    let head = r.u8();
    let q16 = head & 1 == 1;
    let mut state = block(RRS_STATE_SIZE);
    let base = state.as_mut_ptr().cast::<c_void>();
    if head & 2 == 2 {
        let c = r.config();
        // SAFETY: aligned, writable memory of RRS_STATE_SIZE bytes; a valid configuration.
        let code = unsafe { init(q16, base, RRS_STATE_SIZE, &c) };
        assert!([RRS_OK, RRS_ERR_CONFIG].contains(&code), "init: {code}");
    } else {
        for b in bytes(&mut state) {
            *b = r.u8();
        }
    }
    while !r.0.is_empty() {
        call(&mut r, q16, &mut state);
    }
}

/// `rrs_*_init` of the format.
///
/// # Safety
/// As `rrs_f32_init`.
unsafe fn init(q16: bool, mem: *mut c_void, len: usize, c: *const RrsConfig) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { if q16 { rrs_q16_init(mem, len, c) } else { rrs_f32_init(mem, len, c) } }
}

/// One call, its arguments read from `r`.
fn call(r: &mut Reader, q16: bool, state: &mut [u128]) {
    let base = state.as_mut_ptr().cast::<c_void>();
    // The state pointer: mostly the state, else NULL or misaligned inside it (reading
    // RRS_STATE_SIZE bytes from there would leave the allocation: ASan would say so).
    let pick = r.u8();
    let (mem, mem_err) = match pick % 8 {
        6 => (core::ptr::null_mut(), Some(RRS_ERR_NULL)),
        // SAFETY: 1 to 15 bytes into a 144-byte allocation.
        7 => (unsafe { base.byte_add(usize::from(pick / 8 % 15) + 1) }, Some(RRS_ERR_ALIGN)),
        _ => (base, None),
    };
    // Output pointers: a fresh value, NULL, or inside the state.
    let out_pick = r.u8();
    let (mut f, mut q, mut n) = (f32::NAN, i32::MIN, u64::MAX);
    let inside = |k: u8| -> *mut c_void {
        // SAFETY: a 4-aligned offset below RRS_STATE_SIZE - 8 within the state.
        unsafe { base.byte_add(usize::from(k % 34) * 4) }
    };
    let (out_f, out_q, out_n, out_err): (*mut f32, *mut i32, *mut u64, Option<i32>) =
        match out_pick % 8 {
            6 => (
                core::ptr::null_mut(),
                core::ptr::null_mut(),
                core::ptr::null_mut(),
                Some(RRS_ERR_NULL),
            ),
            7 => {
                let p = inside(out_pick / 8);
                (p.cast(), p.cast(), p.cast(), Some(RRS_ERR_OVERLAP))
            }
            _ => (&raw mut f, &raw mut q, &raw mut n, None),
        };
    let before = state.to_vec();
    let state_errs = [RRS_ERR_UNINIT, RRS_ERR_CORRUPT];
    let reward = r.u32();
    let op = r.u8() % 10;
    // SAFETY: `mem` is the aligned 144-byte state, NULL, or misaligned within it (which the API
    // refuses before reading); output pointers are valid, NULL or inside the state; batch
    // arrays are valid for their length, or NULL.
    let (code, allowed, finite): (i32, &[i32], bool) = unsafe {
        match op {
            0 => {
                let c = r.config();
                let len = usize::from(r.u8()) * 2;
                // Pick 5: other memory of `len` bytes (init must not write past them).
                let mut other = block(len);
                let (m, l) = if pick % 8 == 5 {
                    (other.as_mut_ptr().cast(), len)
                } else {
                    (mem, RRS_STATE_SIZE)
                };
                let cfg: *const RrsConfig = if out_pick % 8 == 6 { core::ptr::null() } else { &c };
                let code = init(q16, m, l, cfg);
                if l < RRS_STATE_SIZE || cfg.is_null() || (pick % 8 != 5 && mem_err.is_some()) {
                    assert_ne!(code, RRS_OK, "init: RRS_OK for bad memory or configuration");
                }
                let ok: &[i32] =
                    &[RRS_OK, RRS_ERR_CONFIG, RRS_ERR_NULL, RRS_ERR_SIZE, RRS_ERR_ALIGN];
                (code, ok, true)
            }
            1 => {
                let code = if q16 {
                    rrs_q16_observe(mem, reward as i32)
                } else {
                    rrs_f32_observe(mem, f32::from_bits(reward))
                };
                (code, &[RRS_OK, RRS_ERR_NON_FINITE, RRS_ERR_RANGE], true)
            }
            2 | 3 => {
                let code = match (q16, op == 3) {
                    (true, false) => rrs_q16_shape(mem, reward as i32, out_q),
                    (true, true) => rrs_q16_step(mem, reward as i32, out_q),
                    (false, false) => rrs_f32_shape(mem, f32::from_bits(reward), out_f),
                    (false, true) => rrs_f32_step(mem, f32::from_bits(reward), out_f),
                };
                let ok: &[i32] = &[
                    RRS_OK,
                    RRS_ERR_NON_FINITE,
                    RRS_ERR_RANGE,
                    RRS_ERR_EMPTY,
                    RRS_ERR_NULL,
                    RRS_ERR_OVERLAP,
                ];
                (code, ok, q16 || f.is_finite())
            }
            4 => {
                let len = usize::from(r.u8() % 48);
                let mut values: Vec<u32> = (0..len).map(|_| r.u32()).collect();
                let given = values.clone();
                let (arr, n_arg): (*mut u32, usize) = match reward % 4 {
                    0 => (core::ptr::null_mut(), if reward & 4 == 0 { len } else { usize::MAX }),
                    1 => (inside(reward as u8).cast(), len.min(2)),
                    _ => (values.as_mut_ptr(), len),
                };
                let code = if q16 {
                    rrs_q16_shape_batch(mem, arr.cast(), n_arg)
                } else {
                    rrs_f32_shape_batch(mem, arr.cast(), n_arg)
                };
                if code != RRS_OK {
                    assert_eq!(values, given, "batch untouched on error");
                }
                let all_finite = q16 || values.iter().all(|&w| f32::from_bits(w).is_finite());
                let ok: &[i32] = &[
                    RRS_OK,
                    RRS_ERR_NON_FINITE,
                    RRS_ERR_RANGE,
                    RRS_ERR_EMPTY,
                    RRS_ERR_OVERLAP,
                    RRS_ERR_NULL,
                    RRS_ERR_SIZE,
                ];
                (code, ok, all_finite)
            }
            5 => {
                let code = if q16 { rrs_q16_alpha(mem, out_q) } else { rrs_f32_alpha(mem, out_f) };
                let a = if q16 { f64::from(q) / 65536.0 } else { f64::from(f) };
                let in_range =
                    (f64::from(RRS_ALPHA_LOWEST)..=f64::from(RRS_ALPHA_HIGHEST)).contains(&a);
                (code, &[RRS_OK, RRS_ERR_NULL, RRS_ERR_OVERLAP], in_range)
            }
            6 => {
                let code = if q16 { rrs_q16_count(mem, out_n) } else { rrs_f32_count(mem, out_n) };
                (code, &[RRS_OK, RRS_ERR_NULL, RRS_ERR_OVERLAP], n != u64::MAX)
            }
            7 => (if q16 { rrs_q16_reset(mem) } else { rrs_f32_reset(mem) }, &[RRS_OK], true),
            8 => {
                // Damage the state between calls.
                bytes(state)[reward as usize % RRS_STATE_SIZE] = (reward >> 8) as u8;
                return;
            }
            _ => {
                let mut c = r.config();
                let p: *mut RrsConfig =
                    if out_pick % 8 == 6 { core::ptr::null_mut() } else { &mut c };
                (rrs_config_default(p), &[RRS_OK, RRS_ERR_NULL], true)
            }
        }
    };
    let state_err = op != 0 && op != 9 && mem_err.is_some_and(|e| e == code);
    let out_bad = matches!(op, 2 | 3 | 5 | 6) && out_err.is_some_and(|e| e == code);
    assert!(
        allowed.contains(&code) || state_errs.contains(&code) || state_err || out_bad,
        "op {op}: code {code}"
    );
    if let (Some(_), true) = (mem_err, matches!(op, 1..=7)) {
        assert_ne!(code, RRS_OK, "op {op}: RRS_OK for a NULL or misaligned state");
    }
    if code == RRS_OK {
        assert!(finite, "op {op}: a non-finite output with RRS_OK");
        if matches!(op, 2 | 3 | 5 | 6) {
            assert!(out_err.is_none(), "op {op}: RRS_OK with a NULL or overlapping output");
        }
    } else {
        assert!(state == &before[..], "op {op}: code {code}, but the state changed");
    }
}
