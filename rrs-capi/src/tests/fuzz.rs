//! Arbitrary state memory, configurations and arguments through every C entry point (the
//! in-suite counterpart of `fuzz/`, issue 17). Each call must return one of its documented codes;
//! an error must leave the state memory as it was; a success must give finite outputs and an
//! alpha in range; and a valid state must shape exactly as rrs-core's `Shaper` does.

use proptest::prelude::*;

use super::*;
use crate::format::Format;

/// One call.
#[derive(Clone, Debug)]
enum Op {
    Init(RrsConfig),
    Observe(u32),
    Shape(u32),
    Step(u32),
    /// Rewards, and where the array lies: 0 outside the state, 1 inside it.
    Batch(Vec<u32>, u8),
    Alpha,
    Count,
    Reset,
}

/// Valid configurations (for both formats).
fn valid_config() -> impl Strategy<Value = RrsConfig> {
    let alpha = prop_oneof![
        prop::sample::select(vec![RRS_ALPHA_LOWEST, 0.5, 1.0, RRS_ALPHA_HIGHEST]),
        RRS_ALPHA_LOWEST..RRS_ALPHA_HIGHEST,
    ];
    let eps = prop_oneof![Just(0.0f32), 1e-4f32..RRS_EPS_HIGHEST];
    (0u32..3, 0u32..2, 1u32..50, prop::sample::select(vec![0, 2]), alpha.clone(), alpha, eps)
        .prop_map(|(scale, alpha_mode, window, activation, a, b, eps)| RrsConfig {
            scale,
            alpha_mode,
            window,
            activation,
            alpha: a,
            alpha_min: a.min(b),
            alpha_max: a.max(b),
            eps,
        })
}

/// Valid configurations, and any bits.
fn config() -> impl Strategy<Value = RrsConfig> {
    prop_oneof![3 => valid_config(), 1 => any_config()]
}

/// Configurations with any codes and values.
fn any_config() -> impl Strategy<Value = RrsConfig> {
    let code = prop_oneof![0u32..4, any::<u32>()];
    let value = prop_oneof![
        prop::sample::select(vec![0.0f32, 0.5, 1.0, 2.0, 1e-3, 1024.0, 1e-6, 20000.0]),
        any::<u32>().prop_map(f32::from_bits),
    ];
    (
        code.clone(),
        0u32..3,
        prop_oneof![1u32..200, any::<u32>()],
        code,
        value.clone(),
        value.clone(),
        value.clone(),
        value,
    )
        .prop_map(
            |(scale, alpha_mode, window, activation, alpha, alpha_min, alpha_max, eps)| RrsConfig {
                scale,
                alpha_mode,
                window,
                activation,
                alpha,
                alpha_min,
                alpha_max,
                eps,
            },
        )
}

/// Rewards: ordinary ones, huge ones, and any bits (NaN, infinities, subnormals).
fn reward() -> impl Strategy<Value = u32> {
    prop_oneof![
        (-100.0f32..100.0).prop_map(f32::to_bits),
        prop::sample::select(vec![3e38f32, -3e38, 2e38, -2e38, 1e30, 0.0]).prop_map(f32::to_bits),
        any::<u32>(),
    ]
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        1 => config().prop_map(Op::Init),
        4 => reward().prop_map(Op::Observe),
        2 => reward().prop_map(Op::Shape),
        4 => reward().prop_map(Op::Step),
        1 => (prop::collection::vec(reward(), 0..40), 0u8..2).prop_map(|(v, at)| Op::Batch(v, at)),
        1 => Just(Op::Alpha),
        1 => Just(Op::Count),
        1 => Just(Op::Reset),
    ]
}

/// The state memory to start from: any bytes, or a valid state with part of it overwritten.
fn start() -> impl Strategy<Value = (Option<RrsConfig>, Vec<(usize, u8)>, [u8; 16])> {
    (
        prop::option::of(config()),
        prop_oneof![
            // Anywhere, or only in the running state (after header and configuration).
            1 => prop::collection::vec((0..RRS_STATE_SIZE, any::<u8>()), 0..6),
            3 => prop::collection::vec((48..RRS_STATE_SIZE, any::<u8>()), 0..6),
        ],
        any::<[u8; 16]>(),
    )
}

