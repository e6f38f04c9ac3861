//! The arguments of `shape_batch` and the out-pointers: overlap with the state, lengths past
//! `PTRDIFF_MAX` or the end of the address space, misalignment (issue 17).

use super::*;

/// A float state at offset 0 of `m` that observed a few rewards.
fn observed() -> Mem {
    let mut m = mem();
    // SAFETY: aligned state memory, valid configuration.
    unsafe {
        assert_eq!(rrs_f32_init(ptr(&mut m), RRS_STATE_SIZE, &default_config()), RRS_OK);
        for r in [1.0, -2.0, 3.0] {
            assert_eq!(rrs_f32_observe(ptr(&mut m), r), RRS_OK);
        }
    }
    m
}

/// `shape_batch` on `n` floats at byte offset `at` of `m` (the state is at 0).
fn batch_at(m: &mut Mem, at: usize, n: usize) -> i32 {
    // SAFETY: the array lies within `m` (the caller keeps `at + 4 n <= m.len()`).
    unsafe { rrs_f32_shape_batch(ptr(m), ptr(m).cast::<u8>().add(at).cast(), n) }
}

#[test]
fn a_batch_overlapping_the_state_is_refused() {
    let mut m = observed();
    let before = m.clone();
    for (at, n) in [(0, 1), (16, 4), (RRS_STATE_SIZE - 4, 1), (RRS_STATE_SIZE - 4, 8), (64, 20)] {
        assert_eq!(batch_at(&mut m, at, n), RRS_ERR_OVERLAP, "at {at}, n {n}");
        assert_eq!(m.0, before.0, "nothing written");
    }
    // Right after the state: allowed, and equal to shaping one by one.
    for (i, r) in [0.5f32, -1.0, 2.0].into_iter().enumerate() {
        m.0[RRS_STATE_SIZE + 4 * i..][..4].copy_from_slice(&r.to_ne_bytes());
    }
    assert_eq!(batch_at(&mut m, RRS_STATE_SIZE, 3), RRS_OK);
    for (i, r) in [0.5f32, -1.0, 2.0].into_iter().enumerate() {
        let mut y = 0.0f32;
        // SAFETY: initialized state, valid out-pointer.
        assert_eq!(unsafe { rrs_f32_shape(ptr(&mut m), r, &mut y) }, RRS_OK);
        let got = f32::from_ne_bytes(m.0[RRS_STATE_SIZE + 4 * i..][..4].try_into().unwrap());
        assert_eq!(got.to_bits(), y.to_bits());
    }
}

#[test]
fn a_batch_ending_right_before_the_state_is_allowed() {
    #[repr(C, align(16))]
    struct Pair([f32; 4], Mem);
    let mut p = Pair([1.0; 4], observed());
    let state: *mut c_void = ptr(&mut p.1);
    // SAFETY: initialized state; 4 floats right before it.
    assert_eq!(unsafe { rrs_f32_shape_batch(state, p.0.as_mut_ptr(), 4) }, RRS_OK);
}

#[test]
fn lengths_past_ptrdiff_max_or_the_address_space_are_refused() {
    let mut m = observed();
    let mut x = [1.0f32; 2];
    let too_long = (isize::MAX as usize) / size_of::<f32>() + 1;
    let near_end = core::ptr::without_provenance_mut::<f32>(usize::MAX - 7);
    // SAFETY: every call is refused before the array is touched.
    unsafe {
        assert_eq!(rrs_f32_shape_batch(ptr(&mut m), x.as_mut_ptr(), usize::MAX), RRS_ERR_SIZE);
        assert_eq!(rrs_f32_shape_batch(ptr(&mut m), x.as_mut_ptr(), too_long), RRS_ERR_SIZE);
        assert_eq!(
            rrs_f32_shape_batch(ptr(&mut m), near_end.cast::<u8>().sub(3).cast(), 4),
            RRS_ERR_SIZE
        );
        let mut q = [65536i32; 2];
        assert_eq!(rrs_q16_init(ptr(&mut m), RRS_STATE_SIZE, &default_config()), RRS_OK);
        assert_eq!(rrs_q16_observe(ptr(&mut m), 1), RRS_OK);
        assert_eq!(rrs_q16_shape_batch(ptr(&mut m), q.as_mut_ptr(), usize::MAX), RRS_ERR_SIZE);
        assert_eq!(rrs_q16_shape_batch(ptr(&mut m), q.as_mut_ptr(), too_long), RRS_ERR_SIZE);
    }
    assert_eq!(x, [1.0; 2]);
}

#[test]
fn a_misaligned_batch_is_refused() {
    let mut m = observed();
    // SAFETY: refused before the array is touched.
    assert_eq!(batch_at(&mut m, RRS_STATE_SIZE + 2, 2), RRS_ERR_ALIGN);
}

#[test]
fn outputs_inside_the_state_are_refused() {
    let mut m = observed();
    let before = m.clone();
    for at in [0, 4, 60, RRS_STATE_SIZE - 4] {
        let out: *mut f32 = ptr(&mut m).cast::<u8>().wrapping_add(at).cast();
        // SAFETY: every call is refused before anything is written.
        unsafe {
            assert_eq!(rrs_f32_shape(ptr(&mut m), 1.0, out), RRS_ERR_OVERLAP);
            assert_eq!(rrs_f32_step(ptr(&mut m), 1.0, out), RRS_ERR_OVERLAP);
            assert_eq!(rrs_f32_alpha(ptr(&mut m), out), RRS_ERR_OVERLAP);
            assert_eq!(rrs_f32_count(ptr(&mut m), out.cast()), RRS_ERR_OVERLAP);
        }
        assert_eq!(m.0, before.0, "at {at}: nothing written");
    }
    let mut y = 0.0f32;
    // SAFETY: a valid out-pointer outside the state.
    assert_eq!(unsafe { rrs_f32_shape(ptr(&mut m), 1.0, &mut y) }, RRS_OK);
}
