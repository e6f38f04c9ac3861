//! The stream shaper of rrs-py against rrs-core's `Shaper` (running statistics) and against
//! rrs-std's `ReplayStats` and `BatchShaper` used directly (windowed statistics): the same
//! results, bit for bit, for every type, scale, activation and alpha rule; atomic errors; a
//! serialized state resumes bit-identically.

use proptest::prelude::*;
use rrs_core::fixed::types::{I16F16, I32F32};
use rrs_core::{Config, Error, Real, Shaper, Statistics};
use rrs_py::spec::{ActivationCode, AlphaSpec, ScaleCode, Spec};
use rrs_py::stream::Stream;
use rrs_std::Reward;
use rrs_std::checkpoint;

fn specs() -> Vec<Spec> {
    let mut out = Vec::new();
    for scale in [ScaleCode::Max, ScaleCode::MaxAbs, ScaleCode::Std] {
        for activation in [ActivationCode::Exact, ActivationCode::Rational] {
            for alpha in [
                AlphaSpec::Fixed(0.5),
                AlphaSpec::Fixed(1.0),
                AlphaSpec::Adaptive { window: 7, min: 0.5, max: 1.0 },
            ] {
                out.push(Spec { scale, eps: None, alpha, activation });
            }
        }
    }
    out
}

/// Same outputs as rrs-core's Shaper<T, RunningStats<T>> for step, shape and alpha.
fn check_running<T: Reward>(spec: Spec, rewards: &[f64]) {
    let Ok(config) = spec.config::<T>() else {
        return; // exact activation in fixed point: refused by both
    };
    let mut core = Shaper::<T>::new(config).unwrap();
    let mut ours = Stream::<T>::new(spec, None).unwrap();
    for chunk in rewards.chunks(5) {
        let xs: Vec<T> = chunk.iter().map(|&x| T::from_f64(x)).collect();
        let expected: Vec<T> = xs.iter().map(|&x| core.step(x).unwrap()).collect();
        let mut got = xs.clone();
        ours.step(&mut got).unwrap();
        assert_eq!(got, expected, "{spec:?}");
        assert_eq!(ours.alpha(), core.alpha());
        let mut batch = xs.clone();
        ours.shape(&mut batch).unwrap();
        let mut expected = xs.clone();
        core.shape_batch(&mut expected).unwrap();
        assert_eq!(batch, expected);
        assert_eq!(ours.stats().summary(), core.stats().summary());
    }
}

/// The windowed stream equals rrs-std's ReplayStats with rrs-core's alpha rule on top.
fn check_window<T: Reward>(spec: Spec, rewards: &[f64], window: usize) {
    let Ok(config) = spec.config::<T>() else { return };
    let mut stats = rrs_std::ReplayStats::<T>::new(window).unwrap();
    let mut alpha = rrs_core::AlphaState::new(&config.alpha);
    let mut ours = Stream::<T>::new(spec, Some(window)).unwrap();
    for &x in rewards {
        let x = T::from_f64(x);
        stats.push(x).unwrap();
        let s = stats.summary().unwrap();
        alpha.step(&config.alpha, Some(s.std), config.activation);
        let expected = config.shape_with(&s, alpha.alpha(), x).unwrap();
        let mut got = [x];
        ours.step(&mut got).unwrap();
        assert_eq!(got[0], expected, "{spec:?}");
        assert_eq!(ours.stats().summary(), Some(s));
    }
}

