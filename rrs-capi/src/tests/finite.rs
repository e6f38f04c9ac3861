//! Finite inputs never give a non-finite result with `RRS_OK`, and both formats accept and
//! refuse the same configurations (issue 17).

use super::*;

fn f32_fixed(alpha: f32) -> RrsConfig {
    RrsConfig { alpha_mode: RRS_ALPHA_FIXED, alpha, ..default_config() }
}

/// A state that observed `rewards`, or the first error code.
fn f32_state(c: &RrsConfig, rewards: &[f32]) -> Result<Mem, i32> {
    let mut m = mem();
    // SAFETY: `m` is aligned state memory; `c` valid.
    unsafe {
        assert_eq!(rrs_f32_init(ptr(&mut m), RRS_STATE_SIZE, c), RRS_OK);
        for &r in rewards {
            match rrs_f32_observe(ptr(&mut m), r) {
                RRS_OK => {}
                e => return Err(e),
            }
        }
    }
    Ok(m)
}

fn f32_shape(m: &mut Mem, r: f32) -> Result<f32, i32> {
    let mut y = f32::NAN;
    // SAFETY: initialized state, valid out-pointer.
    match unsafe { rrs_f32_shape(ptr(m), r, &mut y) } {
        RRS_OK => Ok(y),
        e => Err(e),
    }
}

#[test]
fn statistics_that_would_overflow_refuse_the_reward() {
    let c = default_config();
    // The stream: 2e38 alone has finite statistics; -2e38 after it would make the sum
    // of squared deviations overflow (rrs-core then reports std 0, or NaN), and so would 1.
    let mut m = f32_state(&c, &[2e38]).unwrap();
    let before = m.0;
    let mut y = 0.0;
    // SAFETY: initialized state, valid out-pointer.
    unsafe {
        assert_eq!(rrs_f32_observe(ptr(&mut m), -2e38), RRS_ERR_RANGE);
        assert_eq!(rrs_f32_step(ptr(&mut m), -2e38, &mut y), RRS_ERR_RANGE);
        assert_eq!(rrs_f32_observe(ptr(&mut m), 1.0), RRS_ERR_RANGE);
    }
    assert_eq!(m.0, before, "nothing changed");
    assert!(f32_shape(&mut m, 1.0).unwrap().is_finite());
    // A huge reward in an ordinary stream is refused and leaves the statistics as they were.
    // Reference: rrs-core's shaper that saw only the accepted rewards.
    let mut m = f32_state(&c, &[1.0, 2.0, 3.0]).unwrap();
    assert_eq!(f32_state(&c, &[1.0, 2.0, 3.0, 2e38]).err(), Some(RRS_ERR_RANGE));
    // SAFETY: initialized state.
    assert_eq!(unsafe { rrs_f32_observe(ptr(&mut m), -1e38) }, RRS_ERR_RANGE);
    let mut want =
        Shaper::<f32>::new(Config::new().with_adaptive_alpha(c.window, 0.5, 1.0)).unwrap();
    for r in [1.0, 2.0, 3.0, 4.0] {
        want.observe(r).unwrap();
    }
    // SAFETY: as above.
    assert_eq!(unsafe { rrs_f32_observe(ptr(&mut m), 4.0) }, RRS_OK);
    for r in [1.0, 0.0, -5.0, 1e30, 2e38] {
        let y = f32_shape(&mut m, r).unwrap();
        assert_eq!(y.to_bits(), want.shape(r).unwrap().to_bits(), "r = {r}");
    }
}

#[test]
fn shaped_values_that_would_overflow_are_errors() {
    // Statistics of -3e38 alone: mean -3e38, scale 3e38; 3e38 normalizes to (6e38) / 3e38.
    let mut m = f32_state(&default_config(), &[-3e38]).unwrap();
    assert_eq!(f32_shape(&mut m, 3e38), Err(RRS_ERR_RANGE));
    assert!(f32_shape(&mut m, 0.0).unwrap().is_finite());
    let mut batch = [1.0f32, 3e38, 2.0];
    // SAFETY: initialized state, 3 writable floats outside it.
    assert_eq!(unsafe { rrs_f32_shape_batch(ptr(&mut m), batch.as_mut_ptr(), 3) }, RRS_ERR_RANGE);
    assert_eq!(batch, [1.0, 3e38, 2.0], "untouched on error");
    let mut y = 0.0;
    let before = m.0;
    // SAFETY: as above.
    assert_eq!(unsafe { rrs_f32_step(ptr(&mut m), 3e38, &mut y) }, RRS_ERR_RANGE);
    assert_eq!(m.0, before, "a refused step observes nothing");
}

