//! Statistics against the f64 reference for every type: running, windowed and merged.

mod common;

use common::exact::{ExactSums, ExactValue, ExactWindow};
use common::{draws, edge_values, streams, tolerance};
use proptest::prelude::*;
use rrs_core::fixed::types::{I16F16, I32F32};
use rrs_core::stats::moments::Moments;
use rrs_core::{Error, Real, RunningStats, Statistics, Summary, WindowStats};

/// Asserts a summary of `values` against their exact statistics (`exact`, big integers).
///
/// Fixed point is held to its exact promise: the mean `S / n` rounded to nearest (ties up), the
/// std the exact one rounded down to one LSB. Floats are held to a few units in the last place
/// of the magnitude of the values themselves, `M = max |x|` over `values` (for a window, its
/// current contents only, whatever left it before): `|mean error| <= tol.mean eps M` and
/// `|std error| <= tol.std eps M`, plus the root of the smallest normal float for squares
/// that underflow.
///
/// Returns the errors in units of `eps M` (floats; zero for fixed point).
fn check_summary<T: Real + ExactValue>(
    s: &Summary<T>,
    exact: &ExactSums,
    values: &[T],
) -> Result<(f64, f64), TestCaseError> {
    let tol = tolerance::of::<T>();
    prop_assert_eq!(s.count, values.len() as u64);
    prop_assert_eq!(exact.count(), values.len() as u64);
    // Extremes are exact.
    let min = values.iter().copied().fold(T::MAX, Real::min);
    let max = values.iter().copied().fold(T::MIN, Real::max);
    prop_assert_eq!(s.min.to_f64(), min.to_f64());
    prop_assert_eq!(s.max.to_f64(), max.to_f64());
    if tol.fixed {
        prop_assert_eq!(s.mean.scaled(), exact.mean_round_raw(), "{}: mean {:?}", T::NAME, s.mean);
        prop_assert_eq!(s.std.scaled(), exact.std_floor_raw(), "{}: std {:?}", T::NAME, s.std);
        prop_assert!(s.min <= s.mean && s.mean <= s.max, "{}: min <= mean <= max", T::NAME);
        Ok((0.0, 0.0))
    } else {
        let (mean, std) = (exact.mean::<T>(), exact.std::<T>());
        let magnitude = values.iter().fold(0.0f64, |m, x| m.max(x.magnitude()));
        let unit = tol.unit * magnitude;
        let (mean_err, std_err) = ((s.mean.to_f64() - mean).abs(), (s.std.to_f64() - std).abs());
        prop_assert!(
            mean_err <= tol.mean * unit,
            "{}: mean {:?} vs exact {mean:e}: {} eps M",
            T::NAME,
            s.mean,
            mean_err / unit
        );
        prop_assert!(
            std_err <= tol.std * unit + T::TINY.to_f64().sqrt(),
            "{}: std {:?} vs exact {std:e}: {} eps M",
            T::NAME,
            s.std,
            std_err / unit
        );
        prop_assert!(s.min <= s.mean && s.mean <= s.max, "{}: min <= mean <= max", T::NAME);
        let per_unit = |e: f64| if e == 0.0 { 0.0 } else { e / unit };
        Ok((per_unit(mean_err), per_unit(std_err)))
    }
}

fn running_matches<T: Real + ExactValue>(raw: &[f64]) -> Result<(), TestCaseError> {
    let xs: Vec<T> = raw.iter().map(|&x| T::from_f64(x)).collect();
    let mut stats = RunningStats::<T>::new();
    let mut exact = ExactSums::default();
    for (i, &x) in xs.iter().enumerate() {
        stats.push(x).unwrap();
        exact.push(x);
        let s = stats.summary().unwrap();
        check_summary(&s, &exact, &xs[..=i])?;
        // What `shape` reads: the same but for std, bit for bit.
        prop_assert_eq!(stats.summary_without_std(), Some(Summary { std: T::ZERO, ..s }));
    }
    Ok(())
}

fn window_matches<T: Real + ExactValue, const N: usize>(raw: &[f64]) -> Result<(), TestCaseError> {
    let xs: Vec<T> = raw.iter().map(|&x| T::from_f64(x)).collect();
    let mut window = WindowStats::<T, N>::new();
    let mut exact = ExactWindow::new(N);
    for (i, &x) in xs.iter().enumerate() {
        window.push(x).unwrap();
        exact.push(x);
        let contents = &xs[(i + 1).saturating_sub(N)..=i];
        let s = window.summary().unwrap();
        check_summary(&s, &exact.sums, contents)?;
        prop_assert_eq!(window.std(), Some(s.std));
        prop_assert_eq!(window.summary_without_std(), Some(Summary { std: T::ZERO, ..s }));
        // The window holds exactly the last N values.
        let mut held: Vec<f64> = window.values().iter().map(|v| v.to_f64()).collect();
        let mut want: Vec<f64> = contents.iter().map(|v| v.to_f64()).collect();
        held.sort_by(f64::total_cmp);
        want.sort_by(f64::total_cmp);
        prop_assert_eq!(held, want);
    }
    Ok(())
}

