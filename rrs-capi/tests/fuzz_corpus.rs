//! The C API's fuzz corpus replayed on stable through the fuzz target's own entry function
//! (`fuzz/entries/capi.rs`): every seed, and every crash fuzzing found (`fuzz/regressions/`),
//! stays a test of `cargo test`. See fuzz/README.md.

#[path = "../../fuzz/entries/capi.rs"]
mod capi_entry;
#[path = "../../fuzz/replay.rs"]
#[allow(dead_code)] // Each replay test uses part of it.
mod replay;

use replay::{Corpus, replay, seed_dir};

#[test]
fn capi_corpus_and_regressions_replay() {
    replay("capi", Corpus::All, capi_entry::run);
}

/// Writes the seeds: `RRS_FUZZ_WRITE_SEEDS=1 cargo test -p rrs-capi --test fuzz_corpus --
/// --ignored`. The call encoding is `fuzz/entries/capi.rs`'s: state pointer choice, output
/// pointer choice, reward (4 bytes), opcode, arguments.
#[test]
#[ignore = "writes fuzz/corpus/capi"]
fn write_capi_seeds() {
    use rrs_capi::*;
    let Some(dir) = seed_dir("capi") else { return };
    // init: scale max, adaptive, window 3, default activation, alpha 1, [0.5, 1], eps default.
    let config = [0u8, 1, 0, 3, 0, 2, 1, 2, 0];
    let call = |op: u8, reward: u32, args: &[u8]| {
        let mut c = vec![0, 0];
        c.extend(reward.to_le_bytes());
        c.push(op);
        c.extend(args);
        c
    };
    let mut ops = Vec::new();
    for r in [1.5f32, -2.0, 4.0, 0.25, 3.0] {
        ops.extend(call(3, r.to_bits(), &[])); // step
    }
    ops.extend(call(2, 10.0f32.to_bits(), &[])); // shape
    let mut batch = vec![3u8];
    for r in [0.5f32, -1.0, 8.0] {
        batch.extend(r.to_bits().to_le_bytes());
    }
    ops.extend(call(4, 2, &batch)); // batch outside the state
    ops.extend(call(5, 0, &[])); // alpha
    ops.extend(call(6, 0, &[])); // count
    let f32_seed: Vec<u8> = [&[2u8][..], &config, &ops].concat();
    std::fs::write(dir.join("seed-f32-steps"), &f32_seed).unwrap();
    let mut q16_ops = Vec::new();
    for raw in [65536i32, -131072, 262144, 16384] {
        q16_ops.extend(call(3, raw as u32, &[]));
    }
    q16_ops.extend(call(4, 2, &batch));
    q16_ops.extend(call(7, 0, &[])); // reset
    q16_ops.extend(call(1, 65536, &[])); // observe
    std::fs::write(dir.join("seed-q16-steps"), [&[3u8][..], &config, &q16_ops].concat()).unwrap();
    // A real state's memory after three steps, as raw bytes, then calls on it.
    #[repr(C, align(16))]
    struct Mem([u8; RRS_STATE_SIZE]);
    let mut m = Mem([0; RRS_STATE_SIZE]);
    let p = m.0.as_mut_ptr().cast();
    let mut c = RrsConfig {
        scale: 0,
        alpha_mode: 0,
        window: 0,
        activation: 0,
        alpha: 0.0,
        alpha_min: 0.0,
        alpha_max: 0.0,
        eps: 0.0,
    };
    let mut y = 0.0f32;
    // SAFETY: aligned state memory of RRS_STATE_SIZE bytes; valid configuration and outputs.
    unsafe {
        assert_eq!(rrs_config_default(&mut c), RRS_OK);
        c.window = 2;
        assert_eq!(rrs_f32_init(p, RRS_STATE_SIZE, &c), RRS_OK);
        for r in [1.0f32, 5.0, -3.0] {
            assert_eq!(rrs_f32_step(p, r, &mut y), RRS_OK);
        }
    }
    let mut raw = vec![0u8];
    raw.extend(m.0);
    raw.extend(call(3, 2.0f32.to_bits(), &[]));
    raw.extend(call(8, 0x5a_00 | 60, &[])); // damage a byte, then step again
    raw.extend(call(3, 2.0f32.to_bits(), &[]));
    std::fs::write(dir.join("seed-f32-raw-state"), raw).unwrap();
    // Bad pointers: NULL state, misaligned state, NULL output, output inside the state.
    let mut bad = vec![2u8];
    bad.extend(config);
    bad.extend([6, 0, 0, 0, 128, 63, 3]); // NULL state
    bad.extend([7, 0, 0, 0, 128, 63, 3]); // misaligned state
    bad.extend([0, 6, 0, 0, 128, 63, 3]); // NULL output
    bad.extend([0, 7, 0, 0, 128, 63, 3]); // output inside the state
    bad.extend([5, 0, 0, 0, 0, 0, 0]); // init in 0 bytes of other memory
    bad.extend(config);
    bad.push(40);
    std::fs::write(dir.join("seed-bad-pointers"), bad).unwrap();
}
