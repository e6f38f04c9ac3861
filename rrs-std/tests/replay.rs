//! Replay buffer and its reward statistics against recomputation from an independent model.

use std::collections::VecDeque;

use proptest::prelude::*;
use rrs_core::fixed::types::I16F16;
use rrs_core::stats::moments::{ExactMoments, Moments};
use rrs_core::{Statistics, Summary};
use rrs_std::{Batch, ReplayBuffer, ReplayError, ReplayStats};

/// Two-pass f64 statistics of a population: (mean, std, min, max).
fn reference(values: &VecDeque<f64>) -> (f64, f64, f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n;
    let min = values.iter().copied().fold(f64::INFINITY, f64::min);
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (mean, var.sqrt(), min, max)
}

/// Checks an f32 summary against the f64 reference: extremes exact, mean and std within a few
/// f32 ULPs of the population's magnitude.
fn check_f32(s: &Summary<f32>, model: &VecDeque<f64>) -> Result<(), TestCaseError> {
    let (mean, std, min, max) = reference(model);
    prop_assert_eq!(s.count, model.len() as u64);
    prop_assert_eq!(f64::from(s.min), min);
    prop_assert_eq!(f64::from(s.max), max);
    let magnitude = min.abs().max(max.abs());
    let tol_mean = 2.0 * f64::from(f32::EPSILON) * magnitude;
    prop_assert!((f64::from(s.mean) - mean).abs() <= tol_mean, "mean {} vs {}", s.mean, mean);
    // std: f32 rounding of the result plus f64 cancellation relative to the magnitude.
    let tol_std = 2.0 * f64::from(f32::EPSILON) * std + 1e-12 * magnitude;
    prop_assert!((f64::from(s.std) - std).abs() <= tol_std, "std {} vs {}", s.std, std);
    prop_assert!(s.min <= s.mean && s.mean <= s.max);
    Ok(())
}

/// Rewards that make eviction interesting: ties (small integers), large offsets with small
/// spread (cancellation), signs, and plain floats.
fn reward() -> impl Strategy<Value = f32> {
    prop_oneof![
        (-3i32..4).prop_map(|k| k as f32),
        (-1.0f32..1.0).prop_map(|x| 1.0e5 + x),
        -1.0e3f32..1.0e3,
        (-1.0f32..1.0).prop_map(|x| x * 1e-6),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn stats_match_recomputation_past_capacity(
        capacity in 1usize..40,
        rewards in prop::collection::vec(reward(), 1..400),
    ) {
        let mut stats = ReplayStats::<f32>::new(capacity).unwrap();
        let mut model = VecDeque::new();
        for &r in &rewards {
            stats.push(r).unwrap();
            if model.len() == capacity {
                model.pop_front();
            }
            model.push_back(f64::from(r));
            check_f32(&stats.summary().unwrap(), &model)?;
            let oldest_first: Vec<f64> = stats.iter_oldest_first().map(f64::from).collect();
            prop_assert_eq!(&oldest_first, &Vec::from(model.clone()));
        }
    }

    #[test]
    fn fixed_point_stats_are_exact_under_eviction(
        capacity in 1usize..30,
        raw in prop::collection::vec(-(1i32 << 24)..(1i32 << 24), 1..300),
    ) {
        let mut stats = ReplayStats::<I16F16>::new(capacity).unwrap();
        let mut model = VecDeque::new();
        for &b in &raw {
            let r = I16F16::from_bits(b);
            stats.push(r).unwrap();
            if model.len() == capacity {
                model.pop_front();
            }
            model.push_back(r);
            let window: Vec<I16F16> = model.iter().copied().collect();
            let exact = <ExactMoments<I16F16> as Moments<I16F16>>::of_slice(&window);
            let s = stats.summary().unwrap();
            prop_assert_eq!(s.mean, Moments::mean(&exact));
            prop_assert_eq!(s.std, Moments::std(&exact));
            prop_assert_eq!(s.min, *window.iter().min().unwrap());
            prop_assert_eq!(s.max, *window.iter().max().unwrap());
        }
    }
}

#[test]
fn no_drift_over_many_evictions() {
    // 200 rebuild periods of a 1000-reward window over a drifting, offset signal.
    let capacity = 1000;
    let mut stats = ReplayStats::<f64>::new(capacity).unwrap();
    let mut model = VecDeque::new();
    let mut x = 0.123_f64;
    for t in 0..200_000u32 {
        x = (x * 3.987 * (1.0 - x)).clamp(1e-9, 1.0 - 1e-9); // logistic map: chaotic in (0, 1)
        let r = 1e4 + f64::from(t) * 1e-2 + x;
        stats.push(r).unwrap();
        if model.len() == capacity {
            model.pop_front();
        }
        model.push_back(r);
        if t % 997 == 0 || t > 199_000 {
            let (mean, std, min, max) = reference(&model);
            let s = stats.summary().unwrap();
            assert_eq!((s.min, s.max), (min, max));
            assert!(
                (s.mean - mean).abs() <= 1e-11 * mean.abs(),
                "t {t}: mean {} vs {mean}",
                s.mean
            );
            assert!((s.std - std).abs() <= 1e-9 * std, "t {t}: std {} vs {std}", s.std);
        }
    }
}

#[test]
fn non_finite_rewards_change_nothing() {
    let mut stats = ReplayStats::<f32>::new(4).unwrap();
    for r in [1.0, 2.0, 3.0] {
        stats.push(r).unwrap();
    }
    let before = stats.clone();
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        assert_eq!(stats.push(bad), Err(rrs_core::Error::NonFinite));
    }
    assert_eq!(stats, before);
    assert!(ReplayStats::<f32>::new(0).is_err());
    assert!(ReplayStats::<f32>::new(3).unwrap().summary().is_none());
}