fn merge_matches<T: Real + ExactValue>(a: &[f64], b: &[f64]) -> Result<(), TestCaseError> {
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
    let xs: Vec<T> = a.iter().chain(b).map(|&x| T::from_f64(x)).collect();
    if xs.is_empty() {
        prop_assert!(left.summary().is_none());
        return Ok(());
    }
    let mut exact = ExactSums::default();
    xs.iter().for_each(|&x| exact.push(x));
    check_summary(&left.summary().unwrap(), &exact, &xs)?;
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

fn edge_lists<T: Real + ExactValue>() {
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

/// Every statistic of `T` against the exact reference at every step of every adversarial
/// stream, for windows of several sizes and for running statistics: the worst errors, in units
/// of `eps M`.
fn adversarial_streams<T: Real + ExactValue>(len: usize) -> (f64, f64) {
    fn window<T: Real + ExactValue, const N: usize>(
        len: usize,
        limit: f64,
        worst: &mut (f64, f64),
    ) {
        for stream in streams::adversarial(len, N, limit, N as u64) {
            let xs: Vec<T> = stream.rewards.iter().map(|&x| T::from_f64(x)).collect();
            let mut w = WindowStats::<T, N>::new();
            let mut exact = ExactWindow::new(N);
            for (i, &x) in xs.iter().enumerate() {
                w.push(x).unwrap();
                exact.push(x);
                let contents = &xs[(i + 1).saturating_sub(N)..=i];
                let (m, s) = check_summary(&w.summary().unwrap(), &exact.sums, contents)
                    .unwrap_or_else(|e| {
                        panic!("{} window {N}, {}, step {i}: {e}", T::NAME, stream.name)
                    });
                *worst = (worst.0.max(m), worst.1.max(s));
            }
        }
    }
    // Floats: sums of squares must stay finite (the documented range).
    let limit = if tolerance::of::<T>().fixed {
        T::MAX.to_f64()
    } else {
        (T::MAX.to_f64() / len as f64).sqrt() / 4.0
    };
    let mut worst = (0.0, 0.0);
    window::<T, 1>(len, limit, &mut worst);
    window::<T, 2>(len, limit, &mut worst);
    window::<T, 3>(len, limit, &mut worst);
    window::<T, 7>(len, limit, &mut worst);
    window::<T, 64>(len, limit, &mut worst);
    window::<T, 1000>(len, limit, &mut worst);
    for stream in streams::adversarial(len, 1000, limit, 99) {
        let xs: Vec<T> = stream.rewards.iter().map(|&x| T::from_f64(x)).collect();
        let mut r = RunningStats::<T>::new();
        let mut exact = ExactSums::default();
        for (i, &x) in xs.iter().enumerate() {
            r.push(x).unwrap();
            exact.push(x);
            let (m, s) = check_summary(&r.summary().unwrap(), &exact, &xs[..=i])
                .unwrap_or_else(|e| panic!("{} running, {}, step {i}: {e}", T::NAME, stream.name));
            worst = (worst.0.max(m), worst.1.max(s));
        }
    }
    println!("{}: worst mean error {:.2} eps M, std error {:.2} eps M", T::NAME, worst.0, worst.1);
    worst
}

#[test]
fn statistics_match_exact_contents_on_adversarial_streams() {
    adversarial_streams::<f32>(4000);
    adversarial_streams::<f64>(4000);
    adversarial_streams::<I32F32>(4000);
    adversarial_streams::<I16F16>(4000);
}

/// A large float window (`N = 16384`, 16 laps) on an offset stream with spikes in its first two
/// laps only, checked at every 61st step and around each lap's end: the bound does not grow
/// with `N` at this size.
#[test]
fn large_float_window_matches_exact_contents() {
    const N: usize = 16384;
    let mut draws = draws::Draws::new(5);
    let mut w = Box::new(WindowStats::<f32, N>::new());
    let mut exact = ExactWindow::new(N);
    let mut xs: Vec<f32> = Vec::new();
    let mut worst = (0.0f64, 0.0f64);
    for t in 0..16 * N {
        let x = if t < 2 * N && t % 5000 == 17 { 1e7 } else { 1000.0 + draws.normal() as f32 };
        w.push(x).unwrap();
        exact.push(x);
        xs.push(x);
        if t % 61 == 0 || t % N == N - 1 || t % N == 0 {
            let contents = &xs[xs.len().saturating_sub(N)..];
            let (m, s) = check_summary(&w.summary().unwrap(), &exact.sums, contents)
                .unwrap_or_else(|e| panic!("step {t}: {e}"));
            worst = (worst.0.max(m), worst.1.max(s));
        }
    }
    println!(
        "f32 window {N}: worst mean error {:.2} eps M, std error {:.2} eps M",
        worst.0, worst.1
    );
}

/// Issue 12, case 1: `WindowStats<f32, 1000>`, rewards U(0, 1) and one reward of 10^6 at step
/// 1000. Once it has left (step 2000), a window that removed it by a reverse Welford update
/// reported a std of 0 until its next rebuild near step 3000; the true value is about 0.29.
#[test]
fn float_window_after_a_large_outlier_leaves() {
    let mut draws = draws::Draws::new(1);
    let mut w = WindowStats::<f32, 1000>::new();
    let mut exact = ExactWindow::new(1000);
    let mut xs = Vec::new();
    for t in 0..3500 {
        let x = if t == 1000 { 1e6 } else { draws.uniform() as f32 };
        w.push(x).unwrap();
        exact.push(x);
        xs.push(x);
        let contents = &xs[xs.len().saturating_sub(1000)..];
        check_summary(&w.summary().unwrap(), &exact.sums, contents)
            .unwrap_or_else(|e| panic!("step {t}: {e}"));
        if t >= 2000 {
            // The spike has left: the std is that of U(0, 1), not the eps floor.
            let std = w.std().unwrap();
            assert!((0.27..0.31).contains(&std), "step {t}: std {std}");
        }
    }
}

/// Issue 12, case 2: `WindowStats<I32F32, 3>` fed `MAX` three times, then 1, 2, 3: its sum of
/// squares (3 2^126 raw) once saturated and stayed saturated, reporting `std == MAX` forever
/// instead of 0.816.
#[test]
fn i32f32_window_recovers_after_its_sum_of_squares_overflowed_128_bits() {
    let mut w = WindowStats::<I32F32, 3>::new();
    let mut exact = ExactWindow::new(3);
    let mut xs = Vec::new();
    for x in [I32F32::MAX; 3].into_iter().chain([1, 2, 3].map(I32F32::from_num)) {
        w.push(x).unwrap();
        exact.push(x);
        xs.push(x);
        check_summary(&w.summary().unwrap(), &exact.sums, &xs[xs.len().saturating_sub(3)..])
            .unwrap();
    }
    let std = w.std().unwrap().to_num::<f64>();
    assert!((std - (2.0f64 / 3.0).sqrt()).abs() < 1e-9, "std {std}");
    assert_eq!(w.mean(), Some(I32F32::from_num(2)));
}

/// Running fixed-point statistics at the types' limits: exact whatever the magnitudes (the
/// `I32F32` sum of squares has 192 bits), and the `I16F16` count's saturation is reported.
#[test]
fn fixed_point_limits_are_exact() {
    // I32F32 values at both limits: the sum of squares leaves 128 bits at the second push.
    let mut big = RunningStats::<I32F32>::new();
    let mut exact = ExactSums::default();
    let mut xs = Vec::new();
    for x in
        [I32F32::MAX, I32F32::MAX, I32F32::MIN, I32F32::MIN, I32F32::from_num(0.5), I32F32::MIN]
    {
        big.push(x).unwrap();
        exact.push(x);
        xs.push(x);
        check_summary(&big.summary().unwrap(), &exact, &xs).unwrap();
    }
    assert!(!big.is_saturated());
    // Half at each limit: the largest standard deviation there is, just below 2^31.
    let mut half = RunningStats::<I32F32>::new();
    for x in [I32F32::MAX, I32F32::MIN] {
        half.push(x).unwrap();
    }
    assert_eq!(half.std().unwrap().to_bits(), i64::MAX);
    // I16F16 alternating limits: exact too.
    let mut s = RunningStats::<I16F16>::new();
    let mut exact = ExactSums::default();
    let mut xs = Vec::new();
    for i in 0..2_000 {
        let x = if i % 2 == 0 { I16F16::MAX } else { I16F16::MIN };
        s.push(x).unwrap();
        exact.push(x);
        xs.push(x);
    }
    check_summary(&s.summary().unwrap(), &exact, &xs).unwrap();
    assert!(!s.is_saturated());
}

#[test]
fn exact_moments_variance_is_floored() {
    // 1, 2 (raw LSBs): variance 0.25 LSB^2 floors to 0.
    let mut m = <I16F16 as Real>::Moments::EMPTY;
    m.push(I16F16::from_bits(1));
    m.push(I16F16::from_bits(2));
    assert_eq!(m.variance_raw(), 0);
    m.push(I16F16::from_bits(6));
    // mean 3, squared deviations 4 + 1 + 9 = 14, variance 14 / 3 = 4.67 -> 4.
    assert_eq!(m.variance_raw(), 4);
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
            prop_assert_eq!((n.mean_of_mean_std(), w.mean_of_mean_std()), (n.mean_std().0, w.mean_std().0));
            prop_assert_eq!((n.mean(), n.std(), n.variance()), (w.mean(), w.std(), w.variance()));
            prop_assert_eq!(u128::from(n.variance_raw()), w.variance_raw());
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

/// Issue 17 (found through the C API): `f32` rewards `2e38, -2e38` made the running sum of
/// squared deviations infinite, and the statistics then reported a std of 0 as if nothing were
/// wrong. A reward whose sums would overflow is now refused with `Error::OutOfRange`, nothing
/// changes, and every accepted prefix still matches its exact statistics.
#[test]
fn float_statistics_refuse_rewards_that_would_overflow() {
    let mut s = RunningStats::<f32>::new();
    s.push(2e38).unwrap();
    let before = s;
    assert_eq!(s.push(-2e38), Err(Error::OutOfRange));
    assert_eq!(s, before);
    // {2e38, 1} has a sum of squared deviations of about 2e76: refused too.
    assert_eq!(s.push(1.0), Err(Error::OutOfRange));
    assert_eq!(s.summary().unwrap().std, 0.0);
    assert_eq!(s.summary().unwrap().count, 1);

    // Streams of huge rewards of both signs, per type: each push is accepted with finite
    // statistics that match the exact ones of the accepted rewards, or refused and changes
    // nothing.
    fn huge<T: Real + ExactValue>(top: f64) -> (usize, usize) {
        let mut draws = draws::Draws::new(17);
        let mut s = RunningStats::<T>::new();
        let mut exact = ExactSums::default();
        let mut accepted: Vec<T> = Vec::new();
        let (mut ok, mut refused) = (0, 0);
        for _ in 0..2000 {
            let magnitude = top.powf(draws.uniform());
            let x = T::from_f64(if draws.uniform() < 0.5 { -magnitude } else { magnitude });
            let before = s;
            match s.push(x) {
                Ok(()) => {
                    ok += 1;
                    accepted.push(x);
                    exact.push(x);
                    let summary = s.summary().unwrap();
                    assert!(summary.mean.is_finite() && summary.std.is_finite(), "{summary:?}");
                    check_summary(&summary, &exact, &accepted).unwrap();
                }
                Err(e) => {
                    assert_eq!(e, Error::OutOfRange, "{} {x:?}", T::NAME);
                    assert_eq!(s, before, "{}: a refused reward changed the statistics", T::NAME);
                    refused += 1;
                }
            }
        }
        (ok, refused)
    }
    // Tops around the square root of each type's range, where sums of squares overflow after
    // some hundreds of rewards or at once.
    for (name, (ok, refused)) in [
        ("f32 to 1e18", huge::<f32>(1e18)),
        ("f32 to 1e19", huge::<f32>(1e19)),
        ("f32 to 3e38", huge::<f32>(3e38)),
        ("f64 to 1e153", huge::<f64>(1e153)),
        ("f64 to 1e308", huge::<f64>(1e308)),
    ] {
        println!("{name}: {ok} accepted, {refused} refused");
        assert!(ok > 0, "{name}");
    }
    let (ok, refused) = huge::<f32>(1e19);
    assert!(ok > 100 && refused > 100, "f32 to 1e19: {ok} accepted, {refused} refused");
}

/// A float window takes `|r| <= sqrt(MAX / (8 N))` and refuses larger rewards with
/// `Error::OutOfRange`, unchanged; at that bound, rewards of alternating sign over several
/// laps (the block scheme's suffixes and merges at their largest) keep every statistic finite
/// and exact to the usual tolerance.
#[test]
fn float_window_refuses_rewards_beyond_its_range() {
    const N: usize = 16;
    let bound = (f64::from(f32::MAX) / (8 * N) as f64).sqrt();
    let inside = (bound * (1.0 - 1e-6)) as f32;
    let outside = (bound * (1.0 + 1e-6)) as f32;
    let mut w = WindowStats::<f32, N>::new();
    let mut exact = ExactWindow::new(N);
    let mut xs = Vec::new();
    for i in 0..5 * N + 3 {
        let x = if i % 2 == 0 { inside } else { -inside } * if i % 7 == 0 { 0.5 } else { 1.0 };
        w.push(x).unwrap();
        exact.push(x);
        xs.push(x);
        let s = w.summary().unwrap();
        assert!(s.mean.is_finite() && s.std.is_finite(), "{s:?}");
        check_summary(&s, &exact.sums, &xs[xs.len().saturating_sub(N)..]).unwrap();
        let before = w.summary();
        assert_eq!(w.push(outside), Err(Error::OutOfRange));
        assert_eq!(w.push(-outside), Err(Error::OutOfRange));
        assert_eq!(w.summary(), before);
    }
}
