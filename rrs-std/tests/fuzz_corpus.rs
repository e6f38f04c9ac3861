//! The fuzz corpora of the `rrs` command line and the checkpoint loader, replayed on stable
//! through the fuzz targets' own entry functions (`fuzz/entries/`): every seed, and every
//! crash fuzzing found (`fuzz/regressions/`), stays a test of `cargo test`. See fuzz/README.md.

#[path = "../../fuzz/entries/checkpoint.rs"]
mod checkpoint_entry;
#[path = "../../fuzz/entries/cli.rs"]
mod cli_entry;
#[path = "../../fuzz/replay.rs"]
#[allow(dead_code)] // Each replay test uses part of it.
mod replay;

use replay::{Corpus, replay, seed_dir};

#[test]
fn cli_corpus_and_regressions_replay() {
    replay("cli", Corpus::All, cli_entry::run);
}

#[test]
fn checkpoint_corpus_and_regressions_replay() {
    replay("checkpoint", Corpus::All, checkpoint_entry::run);
}

/// Writes the checkpoint seeds, real checkpoints of each type the target loads:
/// `RRS_FUZZ_WRITE_SEEDS=1 cargo test -p rrs-std --test fuzz_corpus -- --ignored`.
#[test]
#[ignore = "writes fuzz/corpus/checkpoint"]
fn write_checkpoint_seeds() {
    use rrs_core::{Activation, Scale, Statistics};
    use rrs_std::{BatchShaper, ReplayBuffer, ReplayStats, RewardNoise, Variant, checkpoint};
    let Some(dir) = seed_dir("checkpoint") else { return };
    let write = |name: &str, bytes: Vec<u8>| std::fs::write(dir.join(name), bytes).unwrap();
    let buffer = |capacity, pushes| {
        let mut b = ReplayBuffer::new(capacity, 2, 1, 7).unwrap();
        for t in 0..pushes {
            let x = t as f32;
            b.push(&[x, -x], &[0.5 * x], x - 1.5, &[x + 1.0, 0.0], t % 3 == 2).unwrap();
        }
        b
    };
    write("seed-buffer", checkpoint::to_bytes(&buffer(8, 5)).unwrap());
    write("seed-buffer-wrapped", checkpoint::to_bytes(&buffer(4, 6)).unwrap());
    let shaper = BatchShaper::<f32>::new(Variant::RRS_AUTO).unwrap();
    write("seed-buffer-shaper", checkpoint::to_bytes(&(buffer(3, 2), shaper)).unwrap());
    let mut stats = ReplayStats::<f64>::new(3).unwrap();
    for r in [1.0, -2.5, 4.0, 0.25] {
        stats.push(r).unwrap();
    }
    write("seed-stats-f64", checkpoint::to_bytes(&stats).unwrap());
    let fixed = Variant::RrsFixed { alpha: 0.5 };
    let shaper = BatchShaper::<f64>::with_options(fixed, Scale::Std, 1e-3, Activation::Rational);
    write("seed-shaper-f64", checkpoint::to_bytes(&shaper.unwrap()).unwrap());
    write("seed-noise", checkpoint::to_bytes(&RewardNoise::new(0.01, 3).unwrap()).unwrap());
}
