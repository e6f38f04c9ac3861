//! Rust-side tests of the C API: layout, error codes, and agreement with rrs-core (here);
//! damaged state memory, batch arguments, non-finite results and arbitrary inputs (submodules).

mod batch;
mod finite;
mod fuzz;
mod state;

use core::ffi::c_void;
use core::mem::size_of;

use rrs_core::fixed::types::I16F16;
use rrs_core::{Config, Shaper};

use super::*;
use crate::state::Slot;

/// State memory as C would declare it (and room after it, for the overlap tests).
#[repr(C, align(16))]
#[derive(Clone)]
pub(crate) struct Mem(pub [u8; 2 * RRS_STATE_SIZE]);

pub(crate) fn mem() -> Mem {
    Mem([0; 2 * RRS_STATE_SIZE])
}

pub(crate) fn ptr(m: &mut Mem) -> *mut c_void {
    m.0.as_mut_ptr().cast()
}

pub(crate) fn default_config() -> RrsConfig {
    let mut c = RrsConfig {
        scale: 9,
        alpha_mode: 9,
        window: 0,
        activation: 9,
        alpha: 0.0,
        alpha_min: 0.0,
        alpha_max: 0.0,
        eps: 0.0,
    };
    // SAFETY: `c` is a valid, writable RrsConfig.
    assert_eq!(unsafe { rrs_config_default(&mut c) }, RRS_OK);
    c
}

#[test]
fn sizes_fit() {
    println!(
        "Slot<f32> {} bytes, Slot<I16F16> {} bytes",
        size_of::<Slot<f32>>(),
        size_of::<Slot<I16F16>>()
    );
    assert!(
        size_of::<Slot<f32>>() <= RRS_STATE_SIZE && size_of::<Slot<I16F16>>() <= RRS_STATE_SIZE
    );
}

#[test]
fn f32_matches_rrs_core() {
    let mut m = mem();
    let mut c = default_config();
    c.window = 7;
    // SAFETY: `m` is RRS_STATE_SIZE bytes aligned to 16; `c` is valid.
    assert_eq!(unsafe { rrs_f32_init(ptr(&mut m), RRS_STATE_SIZE, &c) }, RRS_OK);
    let mut want = Shaper::<f32>::new(Config::new().with_adaptive_alpha(7, 0.5, 1.0)).unwrap();
    for i in 0..200 {
        let r = ((i * 37 % 101) as f32 - 30.0) / 17.0;
        let mut y = 0.0f32;
        // SAFETY: initialized state, valid out-pointer.
        assert_eq!(unsafe { rrs_f32_step(ptr(&mut m), r, &mut y) }, RRS_OK);
        assert_eq!(y.to_bits(), want.step(r).unwrap().to_bits());
        let mut a = 0.0f32;
        // SAFETY: as above.
        assert_eq!(unsafe { rrs_f32_alpha(ptr(&mut m), &mut a) }, RRS_OK);
        assert_eq!(a, want.alpha());
    }
    let mut batch = [0.0f32, 1.0, -2.0, 3.5];
    let mut want_batch = batch;
    // SAFETY: initialized state, 4 writable floats.
    let code = unsafe { rrs_f32_shape_batch(ptr(&mut m), batch.as_mut_ptr(), batch.len()) };
    assert_eq!(code, RRS_OK);
    want.shape_batch(&mut want_batch).unwrap();
    assert_eq!(batch, want_batch);
    let mut n = 0u64;
    // SAFETY: as above.
    assert_eq!(unsafe { rrs_f32_count(ptr(&mut m), &mut n) }, RRS_OK);
    assert_eq!(n, 200);
}

#[test]
fn q16_matches_rrs_core() {
    let mut m = mem();
    let mut c = default_config();
    c.alpha_mode = RRS_ALPHA_FIXED;
    c.alpha = 0.5;
    // SAFETY: `m` is RRS_STATE_SIZE bytes aligned to 16; `c` is valid.
    assert_eq!(unsafe { rrs_q16_init(ptr(&mut m), RRS_STATE_SIZE, &c) }, RRS_OK);
    let mut want =
        Shaper::<I16F16>::new(Config::new().with_fixed_alpha(I16F16::from_num(0.5))).unwrap();
    for i in 0..200i32 {
        let r = (i * 7919 % 200_000) - 50_000;
        let mut y = 0i32;
        // SAFETY: initialized state, valid out-pointer.
        assert_eq!(unsafe { rrs_q16_step(ptr(&mut m), r, &mut y) }, RRS_OK);
        assert_eq!(y, want.step(I16F16::from_bits(r)).unwrap().to_bits());
    }
}

