//! Fuzz entry of rrs-std's checkpoint loader ([`rrs_std::checkpoint::from_bytes`]): shared by
//! `fuzz_targets/checkpoint.rs` (libFuzzer) and rrs-std's `tests/fuzz_corpus.rs` (stable
//! replay).
//!
//! Each input is loaded twice as every checkpointed type: as it is, and with the header's
//! length and CRC-32 set to the payload's (so that mutations reach the decoder instead of the
//! checksum). Property: a value or a [`CheckpointError`](rrs_std::checkpoint::CheckpointError)
//! with a message, never a panic, an abort or a huge allocation; a loaded value is usable (it
//! pushes, samples and shapes with finite results) and saves to the same bytes it loads from.

use rrs_core::Statistics;
use rrs_std::checkpoint;
use rrs_std::{Batch, BatchShaper, ReplayBuffer, ReplayStats, RewardNoise};
use serde::Serialize;
use serde::de::DeserializeOwned;

#[path = "header.rs"]
mod header;

/// Runs one input; panics when the property is broken.
pub fn run(data: &[u8]) {
    each_type(data);
    if let Some(fixed) = header::with_payload_header(data) {
        each_type(&fixed);
    }
}

fn each_type(bytes: &[u8]) {
    if let Some(b) = load::<ReplayBuffer>(bytes) {
        use_buffer(b);
    }
    if let Some((b, s)) = load::<(ReplayBuffer, BatchShaper<f32>)>(bytes) {
        use_shaper(&s, b.stats());
        use_buffer(b);
    }
    if let Some(s) = load::<ReplayStats<f32>>(bytes) {
        use_stats(s);
    }
    if let Some(s) = load::<ReplayStats<f64>>(bytes) {
        use_stats(s);
    }
    if let Some(s) = load::<BatchShaper<f64>>(bytes) {
        let mut stats = ReplayStats::<f64>::new(4).unwrap();
        stats.push(1.0).unwrap();
        stats.push(-2.0).unwrap();
        use_shaper(&s, &stats);
    }
    if let Some(mut n) = load::<RewardNoise>(bytes) {
        assert!(n.beta().is_finite() && n.beta() >= 0.0, "loaded noise beta {}", n.beta());
        assert!(n.apply(1.0f64).is_finite());
    }
}

/// Loads, checks the error's message or the value's round trip.
fn load<T: Serialize + DeserializeOwned + std::fmt::Debug>(bytes: &[u8]) -> Option<T> {
    match checkpoint::from_bytes::<T>(bytes) {
        Ok(v) => {
            // Compared as bytes: observations may be NaN (the buffer stores them as given).
            let again = checkpoint::to_bytes(&v).expect("a loaded value encodes");
            let v2: T = checkpoint::from_bytes(&again).expect("a saved value loads");
            assert_eq!(checkpoint::to_bytes(&v2).unwrap(), again, "round trip of {v:?}");
            Some(v)
        }
        Err(e) => {
            assert!(!e.to_string().is_empty());
            None
        }
    }
}

fn use_buffer(mut b: ReplayBuffer) {
    let (o, a) = (b.obs_dim(), b.act_dim());
    if o > 64 || a > 64 {
        return; // a valid buffer of wide transitions: too big to push to here
    }
    let obs = vec![0.5f32; o];
    let act = vec![-0.5f32; a];
    let before = b.len();
    b.push(&obs, &act, 2.0, &obs, false).expect("a loaded buffer takes a transition");
    assert_eq!(b.len(), (before + 1).min(b.capacity()));
    let mut batch = Batch::new(3, o, a);
    b.sample(&mut batch).expect("a non-empty buffer samples");
    assert!(batch.indices.iter().all(|&i| i < b.len()));
    use_stats(b.stats().clone());
}

fn use_stats<T: rrs_std::Reward>(mut s: ReplayStats<T>) {
    if let Some(m) = s.summary() {
        assert!(m.count == s.len() as u64 && m.min <= m.max, "summary {m:?}");
    }
    s.push(T::from_f64(1.0)).expect("a finite reward");
    let m = s.summary().expect("not empty after a push");
    assert!(m.mean.is_finite() && m.std.is_finite());
}

fn use_shaper<T: rrs_std::Reward, S: Statistics<T>>(s: &BatchShaper<T>, stats: &S) {
    s.config().validate().expect("a loaded shaper has a valid configuration");
    let mut s = s.clone();
    s.step(stats);
    if let Some(a) = s.alpha() {
        assert!(a > T::ZERO && a.is_finite(), "alpha {a:?}");
    }
    if let Some(summary) = stats.summary() {
        let y = s.shape(&summary, T::from_f64(0.5)).expect("a finite reward shapes");
        assert!(y.is_finite(), "shaped {y:?}");
    }
}