/// Values that no alpha or eps field accepts, in either format.
const REFUSED: [f32; 9] =
    [f32::INFINITY, f32::NEG_INFINITY, f32::NAN, -1.0, 1e-40, 5e-4, 2048.0, 1e30, f32::MAX];

fn init_both(c: &RrsConfig) -> (i32, i32) {
    let mut m = mem();
    // SAFETY: aligned state memory, valid configuration.
    unsafe {
        (rrs_f32_init(ptr(&mut m), RRS_STATE_SIZE, c), rrs_q16_init(ptr(&mut m), RRS_STATE_SIZE, c))
    }
}

#[test]
fn both_formats_refuse_the_same_alpha_values() {
    let c = default_config();
    for v in REFUSED.into_iter().chain([0.0]) {
        for bad in [
            RrsConfig { alpha_mode: RRS_ALPHA_FIXED, alpha: v, ..c },
            RrsConfig { alpha_min: v, ..c },
            RrsConfig { alpha_max: v, alpha_min: 0.5f32.min(v.abs()), ..c },
        ] {
            assert_eq!(init_both(&bad), (RRS_ERR_CONFIG, RRS_ERR_CONFIG), "{bad:?}");
        }
    }
    for v in [RRS_ALPHA_LOWEST, 0.01, 1.0, 3.5, RRS_ALPHA_HIGHEST] {
        let fixed = RrsConfig { alpha_mode: RRS_ALPHA_FIXED, alpha: v, ..c };
        let adaptive = RrsConfig { alpha_min: RRS_ALPHA_LOWEST, alpha_max: v, ..c };
        assert_eq!(init_both(&fixed), (RRS_OK, RRS_OK), "{fixed:?}");
        assert_eq!(init_both(&adaptive), (RRS_OK, RRS_OK), "{adaptive:?}");
    }
}

#[test]
fn both_formats_refuse_the_same_eps_values() {
    let c = default_config();
    for eps in [f32::INFINITY, f32::NEG_INFINITY, f32::NAN, -1.0, -1e-30, 16384.5, 1e30, f32::MAX] {
        assert_eq!(init_both(&RrsConfig { eps, ..c }), (RRS_ERR_CONFIG, RRS_ERR_CONFIG), "{eps}");
    }
    for eps in [0.0, 1.0 / 65536.0, 0.25, RRS_EPS_HIGHEST] {
        assert_eq!(init_both(&RrsConfig { eps, ..c }), (RRS_OK, RRS_OK), "{eps}");
    }
    // Below half an LSB Q16.16 has no such value (the one difference, by representability).
    assert_eq!(init_both(&RrsConfig { eps: 1e-6, ..c }), (RRS_OK, RRS_ERR_CONFIG));
}

#[test]
fn q16_refuses_infinite_alpha_and_eps() {
    let c = default_config();
    let mut m = mem();
    for bad in [
        RrsConfig { alpha_mode: RRS_ALPHA_FIXED, alpha: f32::INFINITY, ..c },
        RrsConfig { alpha_max: f32::INFINITY, ..c },
        RrsConfig { eps: f32::INFINITY, ..c },
    ] {
        // SAFETY: aligned state memory, valid configuration.
        let code = unsafe { rrs_q16_init(ptr(&mut m), RRS_STATE_SIZE, &bad) };
        assert_eq!(code, RRS_ERR_CONFIG, "{bad:?}");
    }
}

#[test]
fn a_tiny_fixed_alpha_is_refused() {
    assert_eq!(init_both(&f32_fixed(1e-40)), (RRS_ERR_CONFIG, RRS_ERR_CONFIG));
}

#[test]
fn q16_results_of_extreme_rewards_are_in_range() {
    // Q16.16 saturates: every raw value is a result; the reference is rrs-core's shaper.
    let mut m = mem();
    let c = default_config();
    let mut want = Shaper::<I16F16>::new(Config::new().with_adaptive_alpha(
        c.window,
        I16F16::from_num(0.5),
        I16F16::ONE,
    ))
    .unwrap();
    // SAFETY: aligned state memory, valid configuration and out-pointers.
    unsafe {
        assert_eq!(rrs_q16_init(ptr(&mut m), RRS_STATE_SIZE, &c), RRS_OK);
        for r in [i32::MAX, i32::MIN, 0, i32::MAX, -1] {
            let mut y = 0;
            assert_eq!(rrs_q16_step(ptr(&mut m), r, &mut y), RRS_OK);
            assert_eq!(y, want.step(I16F16::from_bits(r)).unwrap().to_bits());
            assert!(y > 0);
        }
    }
}