#[test]
fn error_codes() {
    let mut m = mem();
    let c = default_config();
    let mut y = 0.0f32;
    // SAFETY: every pointer is NULL, or valid for what the function does with it.
    unsafe {
        assert_eq!(rrs_f32_init(core::ptr::null_mut(), RRS_STATE_SIZE, &c), RRS_ERR_NULL);
        assert_eq!(rrs_f32_init(ptr(&mut m), RRS_STATE_SIZE, core::ptr::null()), RRS_ERR_NULL);
        assert_eq!(rrs_f32_init(ptr(&mut m), RRS_STATE_SIZE - 1, &c), RRS_ERR_SIZE);
        assert_eq!(
            rrs_f32_init(ptr(&mut m).cast::<u8>().add(4).cast(), RRS_STATE_SIZE, &c),
            RRS_ERR_ALIGN
        );
        // Zero-filled memory is not a shaper.
        assert_eq!(rrs_f32_observe(ptr(&mut m), 1.0), RRS_ERR_UNINIT);
        for bad in [
            RrsConfig { scale: 3, ..c },
            RrsConfig { activation: 3, ..c },
            RrsConfig { alpha_mode: 2, ..c },
            RrsConfig { window: 0, ..c },
            RrsConfig { alpha_min: 2.0, ..c },
            RrsConfig { alpha_min: -1.0, ..c },
            RrsConfig { eps: -1.0, ..c },
            RrsConfig { alpha_mode: RRS_ALPHA_FIXED, alpha: f32::NAN, ..c },
        ] {
            assert_eq!(rrs_f32_init(ptr(&mut m), RRS_STATE_SIZE, &bad), RRS_ERR_CONFIG, "{bad:?}");
        }
        // The exact activation needs float.
        assert_eq!(
            rrs_q16_init(
                ptr(&mut m),
                RRS_STATE_SIZE,
                &RrsConfig { activation: RRS_ACTIVATION_EXACT, ..c }
            ),
            RRS_ERR_CONFIG
        );
        assert_eq!(rrs_f32_init(ptr(&mut m), RRS_STATE_SIZE, &c), RRS_OK);
        // A float state is not a Q16.16 one.
        assert_eq!(rrs_q16_observe(ptr(&mut m), 1), RRS_ERR_UNINIT);
        assert_eq!(rrs_f32_shape(ptr(&mut m), 1.0, &mut y), RRS_ERR_EMPTY);
        assert_eq!(rrs_f32_observe(ptr(&mut m), f32::NAN), RRS_ERR_NON_FINITE);
        assert_eq!(rrs_f32_step(ptr(&mut m), f32::INFINITY, &mut y), RRS_ERR_NON_FINITE);
        assert_eq!(rrs_f32_step(ptr(&mut m), 1.0, core::ptr::null_mut()), RRS_ERR_NULL);
        let mut n = 7u64;
        assert_eq!(rrs_f32_count(ptr(&mut m), &mut n), RRS_OK);
        assert_eq!(n, 0, "nothing was observed");
        assert_eq!(rrs_f32_observe(ptr(&mut m), 2.0), RRS_OK);
        assert_eq!(rrs_f32_shape(ptr(&mut m), 1.0, &mut y), RRS_OK);
        let mut batch = [1.0, f32::NAN];
        assert_eq!(rrs_f32_shape_batch(ptr(&mut m), batch.as_mut_ptr(), 2), RRS_ERR_NON_FINITE);
        assert_eq!(batch[0], 1.0, "untouched on error");
        assert_eq!(rrs_f32_shape_batch(ptr(&mut m), core::ptr::null_mut(), 0), RRS_OK);
        assert_eq!(rrs_f32_shape_batch(ptr(&mut m), core::ptr::null_mut(), 1), RRS_ERR_NULL);
        assert_eq!(rrs_f32_reset(ptr(&mut m)), RRS_OK);
        assert_eq!(rrs_f32_shape(ptr(&mut m), 1.0, &mut y), RRS_ERR_EMPTY);
    }
}
