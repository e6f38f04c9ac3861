//! Side by side, per learner step at capacity 10^6: the reference method (recompute mean, max,
//! min and std over all stored rewards every step, as the paper's code does) against this
//! crate's O(1) statistics; then the statistics plus shaping a batch of 256; then push and
//! sample(256) throughput with 17-dimensional observations.
//!
//! `cargo bench -p rrs-std --bench replay`

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use rrs_core::{Activation, Scale, Statistics};
use rrs_std::{Batch, BatchShaper, ReplayBuffer, ReplayStats, Variant};

const CAPACITY: usize = 1_000_000;
const BATCH: usize = 256;
const OBS_DIM: usize = 17;
const ACT_DIM: usize = 6;

/// A deterministic reward stream (xorshift), roughly Hopper-like: mean ~0.8, spread ~0.5.
struct Rewards(u64);

impl Rewards {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        0.8 + ((self.0 >> 40) as f32 / (1u64 << 24) as f32 - 0.5) * 1.7
    }
}

/// The paper's per-step statistics: `np.mean`, `np.max`, `np.min`, `np.std` over the buffer.
fn reference_stats(rewards: &[f32]) -> (f32, f32, f32, f32) {
    let n = rewards.len() as f64;
    let mean = rewards.iter().map(|&r| f64::from(r)).sum::<f64>() / n;
    let max = rewards.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let min = rewards.iter().copied().fold(f32::INFINITY, f32::min);
    let var = rewards.iter().map(|&r| (f64::from(r) - mean).powi(2)).sum::<f64>() / n;
    (mean as f32, max, min, var.sqrt() as f32)
}

fn stats_per_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("stats_per_step_capacity_1e6");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));

    let mut source = Rewards(0x9E37_79B9_7F4A_7C15);
    let mut ring: Vec<f32> = (0..CAPACITY).map(|_| source.next()).collect();
    let mut head = 0;
    group.bench_function("reference_recompute", |b| {
        b.iter(|| {
            ring[head] = source.next();
            head = (head + 1) % CAPACITY;
            black_box(reference_stats(black_box(&ring)))
        })
    });

    let mut stats = ReplayStats::<f32>::new(CAPACITY).unwrap();
    for _ in 0..CAPACITY {
        stats.push(source.next()).unwrap();
    }
    group.bench_function("o1_push_and_summary", |b| {
        b.iter(|| {
            stats.push(source.next()).unwrap();
            black_box(stats.summary())
        })
    });

    let sampled: Vec<f32> = (0..BATCH).map(|_| source.next()).collect();
    let mut batch = sampled.clone();
    for (label, activation) in [("exact", Activation::Exact), ("rational", Activation::Rational)] {
        let mut shaper =
            BatchShaper::<f32>::with_options(Variant::RRS_AUTO, Scale::Max, 1e-8, activation)
                .unwrap();
        group.bench_function(format!("o1_push_alpha_step_and_shape_256_{label}"), |b| {
            b.iter(|| {
                stats.push(source.next()).unwrap();
                shaper.step(&stats);
                batch.copy_from_slice(&sampled);
                shaper.shape_batch(&stats, black_box(&mut batch)).unwrap();
                black_box(batch[0])
            })
        });
    }
    group.finish();
}

fn buffer_throughput(c: &mut Criterion) {
    let mut group = c.benchmark_group("buffer_17d_capacity_1e6");
    group
        .sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    let mut source = Rewards(7);
    let mut buffer = ReplayBuffer::new(CAPACITY, OBS_DIM, ACT_DIM, 1).unwrap();
    let obs = [0.25f32; OBS_DIM];
    let act = [0.5f32; ACT_DIM];
    for _ in 0..CAPACITY {
        buffer.push(&obs, &act, source.next(), &obs, false).unwrap();
    }
    group.bench_function("push", |b| {
        b.iter(|| {
            buffer
                .push(black_box(&obs), black_box(&act), source.next(), black_box(&obs), false)
                .unwrap()
        })
    });
    let mut batch = Batch::new(BATCH, OBS_DIM, ACT_DIM);
    group.bench_function("sample_256", |b| {
        b.iter(|| {
            buffer.sample(&mut batch).unwrap();
            black_box(batch.rewards[0])
        })
    });
    group.finish();
}

criterion_group!(benches, stats_per_step, buffer_throughput);
criterion_main!(benches);