#[test]
fn buffer_overwrites_oldest_and_keeps_fields_together() {
    let (capacity, od, ad) = (5, 3, 2);
    let mut buffer = ReplayBuffer::new(capacity, od, ad, 1).unwrap();
    for t in 0..12u32 {
        let v = t as f32;
        buffer.push(&[v, v + 0.1, v + 0.2], &[-v, v], v * 10.0, &[v + 1.0; 3], t % 3 == 0).unwrap();
        assert_eq!(buffer.len(), capacity.min(t as usize + 1));
    }
    // Positions hold transitions 10, 11, 7, 8, 9 (ring of 5 after 12 pushes).
    let mut seen: Vec<u32> = (0..capacity)
        .map(|i| {
            let tr = buffer.get(i);
            let t = tr.obs[0];
            assert_eq!(tr.obs, &[t, t + 0.1, t + 0.2]);
            assert_eq!(tr.action, &[-t, t]);
            assert_eq!(tr.reward, t * 10.0);
            assert_eq!(tr.next_obs, &[t + 1.0; 3]);
            assert_eq!(tr.terminated, (t as u32).is_multiple_of(3));
            t as u32
        })
        .collect();
    seen.sort_unstable();
    assert_eq!(seen, vec![7, 8, 9, 10, 11]);
    let s = buffer.stats().summary().unwrap();
    assert_eq!((s.min, s.max, s.mean), (70.0, 110.0, 90.0));
}

#[test]
fn bad_pushes_store_nothing() {
    let mut buffer = ReplayBuffer::new(3, 2, 1, 0).unwrap();
    buffer.push(&[0.0, 0.0], &[0.0], 1.0, &[0.0, 0.0], false).unwrap();
    let before = buffer.clone();
    let err = buffer.push(&[0.0], &[0.0], 1.0, &[0.0, 0.0], false).unwrap_err();
    assert_eq!(err, ReplayError::Dimension { field: "observation", expected: 2, found: 1 });
    assert!(buffer.push(&[0.0, 0.0], &[0.0], f32::NAN, &[0.0, 0.0], false).is_err());
    assert!(buffer.push(&[0.0, 0.0], &[0.0, 1.0], 1.0, &[0.0, 0.0], false).is_err());
    assert_eq!(buffer, before);
    assert!(matches!(
        ReplayBuffer::new(0, 2, 1, 0),
        Err(ReplayError::InvalidCapacity { capacity: 0 })
    ));
}

#[test]
fn sampling_is_seeded_uniform_and_gathers_rows() {
    let n = 50;
    let fill = |seed| {
        let mut b = ReplayBuffer::new(n, 2, 1, seed).unwrap();
        for t in 0..n {
            let v = t as f32;
            b.push(&[v, -v], &[v * 0.5], v, &[v + 1.0, 0.0], t % 2 == 0).unwrap();
        }
        b
    };
    let (mut a, mut b, mut c) = (fill(9), fill(9), fill(10));
    let mut batch = Batch::new(256, 2, 1);
    let mut other = Batch::new(256, 2, 1);
    let mut counts = vec![0u32; n];
    for _ in 0..200 {
        a.sample(&mut batch).unwrap();
        b.sample(&mut other).unwrap();
        assert_eq!(batch, other, "same seed, same batches");
        for (row, &i) in batch.indices.iter().enumerate() {
            counts[i] += 1;
            let v = i as f32;
            assert_eq!(&batch.obs[row * 2..row * 2 + 2], &[v, -v]);
            assert_eq!(batch.actions[row], v * 0.5);
            assert_eq!(batch.rewards[row], v);
            assert_eq!(&batch.next_obs[row * 2..row * 2 + 2], &[v + 1.0, 0.0]);
            assert_eq!(batch.not_done[row], if i % 2 == 0 { 0.0 } else { 1.0 });
        }
    }
    c.sample(&mut other).unwrap();
    a.sample(&mut batch).unwrap();
    assert_ne!(batch.indices, other.indices, "another seed, other batches");
    // 51_200 draws over 50 slots: expected 1024 each, sd 32; allow 6 sd.
    let (lo, hi) = (counts.iter().min().unwrap(), counts.iter().max().unwrap());
    assert!(*lo > 1024 - 192 && *hi < 1024 + 192, "counts {lo}..{hi}");
    let mut empty = ReplayBuffer::new(4, 2, 1, 0).unwrap();
    assert_eq!(empty.sample(&mut batch), Err(ReplayError::Empty));
    let mut wrong = Batch::new(4, 3, 1);
    assert!(matches!(a.sample(&mut wrong), Err(ReplayError::Dimension { .. })));
}
