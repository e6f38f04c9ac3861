//! ns per reward of one stream step (observe, then shape) for every numeric type and both
//! statistics kinds, and of the statistics alone: the fastest of many passes over a stream of
//! 4096 rewards (a minimum, which on a shared machine is steadier than criterion's median).
//!
//! ```text
//! cargo bench -p rrs-core --bench step [-- PASSES]      # default 300 passes
//! MB=window cargo bench -p rrs-core --bench step        # only variants whose name contains it
//! ```
//!
//! Only the public API of rrs-core, so the same file builds against earlier commits for a
//! side-by-side run (copy it into a worktree of the baseline).
use rrs_core::fixed::types::{I16F16, I32F32};
use rrs_core::{Activation, Config, Real, RunningStats, Shaper, Statistics, WindowStats};
use std::hint::black_box;
use std::time::Instant;

const STREAM: usize = 4096;
/// Whether the `MB` filter leaves this variant out.
fn skipped(name: &str) -> bool {
    std::env::var("MB").is_ok_and(|f| !name.contains(&f))
}

fn rewards() -> Vec<f64> {
    let mut state = 42u64;
    (0..STREAM)
        .map(|_| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 8.0 - 3.0
        })
        .collect()
}
/// The fastest of `reps` passes of `pass` over a fresh clone of `warm` (ns per reward).
fn fastest<S: Clone, T: Real>(
    warm: &S,
    rs: &[T],
    reps: usize,
    pass: impl Fn(&mut S, T) -> T,
) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let mut s = warm.clone();
        let t = Instant::now();
        let mut acc = T::ZERO;
        for &r in rs {
            acc = acc.sat_add(pass(&mut s, black_box(r)));
        }
        black_box(acc);
        best = best.min(t.elapsed().as_secs_f64() * 1e9 / rs.len() as f64);
    }
    best
}

/// One stream step (observe, then shape) of a warmed-up shaper.
fn one<T: Real, S: Statistics<T> + Default + Clone>(
    name: &str,
    activation: Activation,
    reps: usize,
) {
    if skipped(name) {
        return;
    }
    let rs: Vec<T> = rewards().into_iter().map(T::from_f64).collect();
    let config =
        Config::<T>::new().with_adaptive_alpha(1000, T::HALF, T::ONE).with_activation(activation);
    let mut warm = Shaper::<T, S>::new(config).unwrap();
    for &r in &rs {
        warm.observe(r).unwrap();
    }
    let best = fastest(&warm, &rs, reps, |s, r| s.step(r).unwrap());
    println!("{name:32} {best:6.1}");
}

/// The statistics alone: push, then read the summary (its std and max enter the result).
fn stats<T: Real, S: Statistics<T> + Default + Clone>(name: &str, reps: usize) {
    if skipped(name) {
        return;
    }
    let rs: Vec<T> = rewards().into_iter().map(T::from_f64).collect();
    let mut warm = S::default();
    for &r in &rs {
        warm.push(r).unwrap();
    }
    let best = fastest(&warm, &rs, reps, |s, r| {
        s.push(r).unwrap();
        let m = s.summary().unwrap();
        m.std.sat_add(m.max)
    });
    println!("{name:32} {best:6.1}");
}
fn main() {
    let reps: usize = std::env::args().skip(1).find_map(|a| a.parse().ok()).unwrap_or(300);
    // The first variant also warms the core's clock up.
    one::<f32, RunningStats<f32>>("warm-up", Activation::Exact, reps);
    one::<f32, RunningStats<f32>>("running f32 exact", Activation::Exact, reps);
    one::<f32, RunningStats<f32>>("running f32 rational", Activation::Rational, reps);
    one::<f64, RunningStats<f64>>("running f64 exact", Activation::Exact, reps);
    one::<f64, RunningStats<f64>>("running f64 rational", Activation::Rational, reps);
    one::<I16F16, RunningStats<I16F16>>("running I16F16", Activation::Rational, reps);
    one::<I32F32, RunningStats<I32F32>>("running I32F32", Activation::Rational, reps);
    one::<f32, WindowStats<f32, 1024>>("window1024 f32 exact", Activation::Exact, reps);
    one::<f32, WindowStats<f32, 1024>>("window1024 f32 rational", Activation::Rational, reps);
    one::<f64, WindowStats<f64, 1024>>("window1024 f64 exact", Activation::Exact, reps);
    one::<f64, WindowStats<f64, 1024>>("window1024 f64 rational", Activation::Rational, reps);
    one::<I16F16, WindowStats<I16F16, 1024>>("window1024 I16F16", Activation::Rational, reps);
    one::<I32F32, WindowStats<I32F32, 1024>>("window1024 I32F32", Activation::Rational, reps);
    stats::<f32, RunningStats<f32>>("stats running f32", reps);
    stats::<I16F16, RunningStats<I16F16>>("stats running I16F16", reps);
    stats::<f32, WindowStats<f32, 1024>>("stats window1024 f32", reps);
    stats::<I16F16, WindowStats<I16F16, 1024>>("stats window1024 I16F16", reps);
}