/// Runs `ops` on format `T` (`q16`: Q16.16 with the reward's bits as raw value).
fn run<T: Format>(start: &(Option<RrsConfig>, Vec<(usize, u8)>, [u8; 16]), ops: &[Op]) {
    let q16 = T::MAGIC != f32::MAGIC;
    let mut m = mem();
    for (i, b) in m.0.iter_mut().enumerate() {
        *b = start.2[i % 16].wrapping_add(i as u8);
    }
    let p = ptr(&mut m);
    if let Some(c) = &start.0 {
        // SAFETY: aligned state memory of 2 RRS_STATE_SIZE bytes.
        let _ = unsafe {
            if q16 {
                rrs_q16_init(p, RRS_STATE_SIZE, c)
            } else {
                rrs_f32_init(p, RRS_STATE_SIZE, c)
            }
        };
    }
    for &(i, b) in &start.1 {
        m.0[i] = b;
    }
    let state_errors = [RRS_ERR_UNINIT, RRS_ERR_CORRUPT];
    for op in ops {
        let before = m.0;
        let p = ptr(&mut m);
        let (mut f, mut q, mut n) = (f32::NAN, 0i32, 0u64);
        // SAFETY: `p` is aligned, readable and writable for RRS_STATE_SIZE bytes (any contents);
        // out-pointers are valid; batch arrays are valid for their length (inside `m` or not).
        let (code, allowed, finite): (i32, &[i32], bool) = unsafe {
            match op {
                Op::Init(c) => {
                    let code = if q16 {
                        rrs_q16_init(p, RRS_STATE_SIZE, c)
                    } else {
                        rrs_f32_init(p, RRS_STATE_SIZE, c)
                    };
                    (code, &[RRS_OK, RRS_ERR_CONFIG], true)
                }
                Op::Observe(r) => {
                    let code = if q16 {
                        rrs_q16_observe(p, *r as i32)
                    } else {
                        rrs_f32_observe(p, f32::from_bits(*r))
                    };
                    (code, &[RRS_OK, RRS_ERR_NON_FINITE, RRS_ERR_RANGE], true)
                }
                Op::Shape(r) | Op::Step(r) => {
                    let step = matches!(op, Op::Step(_));
                    let code = match (q16, step) {
                        (true, false) => rrs_q16_shape(p, *r as i32, &mut q),
                        (true, true) => rrs_q16_step(p, *r as i32, &mut q),
                        (false, false) => rrs_f32_shape(p, f32::from_bits(*r), &mut f),
                        (false, true) => rrs_f32_step(p, f32::from_bits(*r), &mut f),
                    };
                    (
                        code,
                        &[RRS_OK, RRS_ERR_NON_FINITE, RRS_ERR_RANGE, RRS_ERR_EMPTY],
                        q16 || f.is_finite(),
                    )
                }
                Op::Batch(v, at) => {
                    let mut outside = v.clone();
                    let (arr, len) = if *at == 0 || v.len() > RRS_STATE_SIZE / 4 {
                        (outside.as_mut_ptr(), v.len())
                    } else {
                        (
                            p.cast::<u32>()
                                .add(RRS_STATE_SIZE / 4 - v.len().min(RRS_STATE_SIZE / 4)),
                            v.len(),
                        )
                    };
                    let code = if q16 {
                        rrs_q16_shape_batch(p, arr.cast(), len)
                    } else {
                        rrs_f32_shape_batch(p, arr.cast(), len)
                    };
                    let all_finite = q16 || outside.iter().all(|&w| f32::from_bits(w).is_finite());
                    if code != RRS_OK {
                        assert_eq!(&outside, v, "untouched on error");
                    }
                    (
                        code,
                        &[
                            RRS_OK,
                            RRS_ERR_NON_FINITE,
                            RRS_ERR_RANGE,
                            RRS_ERR_EMPTY,
                            RRS_ERR_OVERLAP,
                        ],
                        all_finite,
                    )
                }
                Op::Alpha => {
                    let code =
                        if q16 { rrs_q16_alpha(p, &mut q) } else { rrs_f32_alpha(p, &mut f) };
                    let a = if q16 { f64::from(q) / 65536.0 } else { f64::from(f) };
                    let in_range =
                        (f64::from(RRS_ALPHA_LOWEST)..=f64::from(RRS_ALPHA_HIGHEST)).contains(&a);
                    (code, &[RRS_OK], in_range)
                }
                Op::Count => (
                    if q16 { rrs_q16_count(p, &mut n) } else { rrs_f32_count(p, &mut n) },
                    &[RRS_OK],
                    true,
                ),
                Op::Reset => {
                    (if q16 { rrs_q16_reset(p) } else { rrs_f32_reset(p) }, &[RRS_OK], true)
                }
            }
        };
        assert!(allowed.contains(&code) || state_errors.contains(&code), "{op:?}: code {code}");
        if code == RRS_OK {
            assert!(finite, "{op:?}: a non-finite output with RRS_OK");
        } else {
            assert!(m.0 == before, "{op:?}: code {code}, but the state changed");
        }
    }
}

