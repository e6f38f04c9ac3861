//! What fuzzing found (fuzz/README.md), one test each, with the error the fix gives: the
//! reproducers themselves replay in `tests/fuzz_corpus.rs` from `fuzz/regressions/`.

use rand_pcg::Pcg64;
use rrs_std::RewardNoise;
use rrs_std::checkpoint::{self, CheckpointError};

/// Sets the header's payload length and CRC-32 to the payload's, as the fuzz target does.
fn reheader(bytes: &mut [u8]) {
    let payload = &bytes[checkpoint::HEADER_LEN..];
    let (len, crc) = (payload.len() as u64, crc32fast::hash(payload));
    bytes[12..20].copy_from_slice(&len.to_le_bytes());
    bytes[20..24].copy_from_slice(&crc.to_le_bytes());
}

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

/// Finding 2 (postcard keeps no message of a refused value: the error says `Decode` only): a checkpoint of a `BatchShaper` loaded whatever its alpha state held (here an
/// adaptive rule's alpha of 0, found by `fuzz/run`; also a configuration `with_options`
/// refuses): shaping then divided by zero.
#[test]
fn shaper_with_an_impossible_alpha_state_is_refused_on_load() {
    use rrs_std::{BatchShaper, Variant};
    let mut found = include_bytes!("../../fuzz/regressions/checkpoint/shaper-alpha-zero").to_vec();
    reheader(&mut found);
    let err = checkpoint::from_bytes::<BatchShaper<f64>>(&found).unwrap_err();
    assert!(matches!(err, CheckpointError::Decode(_)), "{err}");
    // Fixed alpha 0.5: the variant's alpha, then the state's, are the first two 0.5s.
    let good = BatchShaper::<f64>::new(Variant::RrsFixed { alpha: 0.5 }).unwrap();
    let bytes = checkpoint::to_bytes(&good).unwrap();
    let half = 0.5f64.to_le_bytes();
    let second =
        (checkpoint::HEADER_LEN + 9..bytes.len() - 8).find(|&i| bytes[i..i + 8] == half).unwrap();
    for bad in [0.25f64, 0.0, f64::NAN] {
        let mut b = bytes.clone();
        b[second..second + 8].copy_from_slice(&bad.to_le_bytes());
        reheader(&mut b);
        let err = checkpoint::from_bytes::<BatchShaper<f64>>(&b).unwrap_err();
        assert!(matches!(err, CheckpointError::Decode(_)), "{bad}: {err}");
    }
    let zero_alpha = Variant::RrsFixed { alpha: 0.0f64 };
    let mut b = bytes.clone();
    let first = (checkpoint::HEADER_LEN..).find(|&i| bytes[i..i + 8] == half).unwrap();
    b[first..first + 8].copy_from_slice(&0.0f64.to_le_bytes());
    reheader(&mut b);
    let err = checkpoint::from_bytes::<BatchShaper<f64>>(&b).unwrap_err();
    assert!(matches!(err, CheckpointError::Decode(_)), "{zero_alpha:?}: {err}");
    assert_eq!(checkpoint::from_bytes::<BatchShaper<f64>>(&bytes).unwrap(), good);
}

/// The payload of a `ReplayBuffer` checkpoint with no transitions, the given dimensions and a
/// reward ring of `capacity` (a varint: what a file can say for 5 bytes).
fn empty_buffer_payload(obs_dim: usize, act_dim: usize, capacity: u64) -> Vec<u8> {
    use rand::SeedableRng;
    let none: Vec<f32> = Vec::new();
    let fields = (obs_dim, act_dim, &none, &none, &none, Vec::<bool>::new());
    let mut payload = postcard::to_allocvec(&fields).unwrap();
    let stats = postcard::to_allocvec(&rrs_std::ReplayStats::<f32>::new(1).unwrap()).unwrap();
    assert_eq!(stats[0], 1, "the capacity comes first");
    payload.extend(postcard::to_allocvec(&capacity).unwrap());
    payload.extend(&stats[1..]);
    payload.extend(postcard::to_allocvec(&Pcg64::seed_from_u64(5)).unwrap());
    payload
}

fn checkpoint_of(payload: &[u8]) -> Vec<u8> {
    let mut bytes = vec![0u8; checkpoint::HEADER_LEN];
    bytes[..8].copy_from_slice(&checkpoint::MAGIC);
    bytes[8..12].copy_from_slice(&checkpoint::VERSION.to_le_bytes());
    bytes.extend(payload);
    reheader(&mut bytes);
    bytes
}

