//! A shaper resumed from its running state (`Shaper::from_state`, and with the `serde` feature
//! through a serialized `State`) continues exactly as the shaper that never stopped: the same
//! shaped values, alpha and statistics, bit for bit, in every type; a state that the
//! configuration cannot have produced is refused.

use rrs_core::fixed::types::{I16F16, I32F32};
use rrs_core::{Activation, Config, ConfigError, Error, Real, Shaper, Statistics, WindowStats};

/// A reward stream with an offset, spread and a few jumps.
fn stream(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| 3.0 + ((i * 37) % 101) as f64 * 0.11 - if i % 17 == 0 { 9.0 } else { 0.0 })
        .collect()
}

fn configs<T: Real>() -> Vec<Config<T>> {
    let half = T::from_f64(0.5);
    let base = Config::<T>::new().with_activation(Activation::Rational);
    vec![base.with_fixed_alpha(half), base.with_adaptive_alpha(5, half, T::ONE)]
}

/// `resume(state)` after `k` steps, then both shapers on the rest of the stream.
fn resumes_exactly<T: Real, S: Statistics<T> + Default + Clone>(
    resume: impl Fn(Config<T>, &rrs_core::State<T, S>) -> Shaper<T, S>,
) {
    let rewards: Vec<T> = stream(60).into_iter().map(T::from_f64).collect();
    for config in configs::<T>() {
        for k in [1, 7, 23] {
            let mut whole = Shaper::<T, S>::new(config).unwrap();
            for &r in &rewards[..k] {
                whole.observe(r).unwrap();
            }
            let mut resumed = resume(config, whole.state());
            assert_eq!(resumed.state().alpha, whole.state().alpha);
            assert_eq!(resumed.stats().summary(), whole.stats().summary());
            for &r in &rewards[k..] {
                assert_eq!(resumed.step(r), whole.step(r));
                assert_eq!(resumed.alpha(), whole.alpha());
            }
            let (mut a, mut b) = (rewards.clone(), rewards.clone());
            resumed.shape_batch(&mut a).unwrap();
            whole.shape_batch(&mut b).unwrap();
            assert_eq!(a, b);
            assert_eq!(resumed.stats().summary(), whole.stats().summary());
        }
    }
}

fn from_state<T: Real, S: Statistics<T> + Clone>(
    config: Config<T>,
    state: &rrs_core::State<T, S>,
) -> Shaper<T, S> {
    Shaper::from_state(config, state.clone()).unwrap()
}

#[test]
fn from_state_continues_bit_identically() {
    resumes_exactly::<f32, rrs_core::RunningStats<f32>>(from_state);
    resumes_exactly::<f64, rrs_core::RunningStats<f64>>(from_state);
    resumes_exactly::<I16F16, rrs_core::RunningStats<I16F16>>(from_state);
    resumes_exactly::<I32F32, rrs_core::RunningStats<I32F32>>(from_state);
    resumes_exactly::<f32, WindowStats<f32, 8>>(from_state);
    resumes_exactly::<I16F16, WindowStats<I16F16, 8>>(from_state);
}

#[test]
fn from_state_refuses_a_state_of_another_rule() {
    let adaptive = Config::<f64>::new().with_adaptive_alpha(5, 0.5, 1.0);
    let mut s = Shaper::<f64>::new(adaptive).unwrap();
    for r in stream(12) {
        s.observe(r).unwrap();
    }
    assert!(s.alpha() < 1.0, "alpha moved: {}", s.alpha());
    let bad = Error::StateMismatch;
    // Its alpha is not the fixed one; a shorter window than its step count.
    let fixed = Config::<f64>::new().with_fixed_alpha(1.0);
    assert_eq!(Shaper::from_state(fixed, s.state().clone()).unwrap_err(), bad);
    assert_eq!(s.state().alpha.steps_in_window(), 2);
    let short = Config::<f64>::new().with_adaptive_alpha(2, 0.5, 1.0);
    assert_eq!(Shaper::from_state(short, s.state().clone()).unwrap_err(), bad);
    // An invalid configuration, as `new` refuses it.
    let zero = Config::<f64>::new().with_eps(0.0);
    assert_eq!(
        Shaper::from_state(zero, s.state().clone()).unwrap_err(),
        Error::InvalidConfig(ConfigError::EpsNotPositive)
    );
    // A fresh fixed state fits its rule.
    let f = Shaper::<f64>::new(fixed).unwrap();
    assert!(Shaper::from_state(fixed, f.state().clone()).is_ok());
}

#[cfg(feature = "serde")]
mod serialized {
    use super::*;
    use rrs_core::{RunningStats, State};
    use serde::Serialize;
    use serde::de::DeserializeOwned;

    /// Through JSON text (floats as their shortest round-tripping decimal, parsed back exactly
    /// with `float_roundtrip`; fixed point as bits).
    fn via_json<T: Real, S: Statistics<T> + Clone + Serialize + DeserializeOwned>(
        config: Config<T>,
        state: &State<T, S>,
    ) -> Shaper<T, S>
    where
        State<T, S>: Serialize + DeserializeOwned,
    {
        let text = serde_json::to_string(state).unwrap();
        let back: State<T, S> = serde_json::from_str(&text).unwrap();
        Shaper::from_state(config, back).unwrap()
    }

    #[test]
    fn a_serialized_state_resumes_bit_identically() {
        resumes_exactly::<f32, RunningStats<f32>>(via_json);
        resumes_exactly::<f64, RunningStats<f64>>(via_json);
        resumes_exactly::<I16F16, RunningStats<I16F16>>(via_json);
        resumes_exactly::<I32F32, RunningStats<I32F32>>(via_json);
    }
}
