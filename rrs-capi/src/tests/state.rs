//! Damaged, stale or forged state memory is refused by every entry point and never used
//! (issue 17): header and configuration bit flips, out-of-range codes with a valid checksum,
//! another layout, an invalid running alpha.

use super::*;
use crate::config::Codes;
use crate::format::Format;
use crate::state::{Header, check_of, layout, running_offset};

/// Every entry point of format `T` on `m`; the codes returned, and whether `m` stayed as it was.
fn all_entry_points<T: Format>(m: &mut Mem) -> Vec<i32> {
    let p = ptr(m);
    let (mut f, mut q, mut n) = (0.0f32, 0i32, 0u64);
    let (mut fb, mut qb) = ([1.0f32, 2.0], [65536i32, 0]);
    // SAFETY: `p` is aligned state memory of RRS_STATE_SIZE bytes (any contents: the contract
    // under test); the out-pointers and arrays are valid and outside it.
    unsafe {
        if T::MAGIC == f32::MAGIC {
            vec![
                rrs_f32_shape(p, 1.0, &mut f),
                rrs_f32_shape_batch(p, fb.as_mut_ptr(), 2),
                rrs_f32_alpha(p, &mut f),
                rrs_f32_count(p, &mut n),
                rrs_f32_observe(p, 1.0),
                rrs_f32_step(p, 1.0, &mut f),
                rrs_f32_reset(p),
            ]
        } else {
            vec![
                rrs_q16_shape(p, 65536, &mut q),
                rrs_q16_shape_batch(p, qb.as_mut_ptr(), 2),
                rrs_q16_alpha(p, &mut q),
                rrs_q16_count(p, &mut n),
                rrs_q16_observe(p, 65536),
                rrs_q16_step(p, 65536, &mut q),
                rrs_q16_reset(p),
            ]
        }
    }
}

/// A state of format `T` that observed two rewards.
fn observed<T: Format>(c: &RrsConfig) -> Mem {
    let mut m = mem();
    // SAFETY: aligned state memory, valid configuration.
    unsafe {
        if T::MAGIC == f32::MAGIC {
            assert_eq!(rrs_f32_init(ptr(&mut m), RRS_STATE_SIZE, c), RRS_OK);
            assert_eq!(rrs_f32_observe(ptr(&mut m), 1.0), RRS_OK);
            assert_eq!(rrs_f32_observe(ptr(&mut m), -0.5), RRS_OK);
        } else {
            assert_eq!(rrs_q16_init(ptr(&mut m), RRS_STATE_SIZE, c), RRS_OK);
            assert_eq!(rrs_q16_observe(ptr(&mut m), 65536), RRS_OK);
            assert_eq!(rrs_q16_observe(ptr(&mut m), -32768), RRS_OK);
        }
    }
    m
}

/// Asserts that every entry point refuses `m` with `code` and leaves it unchanged.
fn refused<T: Format>(m: &mut Mem, code: i32, what: &str) {
    let before = m.0;
    let codes = all_entry_points::<T>(m);
    assert!(codes.iter().all(|&c| c == code), "{what}: {codes:?}, want {code}");
    assert!(m.0 == before, "{what}: the state memory changed");
}

fn header_and_codes<T: Format>() {
    let base = observed::<T>(&default_config());
    let config_end = size_of::<Header>() + size_of::<Codes>();
    assert_eq!(config_end, running_offset::<T>().min(config_end));
    for byte in 0..config_end {
        for bit in 0..8 {
            let mut m = base.clone();
            m.0[byte] ^= 1 << bit;
            let want = if byte < 4 { RRS_ERR_UNINIT } else { RRS_ERR_CORRUPT };
            refused::<T>(&mut m, want, &format!("byte {byte} bit {bit}"));
        }
    }
}

#[test]
fn any_bit_flip_in_header_or_configuration_is_refused_f32() {
    header_and_codes::<f32>();
}

#[test]
fn any_bit_flip_in_header_or_configuration_is_refused_q16() {
    header_and_codes::<I16F16>();
}

/// Writes `codes` into `m` with a matching checksum: a forgery that only the checks on use catch.
fn forge<T: Format>(m: &mut Mem, codes: &Codes) {
    let w = codes.words();
    let check = check_of(T::MAGIC, layout::<T>(), codes);
    let header = [T::MAGIC, layout::<T>(), check, 0];
    for (i, word) in header.iter().chain(w.iter()).enumerate() {
        m.0[4 * i..][..4].copy_from_slice(&word.to_ne_bytes());
    }
}