/// 1500 cases, or `PROPTEST_CASES` for a long run.
fn cases() -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(1500)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_state_and_calls_f32(s in start(), ops in prop::collection::vec(op(), 1..24)) {
        run::<f32>(&s, &ops);
    }

    #[test]
    fn arbitrary_state_and_calls_q16(s in start(), ops in prop::collection::vec(op(), 1..24)) {
        run::<I16F16>(&s, &ops);
    }
}

/// rrs-core's shaper for a C configuration, built here from the fields (the reference).
fn reference(c: &RrsConfig) -> Shaper<f32> {
    let scale =
        [rrs_core::Scale::Max, rrs_core::Scale::MaxAbs, rrs_core::Scale::Std][c.scale as usize];
    let activation = if c.activation == RRS_ACTIVATION_RATIONAL {
        rrs_core::Activation::Rational
    } else {
        rrs_core::Activation::Exact
    };
    let config = Config::<f32>::new()
        .with_scale(scale)
        .with_eps(if c.eps == 0.0 { 1e-8 } else { c.eps })
        .with_activation(activation);
    let config = if c.alpha_mode == RRS_ALPHA_FIXED {
        config.with_fixed_alpha(c.alpha)
    } else {
        config.with_adaptive_alpha(c.window, c.alpha_min, c.alpha_max)
    };
    Shaper::new(config).unwrap()
}

/// Ordinary rewards (no overflow possible), NaN and infinities.
fn ordinary() -> impl Strategy<Value = f32> {
    prop_oneof![8 => -1e3f32..1e3, 1 => prop::sample::select(vec![f32::NAN, f32::INFINITY, -f32::INFINITY])]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 500, ..ProptestConfig::default() })]

    /// A valid state gives rrs-core's `Shaper` results, bit for bit.
    #[test]
    fn valid_states_shape_as_rrs_core(c in valid_config(), rewards in prop::collection::vec(ordinary(), 1..60)) {
        let mut want = reference(&c);
        let mut m = mem();
        let p = ptr(&mut m);
        // SAFETY: aligned state memory; valid out-pointers and arrays outside it.
        unsafe {
            prop_assert_eq!(rrs_f32_init(p, RRS_STATE_SIZE, &c), RRS_OK);
            for (t, &r) in rewards.iter().enumerate() {
                let mut y = 0.0f32;
                let code = rrs_f32_step(p, r, &mut y);
                match want.step(r) {
                    Ok(w) => prop_assert!(code == RRS_OK && y.to_bits() == w.to_bits(), "step {}: {} {} vs {}", t, code, y, w),
                    Err(_) => prop_assert_eq!(code, RRS_ERR_NON_FINITE),
                }
                let (mut a, mut n) = (0.0f32, 0u64);
                prop_assert_eq!((rrs_f32_alpha(p, &mut a), rrs_f32_count(p, &mut n)), (RRS_OK, RRS_OK));
                prop_assert_eq!((a.to_bits(), n), (want.alpha().to_bits(), rrs_core::Statistics::count(want.stats())));
            }
            let mut batch: Vec<f32> = rewards.iter().map(|r| if r.is_finite() { r * 1.5 } else { 0.0 }).collect();
            let mut want_batch = batch.clone();
            let code = rrs_f32_shape_batch(p, batch.as_mut_ptr(), batch.len());
            match want.shape_batch(&mut want_batch) {
                Ok(()) => prop_assert!(code == RRS_OK && batch == want_batch),
                Err(_) => prop_assert_eq!(code, RRS_ERR_EMPTY),
            }
        }
    }
}
