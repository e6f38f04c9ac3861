//! Statistics against the f64 reference for every type: running, windowed and merged.

mod common;

use common::{edge_values, quantize, reference, tolerance};
use proptest::prelude::*;
use rrs_core::fixed::types::{I16F16, I32F32};
use rrs_core::stats::moments::Moments;
use rrs_core::{Error, Real, RunningStats, Statistics, Summary, WindowStats};

/// Asserts a summary against the two-pass f64 statistics of the same (quantized) values.
///
/// Fixed point is held to LSBs. Float error is bounded by the magnitude of every value that has
/// passed through the accumulator since it was last rebuilt (`history`): a float window's
/// reverse updates carry rounding from evicted values, which the periodic rebuild bounds to the
/// last `2N` values. Variance error is absolute, in units of that magnitude squared.
fn check_summary<T: Real>(
    s: &Summary<T>,
    xs: &[f64],
    history: &[f64],
) -> Result<(), TestCaseError> {
    let tol = tolerance::of::<T>();
    let (mean, std, min, max) = reference::stats(xs);
    prop_assert_eq!(s.count, xs.len() as u64);
    // Extremes are exact.
    prop_assert_eq!(s.min.to_f64(), min);
    prop_assert_eq!(s.max.to_f64(), max);
    let (mean_err, std_err) = ((s.mean.to_f64() - mean).abs(), (s.std.to_f64() - std).abs());
    if tol.fixed {
        // In LSB, plus the reference's own rounding on large magnitudes.
        let slack = 1e-15 * (max.abs().max(min.abs()) + 1.0) * xs.len() as f64;
        prop_assert!(
            mean_err <= tol.mean * tol.unit + slack,
            "{}: mean {:?} vs {mean} ({} LSB)",
            T::NAME,
            s.mean,
            mean_err / tol.unit
        );
        prop_assert!(
            std_err <= tol.std * tol.unit + slack,
            "{}: std {:?} vs {std} ({} LSB)",
            T::NAME,
            s.std,
            std_err / tol.unit
        );
        // The std rounds down.
        prop_assert!(s.std.to_f64() <= std + slack);
    } else {
        let magnitude = history.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let growth = (history.len() as f64).sqrt().max(1.0);
        prop_assert!(
            mean_err <= tol.mean * tol.unit * magnitude * growth,
            "{}: mean {:?} vs {mean}",
            T::NAME,
            s.mean
        );
        // Squares below the smallest normal float underflow: the variance's absolute floor.
        let var_err = tol.std * tol.unit * magnitude * magnitude * growth + T::TINY.to_f64();
        let bound =
            var_err.sqrt().min(var_err / (2.0 * std).max(1e-300)) + tol.std * tol.unit * std;
        prop_assert!(std_err <= bound, "{}: std {:?} vs {std}, bound {bound}", T::NAME, s.std);
    }
    prop_assert!(s.min <= s.mean && s.mean <= s.max, "{}: min <= mean <= max broken", T::NAME);
    Ok(())
}

fn running_matches<T: Real>(raw: &[f64]) -> Result<(), TestCaseError> {
    let xs: Vec<f64> = raw.iter().map(|&x| quantize::<T>(x)).collect();
    let mut stats = RunningStats::<T>::new();
    for (i, &x) in xs.iter().enumerate() {
        stats.push(T::from_f64(x)).unwrap();
        check_summary(&stats.summary().unwrap(), &xs[..=i], &xs[..=i])?;
    }
    Ok(())
}

fn window_matches<T: Real, const N: usize>(raw: &[f64]) -> Result<(), TestCaseError> {
    let xs: Vec<f64> = raw.iter().map(|&x| quantize::<T>(x)).collect();
    let mut window = WindowStats::<T, N>::new();
    for (i, &x) in xs.iter().enumerate() {
        window.push(T::from_f64(x)).unwrap();
        let contents = &xs[(i + 1).saturating_sub(N)..=i];
        check_summary(
            &window.summary().unwrap(),
            contents,
            &xs[(i + 1).saturating_sub(2 * N)..=i],
        )?;
        // The window holds exactly the last N values.
        let mut held: Vec<f64> = window.values().iter().map(|v| v.to_f64()).collect();
        let mut want = contents.to_vec();
        held.sort_by(f64::total_cmp);
        want.sort_by(f64::total_cmp);
        prop_assert_eq!(held, want);
    }
    Ok(())
}

