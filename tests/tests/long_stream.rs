//! A long reward stream through every numeric type: the f32 and fixed-point shapers must track
//! the f64 shaper (itself tested against the SPEC reference in rrs-core) for 200_000 steps,
//! alpha trajectory included. This is where slow drift of running sums would show.

use rrs_core::fixed::types::{I16F16, I32F32};
use rrs_core::{Activation, Config, Real, RunningStats, Shaper, Statistics, WindowStats};

/// A locomotion-like reward: rising forward reward, noise, and rare falls.
fn stream(steps: usize, seed: u64) -> Vec<f64> {
    let mut state = seed ^ 0x9e37_79b9_7f4a_7c15;
    let mut next = move || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..steps)
        .map(|t| {
            let progress = t as f64 / steps as f64;
            if next() < 0.01 { -20.0 } else { 0.5 + 3.0 * progress + (next() - 0.5) }
        })
        .collect()
}

fn track<T: Real, S: Statistics<T> + Default, R: Statistics<f64> + Default>(
    rewards: &[f64],
    activation: Activation,
    shaped_tol: f64,
    alpha_tol: f64,
) {
    let window = 1000;
    let mut reference =
        Shaper::<f64, R>::new(Config::new().with_adaptive_alpha(window, 0.5, 1.0)).unwrap();
    let config =
        Config::<T>::new().with_adaptive_alpha(window, T::HALF, T::ONE).with_activation(activation);
    let mut shaper = Shaper::<T, S>::new(config).unwrap();
    let (mut worst, mut worst_alpha) = (0.0f64, 0.0f64);
    for &r in rewards {
        let r = T::from_f64(r);
        let want = reference.step(r.to_f64()).unwrap();
        let got = shaper.step(r).unwrap().to_f64();
        worst = worst.max((got - want).abs());
        worst_alpha = worst_alpha.max((shaper.alpha().to_f64() - reference.alpha()).abs());
    }
    println!(
        "{} {activation:?}: max |shaped - f64| = {worst:.3e}, max |alpha - f64| = {worst_alpha:.3e}",
        T::NAME
    );
    assert!(worst <= shaped_tol, "{}: shaped drifted by {worst:e}", T::NAME);
    assert!(worst_alpha <= alpha_tol, "{}: alpha drifted by {worst_alpha:e}", T::NAME);
    // The adaptive rule moved alpha away from its initial value, inside (0.75, 1].
    assert!(shaper.alpha().to_f64() < 1.0 && shaper.alpha().to_f64() > 0.75);
}

#[test]
fn long_streams_track_f64() {
    let rewards = stream(200_000, 7);
    // Tolerances: measured worst case (see the printout) times 4 to 10.
    track::<f32, RunningStats<f32>, RunningStats<f64>>(&rewards, Activation::Exact, 2e-5, 5e-6);
    track::<f32, RunningStats<f32>, RunningStats<f64>>(&rewards, Activation::Rational, 2e-5, 5e-6);
    track::<I32F32, RunningStats<I32F32>, RunningStats<f64>>(
        &rewards,
        Activation::Rational,
        2e-6,
        2e-9,
    );
    track::<I16F16, RunningStats<I16F16>, RunningStats<f64>>(
        &rewards,
        Activation::Rational,
        1e-4,
        1e-4,
    );
    track::<f32, WindowStats<f32, 512>, WindowStats<f64, 512>>(
        &rewards,
        Activation::Exact,
        2e-5,
        5e-6,
    );
    track::<I16F16, WindowStats<I16F16, 512>, WindowStats<f64, 512>>(
        &rewards,
        Activation::Rational,
        1e-4,
        1e-4,
    );
}

#[test]
fn same_seed_same_result() {
    let run = |seed| {
        let mut s = Shaper::<f32>::new(Config::new().with_adaptive_alpha(100, 0.5, 1.0)).unwrap();
        stream(5_000, seed)
            .into_iter()
            .map(|r| s.step(r as f32).unwrap().to_bits())
            .collect::<Vec<_>>()
    };
    assert_eq!(run(3), run(3));
    assert_ne!(run(3), run(4));
}
