//! What fuzzing found (fuzz/README.md), one test each, with the error the fix gives: the
//! reproducers themselves replay in `tests/fuzz_corpus.rs` from `fuzz/regressions/`.

use rand_pcg::Pcg64;
use rrs_std::RewardNoise;
use rrs_std::checkpoint::{self, CheckpointError};

/// Finding 1: a checkpoint of a `RewardNoise` with a negative, NaN or infinite `beta` loaded
/// (`RewardNoise::new` refuses them); its noise then flipped or destroyed rewards.
#[test]
fn noise_with_an_invalid_beta_is_refused_on_load() {
    use rand::SeedableRng;
    for beta in [-1e-300, -0.5, f64::NAN, f64::INFINITY] {
        let forged = checkpoint::to_bytes(&(beta, Pcg64::seed_from_u64(1))).unwrap();
        let err = checkpoint::from_bytes::<RewardNoise>(&forged).unwrap_err();
        assert!(matches!(err, CheckpointError::Decode(_)), "{beta}: {err}");
    }
    let good = checkpoint::to_bytes(&(0.01f64, Pcg64::seed_from_u64(1))).unwrap();
    assert_eq!(checkpoint::from_bytes::<RewardNoise>(&good).unwrap().beta(), 0.01);
}