fn all_types(rewards: &[f64]) {
    for spec in specs() {
        check_running::<f32>(spec, rewards);
        check_running::<f64>(spec, rewards);
        check_running::<I16F16>(spec, rewards);
        check_running::<I32F32>(spec, rewards);
        check_window::<f32>(spec, rewards, 4);
        check_window::<f64>(spec, rewards, 4);
        check_window::<I16F16>(spec, rewards, 4);
        check_window::<I32F32>(spec, rewards, 4);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn matches_rrs_core_and_rrs_std(rewards in prop::collection::vec(-100.0f64..100.0, 1..40)) {
        all_types(&rewards);
    }
}

#[test]
fn matches_on_a_long_stream_with_an_offset() {
    let rewards: Vec<f64> = (0..500).map(|i| 1000.0 + ((i * 37) % 101) as f64 * 0.37).collect();
    all_types(&rewards);
}

#[test]
fn errors_change_nothing() {
    let spec = Spec {
        scale: ScaleCode::Max,
        eps: None,
        alpha: AlphaSpec::Adaptive { window: 3, min: 0.5, max: 1.0 },
        activation: ActivationCode::Exact,
    };
    let mut s = Stream::<f32>::new(spec, None).unwrap();
    let mut empty = [1.0f32];
    assert_eq!(s.shape(&mut empty), Err(Error::Empty));
    s.observe(&[1.0, 2.0, 3.0, 4.0]).unwrap();
    let before = s.clone();
    // A reward whose sums overflow, after two good ones: the good ones are rolled back too.
    let mut batch = [1.0, 2.0, 3.0e38, 3.0e38];
    assert_eq!(s.step(&mut batch), Err(Error::OutOfRange));
    assert_eq!(batch, [1.0, 2.0, 3.0e38, 3.0e38]);
    assert_eq!(s, before);
    assert_eq!(s.observe(&[1.0, f32::NAN]), Err(Error::NonFinite));
    assert_eq!(s, before);
    let mut w = Stream::<f64>::new(spec, Some(3)).unwrap();
    w.observe(&[1.0]).unwrap();
    let before = w.clone();
    assert_eq!(w.observe(&[2.0, 1e200]), Err(Error::OutOfRange));
    assert_eq!(w, before);
}

#[test]
fn serialized_state_resumes_bit_identically() {
    for spec in specs() {
        for window in [None, Some(5)] {
            let mut a = Stream::<f32>::new(spec, window).unwrap();
            let rewards: Vec<f32> = (0..23).map(|i| ((i * 13) % 9) as f32 - 2.5).collect();
            a.observe(&rewards).unwrap();
            let bytes = checkpoint::to_bytes(&a).unwrap();
            let mut b: Stream<f32> = checkpoint::from_bytes(&bytes).unwrap();
            assert_eq!(a, b);
            let (mut ya, mut yb) = (rewards.clone(), rewards.clone());
            a.step(&mut ya).unwrap();
            b.step(&mut yb).unwrap();
            assert_eq!(ya, yb);
            assert_eq!(a, b);
        }
    }
}

#[test]
fn a_state_that_does_not_fit_its_options_is_refused() {
    let spec = |alpha| Spec {
        scale: ScaleCode::Max,
        eps: None,
        alpha: AlphaSpec::Fixed(alpha),
        activation: ActivationCode::Exact,
    };
    let mut a = Stream::<f64>::new(spec(0.5), None).unwrap();
    a.observe(&[1.0, 2.0]).unwrap();
    // The same layout as a stream's checkpoint: options, then running state.
    let same = checkpoint::to_bytes(&(spec(0.5), a.state())).unwrap();
    assert_eq!(checkpoint::from_bytes::<Stream<f64>>(&same).unwrap(), a);
    // Postcard reports a refusal by `TryFrom` without its text: only the kind is checked.
    for wrong in [spec(1.0), spec(-1.0)] {
        let bytes = checkpoint::to_bytes(&(wrong, a.state())).unwrap();
        let err = checkpoint::from_bytes::<Stream<f64>>(&bytes).unwrap_err();
        assert!(matches!(err, checkpoint::CheckpointError::Decode(_)), "{err}");
    }
}

#[test]
fn config_matches_rrs_core_defaults() {
    let spec = Spec {
        scale: ScaleCode::Max,
        eps: None,
        alpha: AlphaSpec::Adaptive { window: 100_000, min: 0.5, max: 1.0 },
        activation: ActivationCode::Exact,
    };
    assert_eq!(spec.config::<f32>().unwrap(), Config::<f32>::new());
    let fixed = Spec { activation: ActivationCode::Rational, ..spec };
    assert_eq!(fixed.config::<I16F16>().unwrap(), Config::<I16F16>::new());
    assert!(Spec { eps: Some(f64::NAN), ..spec }.config::<f32>().is_err());
    assert!(Spec { alpha: AlphaSpec::Fixed(f64::NAN), ..spec }.config::<f32>().is_err());
    assert!(spec.config::<I16F16>().is_err(), "exact activation needs floats");
    let _ = f32::ZERO;
}
