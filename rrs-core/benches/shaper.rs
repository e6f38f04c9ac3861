//! ns per reward for one stream step (observe, then shape) of every numeric type and both
//! statistics kinds, side by side in one run; the batch kernel; and the statistics alone.
//!
//! ```text
//! cargo bench -p rrs-core --bench shaper
//! ```

use std::hint::black_box;
use std::time::Duration;

use criterion::measurement::WallTime;
use criterion::{
    BenchmarkGroup, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main,
};
use rrs_core::fixed::types::{I16F16, I32F32};
use rrs_core::{Activation, Config, Real, RunningStats, Shaper, Statistics, WindowStats};

const STREAM: usize = 4096;

fn rewards() -> Vec<f64> {
    let mut state = 42u64;
    (0..STREAM)
        .map(|_| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 8.0 - 3.0
        })
        .collect()
}

/// A benchmark group whose iterations run the whole stream of [`STREAM`] rewards.
fn stream_group(c: &mut Criterion, name: String) -> BenchmarkGroup<'_, WallTime> {
    let mut group = c.benchmark_group(name);
    group.throughput(Throughput::Elements(STREAM as u64));
    group
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .sample_size(30);
    group
}

fn bench_one<T: Real, S: Statistics<T> + Default + Clone>(
    c: &mut Criterion,
    stats: &str,
    label: &str,
    activation: Activation,
) {
    let rs: Vec<T> = rewards().into_iter().map(T::from_f64).collect();
    // Window 1000: the adaptive update runs within the measured stream, like in training.
    let config =
        Config::<T>::new().with_adaptive_alpha(1000, T::HALF, T::ONE).with_activation(activation);
    let mut warm = Shaper::<T, S>::new(config).unwrap();
    for &r in &rs {
        warm.observe(r).unwrap();
    }
    let mut group = stream_group(c, format!("observe+shape/{stats}"));
    group.bench_function(BenchmarkId::from_parameter(label), |b| {
        b.iter_batched_ref(
            || warm.clone(),
            |shaper| {
                let mut acc = T::ZERO;
                for &r in &rs {
                    acc = acc.sat_add(shaper.step(black_box(r)).unwrap());
                }
                black_box(acc)
            },
            criterion::BatchSize::LargeInput,
        )
    });
    group.finish();
}

/// The statistics alone: push, then read the summary, per reward (the share of a stream step
/// that the statistics kind decides).
fn bench_stats<T: Real, S: Statistics<T> + Default + Clone>(c: &mut Criterion, stats: &str) {
    let rs: Vec<T> = rewards().into_iter().map(T::from_f64).collect();
    let mut warm = S::default();
    for &r in &rs {
        warm.push(r).unwrap();
    }
    let mut group = stream_group(c, format!("push+summary/{stats}"));
    group.bench_function(BenchmarkId::from_parameter(T::NAME), |b| {
        b.iter_batched_ref(
            || warm.clone(),
            |s| {
                let mut acc = T::ZERO;
                for &r in &rs {
                    s.push(black_box(r)).unwrap();
                    let summary = s.summary().unwrap();
                    acc = acc.sat_add(summary.std).sat_add(summary.max);
                }
                black_box(acc)
            },
            criterion::BatchSize::LargeInput,
        )
    });
    group.finish();
}

/// `Config::shape_batch_with` on a batch of 256, the learner's per-update shaping.
fn bench_batch<T: Real>(c: &mut Criterion, label: &str, activation: Activation) {
    let rs: Vec<T> = rewards().into_iter().map(T::from_f64).collect();
    let mut stats = RunningStats::<T>::new();
    for &r in &rs {
        stats.push(r).unwrap();
    }
    let summary = stats.summary().unwrap();
    let config = Config::<T>::new().with_activation(activation);
    let alpha = T::from_f64(0.8);
    let mut batch: Vec<T> = rs[..256].to_vec();
    let mut group = c.benchmark_group("shape_batch/256");
    group.throughput(Throughput::Elements(256));
    group.warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    group.bench_function(BenchmarkId::from_parameter(label), |b| {
        b.iter(|| {
            batch.copy_from_slice(&rs[..256]);
            config.shape_batch_with(black_box(&summary), alpha, black_box(&mut batch)).unwrap();
        })
    });
    group.finish();
}

fn benches(c: &mut Criterion) {
    bench_batch::<f32>(c, "f32 exact", Activation::Exact);
    bench_batch::<f32>(c, "f32 rational", Activation::Rational);
    bench_batch::<f64>(c, "f64 rational", Activation::Rational);
    bench_batch::<I16F16>(c, "I16F16", Activation::Rational);
    bench_one::<f32, RunningStats<f32>>(c, "running", "f32 exact", Activation::Exact);
    bench_one::<f32, RunningStats<f32>>(c, "running", "f32 rational", Activation::Rational);
    bench_one::<f64, RunningStats<f64>>(c, "running", "f64 exact", Activation::Exact);
    bench_one::<I16F16, RunningStats<I16F16>>(c, "running", "I16F16", Activation::Rational);
    bench_one::<I32F32, RunningStats<I32F32>>(c, "running", "I32F32", Activation::Rational);
    bench_one::<f32, WindowStats<f32, 1024>>(c, "window1024", "f32 exact", Activation::Exact);
    bench_one::<f32, WindowStats<f32, 1024>>(c, "window1024", "f32 rational", Activation::Rational);
    bench_one::<f64, WindowStats<f64, 1024>>(c, "window1024", "f64 exact", Activation::Exact);
    bench_one::<I16F16, WindowStats<I16F16, 1024>>(c, "window1024", "I16F16", Activation::Rational);
    bench_one::<I32F32, WindowStats<I32F32, 1024>>(c, "window1024", "I32F32", Activation::Rational);
    bench_stats::<f32, RunningStats<f32>>(c, "running");
    bench_stats::<I16F16, RunningStats<I16F16>>(c, "running");
    bench_stats::<f32, WindowStats<f32, 1024>>(c, "window1024");
    bench_stats::<I16F16, WindowStats<I16F16, 1024>>(c, "window1024");
}

criterion_group!(shaper, benches);
criterion_main!(shaper);