fn merge_matches<T: Real>(a: &[f64], b: &[f64]) -> Result<(), TestCaseError> {
    let (mut left, mut right, mut all) =
        (RunningStats::<T>::new(), RunningStats::<T>::new(), RunningStats::<T>::new());
    for &x in a {
        left.push(T::from_f64(x)).unwrap();
        all.push(T::from_f64(x)).unwrap();
    }
    for &x in b {
        right.push(T::from_f64(x)).unwrap();
        all.push(T::from_f64(x)).unwrap();
    }
    left.merge(&right);
    let xs: Vec<f64> = a.iter().chain(b).map(|&x| quantize::<T>(x)).collect();
    if xs.is_empty() {
        prop_assert!(left.summary().is_none());
        return Ok(());
    }
    check_summary(&left.summary().unwrap(), &xs, &xs)?;
    if tolerance::of::<T>().fixed {
        // Exact sums: merge equals concatenation to the bit.
        prop_assert_eq!(left, all);
    }
    Ok(())
}

fn rewards() -> impl Strategy<Value = Vec<f64>> {
    prop_oneof![
        prop::collection::vec(-100.0f64..100.0, 1..300),
        prop::collection::vec(-1.0f64..1.0, 1..300),
        prop::collection::vec(
            prop_oneof![Just(0.0), Just(1.0), Just(-1.0), -1000.0f64..1000.0],
            1..300
        ),
        prop::collection::vec(-5000.0f64..-1.0, 1..100),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn running_stats_match_reference(xs in rewards()) {
        running_matches::<f64>(&xs)?;
        running_matches::<f32>(&xs)?;
        running_matches::<I32F32>(&xs)?;
        running_matches::<I16F16>(&xs)?;
    }

    #[test]
    fn window_stats_match_recomputed_contents(xs in rewards()) {
        window_matches::<f64, 1>(&xs)?;
        window_matches::<f64, 7>(&xs)?;
        window_matches::<f32, 16>(&xs)?;
        window_matches::<I32F32, 5>(&xs)?;
        window_matches::<I16F16, 33>(&xs)?;
    }

    #[test]
    fn merge_equals_concatenation(a in prop::collection::vec(-100.0f64..100.0, 0..100), b in prop::collection::vec(-100.0f64..100.0, 0..100)) {
        merge_matches::<f64>(&a, &b)?;
        merge_matches::<f32>(&a, &b)?;
        merge_matches::<I32F32>(&a, &b)?;
        merge_matches::<I16F16>(&a, &b)?;
    }
}

fn edge_lists<T: Real>() {
    let e = edge_values::<T>();
    let lists: Vec<Vec<f64>> = vec![
        e.clone(),
        vec![0.0; 50],
        vec![e[9]; 40],                                                 // all equal
        (0..60).map(|i| -1.0 - i as f64).collect(),                     // all negative
        (0..60).map(|i| if i % 2 == 0 { 3.5 } else { -3.5 }).collect(), // alternating
        vec![T::TINY.to_f64(), 0.0, T::TINY.to_f64()],
    ];
    for list in lists {
        running_matches::<T>(&list).unwrap();
        window_matches::<T, 4>(&list).unwrap();
    }
}

#[test]
fn edge_value_lists() {
    edge_lists::<f64>();
    edge_lists::<f32>();
    edge_lists::<I32F32>();
    edge_lists::<I16F16>();
}

#[test]
fn all_equal_has_zero_std_exactly() {
    let mut s = RunningStats::<I16F16>::new();
    let mut w = WindowStats::<f32, 8>::new();
    for _ in 0..100 {
        s.push(I16F16::from_num(7.25)).unwrap();
        w.push(7.25).unwrap();
    }
    assert_eq!(s.std(), Some(I16F16::ZERO));
    assert_eq!(w.std(), Some(0.0));
}

#[test]
fn fixed_point_limits_are_exact() {
    // Values at the type's limits: I16F16 sums never overflow.
    let mut s = RunningStats::<I16F16>::new();
    for i in 0..10_000 {
        s.push(if i % 2 == 0 { I16F16::MAX } else { I16F16::MIN }).unwrap();
    }
    let sum = s.summary().unwrap();
    assert_eq!((sum.min, sum.max), (I16F16::MIN, I16F16::MAX));
    // Exact mean of MAX and MIN alternating is -2^-17, rounding to nearest (ties up) gives 0.
    assert_eq!(sum.mean, I16F16::ZERO);
    let std = (I16F16::MAX.to_num::<f64>() - I16F16::MIN.to_num::<f64>()) / 2.0;
    assert!((sum.std.to_num::<f64>() - std).abs() <= 2f64.powi(-16));
    // I32F32 saturates its sum of squares past the documented limit, and says so by MAX.
    let mut big = RunningStats::<I32F32>::new();
    big.push(I32F32::MAX).unwrap();
    big.push(I32F32::MAX).unwrap();
    big.push(I32F32::MIN).unwrap();
    assert_eq!(big.std(), Some(I32F32::MAX));
    // Just inside the limit (sum of squares < 2^63): exact.
    let mut inside = RunningStats::<I32F32>::new();
    for x in [3.0e9, -3.0e9] {
        inside.push(I32F32::from_num(x / 4.0)).unwrap();
    }
    assert_eq!(inside.std(), Some(I32F32::from_num(0.75e9)));
}

#[test]
fn non_finite_rejected_and_changes_nothing() {
    let mut s = RunningStats::<f32>::new();
    let mut w = WindowStats::<f64, 3>::new();
    s.push(1.0).unwrap();
    w.push(1.0).unwrap();
    let (before_s, before_w) = (s, w.summary());
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        assert_eq!(s.push(bad), Err(Error::NonFinite));
        assert_eq!(w.push(bad as f64), Err(Error::NonFinite));
    }
    assert_eq!(s, before_s);
    assert_eq!(w.summary(), before_w);
}

