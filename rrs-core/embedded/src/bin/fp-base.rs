//! Footprint and instruction-count firmware: the baseline, without the shaper. Feeds [`FOOTPRINT_STEPS`] rewards
//! from an LCG through `step` (never inlined, so its calls can be found in a QEMU execution
//! trace) and exits. `fp-base` is the same program without the shaper: the difference of their
//! `arm-none-eabi-size` figures is the shaper's cost.
#![no_std]
#![no_main]

use core::hint::black_box;

use rrs_embedded::{FOOTPRINT_STEPS, entry, exit, lcg};

/// Stands in for the shaper: returns the reward unchanged.
#[inline(never)]
fn step(r: i32) -> i32 {
    black_box(r)
}

#[entry]
fn main() -> ! {
    let mut seed = black_box(1u32);
    let mut acc = 0i32;
    for _ in 0..FOOTPRINT_STEPS {
        // Rewards in [-8, 8) as I16F16 bits.
        let r = (lcg(&mut seed) as i32) >> 12;
        acc ^= step(r);
    }
    black_box(acc);
    exit(true)
}
