//! Footprint and instruction-count firmware: the shaper in `f32` with the rational (exp/log-free) activation. Feeds [`FOOTPRINT_STEPS`] rewards
//! from an LCG through `step` (never inlined, so its calls can be found in a QEMU execution
//! trace) and exits. `fp-base` is the same program without the shaper: the difference of their
//! `arm-none-eabi-size` figures is the shaper's cost.
#![no_std]
#![no_main]

use core::hint::black_box;

use rrs_core::{Activation, Config, Shaper};
use rrs_embedded::{FOOTPRINT_STEPS, entry, exit, lcg};

/// The shaper's type here.
type Rrs = Shaper<f32>;

/// One stream step: observe the reward, then shape it (0 on an error, which cannot happen here).
#[inline(never)]
fn step(shaper: &mut Rrs, r: f32) -> f32 {
    shaper.observe(r).and_then(|()| shaper.shape(r)).unwrap_or(0.0)
}

#[entry]
fn main() -> ! {
    let mut seed = black_box(1u32);
    let mut acc = 0i32;
    // The paper's adaptive alpha in [0.5, 1], with a window of 100 steps so that the counted
    // run includes alpha updates.
    let Ok(mut shaper) = Rrs::new(
        Config::new().with_adaptive_alpha(100, 0.5, 1.0).with_activation(Activation::Rational),
    ) else {
        exit(false)
    };
    for _ in 0..FOOTPRINT_STEPS {
        // Rewards in [-8, 8), from the same I16F16 bits as in fp-base.
        let bits = (lcg(&mut seed) as i32) >> 12;
        acc ^= step(&mut shaper, bits as f32 * (1.0 / 65536.0)).to_bits() as i32;
    }
    black_box(acc);
    black_box(&shaper);
    exit(true)
}