#[test]
fn empty_has_no_statistics() {
    let s = RunningStats::<f64>::new();
    let w = WindowStats::<I16F16, 2>::new();
    assert!(s.is_empty() && s.summary().is_none() && s.mean().is_none() && s.std().is_none());
    assert!(w.summary().is_none() && w.max().is_none() && w.min().is_none());
    let mut c = RunningStats::<f32>::new();
    c.push(2.0).unwrap();
    c.clear();
    assert!(c.summary().is_none());
}

#[test]
fn float_window_does_not_drift() {
    // A million pushes through a small window with a large offset: the periodic rebuild keeps the
    // reverse-Welford drift from accumulating.
    let mut w = WindowStats::<f32, 64>::new();
    let mut xs = Vec::new();
    let mut state = 12345u64;
    for _ in 0..200_000 {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let x = 1000.0 + ((state >> 40) as f32 / (1u64 << 24) as f32);
        w.push(x).unwrap();
        xs.push(x as f64);
    }
    let (_, std, _, _) = reference::stats(&xs[xs.len() - 64..]);
    let got = w.std().unwrap() as f64;
    assert!((got - std).abs() < 1e-3 * std.max(1.0), "window std {got} vs {std}");
}

#[test]
fn exact_moments_variance_is_floored() {
    // 1, 2 (raw LSBs): variance 0.25 LSB^2 floors to 0.
    let mut m = <I16F16 as Real>::Moments::EMPTY;
    m.push(I16F16::from_bits(1));
    m.push(I16F16::from_bits(2));
    assert_eq!(m.variance_raw(), Some(0));
    m.push(I16F16::from_bits(6));
    // mean 3, squared deviations 4 + 1 + 9 = 14, variance 14 / 3 = 4.67 -> 4.
    assert_eq!(m.variance_raw(), Some(4));
    assert_eq!(m.std(), I16F16::from_bits(2));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// I16F16's 64/96-bit sums give exactly the results of the 128-bit ones.
    #[test]
    fn i16f16_narrow_sums_equal_i128_sums(
        raw in prop::collection::vec(prop_oneof![any::<i32>(), -1i32 << 20..1 << 20, Just(i32::MIN), Just(i32::MAX)], 0..80),
        split in 0usize..80,
    ) {
        use rrs_core::stats::moments::{ExactMoments, ExactMoments32};
        let xs: Vec<I16F16> = raw.iter().map(|&b| I16F16::from_bits(b)).collect();
        let split = split.min(xs.len());
        let (mut narrow, mut wide) = (ExactMoments32::EMPTY, ExactMoments::<I16F16>::EMPTY);
        let same = |n: &ExactMoments32, w: &ExactMoments<I16F16>| -> Result<(), TestCaseError> {
            prop_assert_eq!(n.count(), w.count());
            prop_assert_eq!(n.mean_std(), w.mean_std());
            prop_assert_eq!((n.mean(), n.std(), n.variance()), (w.mean(), w.std(), w.variance()));
            prop_assert_eq!(n.variance_raw().map(u128::from), w.variance_raw());
            Ok(())
        };
        for &x in &xs[..split] {
            narrow.push(x);
            wide.push(x);
            same(&narrow, &wide)?;
        }
        let (mut narrow_b, mut wide_b) = (ExactMoments32::of_slice(&xs[split..]), ExactMoments::<I16F16>::of_slice(&xs[split..]));
        same(&narrow_b, &wide_b)?;
        narrow.merge(&narrow_b);
        wide.merge(&wide_b);
        same(&narrow, &wide)?;
        for &x in xs[split..].iter().rev() {
            narrow.pop(x);
            wide.pop(x);
            narrow_b.pop(x);
            wide_b.pop(x);
            same(&narrow, &wide)?;
        }
        same(&narrow_b, &wide_b)?;
    }
}