/// Finding 3: the capacity in a checkpoint (5 bytes) was allocated on load, up to
/// `u32::MAX` rewards and transitions (48 GiB for the reward statistics alone: an abort, or
/// ASan's out-of-memory report), and `capacity * obs_dim` could overflow (a panic). Now a load
/// allocates what the file holds, the rest grows as transitions arrive, and a buffer whose
/// full size overflows `usize` is refused.
#[test]
fn a_checkpoint_capacity_is_not_allocated_up_front() {
    use rrs_std::ReplayBuffer;
    let big = checkpoint_of(&empty_buffer_payload(3, 1, u64::from(u32::MAX)));
    let mut b: ReplayBuffer = checkpoint::from_bytes(&big).unwrap();
    assert_eq!((b.capacity(), b.len()), (u32::MAX as usize, 0));
    for t in 0..100 {
        b.push(&[1.0, 2.0, 3.0], &[0.5], t as f32, &[0.0; 3], false).unwrap();
    }
    assert_eq!(b.len(), 100);
    // A loaded buffer that is not full grows and wraps as the one it was saved from.
    let mut first = ReplayBuffer::new(50, 2, 1, 9).unwrap();
    let push = |b: &mut ReplayBuffer, t: usize| {
        let x = t as f32;
        b.push(&[x, 1.0], &[-x], x.sin(), &[0.0, x], t.is_multiple_of(7)).unwrap();
    };
    (0..10).for_each(|t| push(&mut first, t));
    let mut loaded: ReplayBuffer =
        checkpoint::from_bytes(&checkpoint::to_bytes(&first).unwrap()).unwrap();
    for t in 10..130 {
        push(&mut first, t);
        push(&mut loaded, t);
    }
    assert_eq!(loaded, first);
    let overflow = checkpoint_of(&empty_buffer_payload(1 << 40, 1, u64::from(u32::MAX)));
    let err = checkpoint::from_bytes::<ReplayBuffer>(&overflow).unwrap_err();
    assert!(matches!(err, CheckpointError::Decode(_)), "{err}");
}

/// Finding 4: the reward statistics' stored sums were loaded unchecked: NaN sums, or sums of
/// other rewards, gave a NaN or wrong mean and std (found: NaN sums with no rewards). Now they
/// must be free of NaN and agree with the rewards.
#[test]
fn statistics_whose_sums_do_not_fit_their_rewards_are_refused() {
    use rrs_core::Statistics;
    use rrs_std::ReplayStats;
    let mut found = include_bytes!("../../fuzz/regressions/checkpoint/stats-nan-sums").to_vec();
    reheader(&mut found);
    assert!(checkpoint::from_bytes::<ReplayStats<f32>>(&found).is_err());
    let mut stats = ReplayStats::<f64>::new(8).unwrap();
    for r in [1.0, 2.0, 4.0] {
        stats.push(r).unwrap();
    }
    let good = checkpoint::to_bytes(&stats).unwrap();
    assert_eq!(checkpoint::from_bytes::<ReplayStats<f64>>(&good).unwrap(), stats);
    // The ring is [1, 2, 4]: make the last reward 3 (its sums stay those of 1, 2, 4).
    let four = 4.0f64.to_le_bytes();
    let at = (checkpoint::HEADER_LEN..good.len() - 8).find(|&i| good[i..i + 8] == four).unwrap();
    let mut other = good.clone();
    other[at..at + 8].copy_from_slice(&3.0f64.to_le_bytes());
    reheader(&mut other);
    let err = checkpoint::from_bytes::<ReplayStats<f64>>(&other).unwrap_err();
    assert!(matches!(err, CheckpointError::Decode(_)), "{err}");
}

/// Finding 5: `rrs shape --window-stats 4294967295` aborted (SIGABRT: `memory allocation of
/// 34359738360 bytes failed`): the statistics reserved the whole window up front. Now they
/// reserve at most 65536 rewards and grow with the stream.
#[test]
fn a_huge_statistics_window_costs_nothing_up_front() {
    use clap::Parser;
    use rrs_std::cli::{self, Cli, Command};
    let parsed = Cli::try_parse_from(["rrs", "shape", "--window-stats", "4294967295"]).unwrap();
    let Command::Shape(args) = parsed.command else { panic!("not shape") };
    let mut out = Vec::new();
    cli::shape(&args, &mut &b"1\n2\n-3\n"[..], &mut out).unwrap();
    assert_eq!(String::from_utf8(out).unwrap().lines().count(), 4);
    let mut stats = rrs_std::ReplayStats::<f32>::new(u32::MAX as usize).unwrap();
    for r in 0..200_000 {
        rrs_core::Statistics::push(&mut stats, r as f32).unwrap();
    }
    assert_eq!(stats.len(), 200_000);
}

/// Finding 6: the pushes since the last rebuild were loaded unchecked; a huge count overflowed
/// (`attempt to multiply with overflow` in `push`, a wrap in release builds). A saved count is
/// always below the capacity (it resets there); others are refused.
#[test]
fn statistics_with_an_impossible_rebuild_count_are_refused() {
    use rrs_std::ReplayStats;
    // The reproducer (fuzz/regressions/checkpoint/stats-since-rebuild-overflow) replays in
    // tests/fuzz_corpus.rs; here the count alone.
    let stats = ReplayStats::<f32>::new(8).unwrap();
    let good = checkpoint::to_bytes(&stats).unwrap();
    assert_eq!(*good.last().unwrap(), 0, "since_rebuild is the last field");
    for (count, ok) in [(7u64, true), (8, false), (u64::MAX, false)] {
        let mut b = good[..good.len() - 1].to_vec();
        b.extend(postcard::to_allocvec(&count).unwrap());
        reheader(&mut b);
        assert_eq!(checkpoint::from_bytes::<ReplayStats<f32>>(&b).is_ok(), ok, "{count}");
    }
}