fn stored_codes(m: &Mem) -> Codes {
    let w = |i: usize| u32::from_ne_bytes(m.0[16 + 4 * i..][..4].try_into().unwrap());
    Codes {
        scale: w(0),
        alpha_mode: w(1),
        activation: w(2),
        window: w(3),
        alpha: w(4),
        alpha_min: w(5),
        alpha_max: w(6),
        eps: w(7),
    }
}

fn forged_codes<T: Format>() {
    let base = observed::<T>(&default_config());
    let good = stored_codes(&base);
    let mut m = base.clone();
    forge::<T>(&mut m, &good);
    assert_eq!(m.0, base.0, "the forgery reproduces the real state");
    let word = |x: f64| T::from_f64(x).to_word();
    let mut bad = vec![];
    for v in [3, 4, 255, 256, u32::MAX] {
        bad.push(Codes { scale: v, ..good });
        bad.push(Codes { alpha_mode: v, ..good });
        bad.push(Codes { activation: v, ..good });
    }
    bad.push(Codes { activation: RRS_ACTIVATION_DEFAULT, ..good });
    if !T::HAS_EXACT {
        bad.push(Codes { activation: RRS_ACTIVATION_EXACT, ..good });
    }
    bad.push(Codes { window: 0, ..good });
    bad.push(Codes { alpha_mode: RRS_ALPHA_FIXED, ..good });
    for x in [0.0, -1.0, 1e-6, 4096.0] {
        bad.push(Codes { alpha_min: word(x), ..good });
        bad.push(Codes { alpha_max: word(x), alpha: word(x), ..good });
    }
    for x in [0.0, 1.0, 1e-6] {
        bad.push(Codes { eps: word(-x), ..good });
    }
    bad.push(Codes { alpha: word(0.75), ..good });
    bad.push(Codes { eps: word(20000.0), ..good });
    for w in [f32::NAN.to_bits(), f32::INFINITY.to_bits(), 0x8000_0000, u32::MAX] {
        bad.push(Codes { alpha_min: w, ..good });
        bad.push(Codes { eps: w, ..good });
    }
    for codes in bad {
        let mut m = base.clone();
        forge::<T>(&mut m, &codes);
        refused::<T>(&mut m, RRS_ERR_CORRUPT, &format!("{codes:?}"));
    }
}

#[test]
fn forged_out_of_range_codes_are_refused_f32() {
    forged_codes::<f32>();
}

#[test]
fn forged_out_of_range_codes_are_refused_q16() {
    forged_codes::<I16F16>();
}

#[test]
fn another_layout_is_refused() {
    let base = observed::<f32>(&default_config());
    for layout in [layout::<f32>() ^ (1 << 16), layout::<f32>() + 8, 144, 0] {
        let mut m = base.clone();
        m.0[4..8].copy_from_slice(&u32::to_ne_bytes(layout));
        let codes = stored_codes(&m);
        let check = check_of(f32::MAGIC, layout, &codes);
        m.0[8..12].copy_from_slice(&check.to_ne_bytes());
        refused::<f32>(&mut m, RRS_ERR_CORRUPT, &format!("layout {layout:#x}"));
    }
    // A state of the first layout (the tag, then rrs-core's `Shaper`): tag right, rest not.
    let mut m = mem();
    m.0[..4].copy_from_slice(b"RRSf");
    m.0[4..40].fill(0x3f);
    refused::<f32>(&mut m, RRS_ERR_CORRUPT, "version 1");
    // The other format's state.
    let mut q = observed::<I16F16>(&default_config());
    refused::<f32>(&mut q, RRS_ERR_UNINIT, "a Q16.16 state");
}

/// The running alpha's offset in `Slot<T>`.
fn alpha_offset<T: Format>() -> usize {
    core::mem::offset_of!(Slot<T>, alpha)
}

#[test]
fn an_invalid_running_alpha_is_refused() {
    let base =
        observed::<f32>(&RrsConfig { alpha_mode: RRS_ALPHA_FIXED, alpha: 0.5, ..default_config() });
    // The running alpha is the first field of `AlphaState` or one of its others; find it by value.
    let at = (alpha_offset::<f32>()..alpha_offset::<f32>() + 24)
        .step_by(4)
        .find(|&i| base.0[i..i + 4] == 0.5f32.to_ne_bytes())
        .expect("alpha 0.5 stored");
    for bad in [0.0f32, -0.5, f32::NAN, f32::INFINITY, 1e-30, 2000.0] {
        let mut m = base.clone();
        m.0[at..at + 4].copy_from_slice(&bad.to_ne_bytes());
        refused::<f32>(&mut m, RRS_ERR_CORRUPT, &format!("alpha {bad}"));
    }
}
