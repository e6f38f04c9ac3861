//! Prints the size in bytes of the shaper's running state (`State`: statistics and alpha rule)
//! and of the whole `Shaper` (with its `Config`) for each type, on the target, over semihosting.
#![no_std]
#![no_main]

use core::mem::size_of;

use rrs_core::fixed::types::{I16F16, I32F32};
use rrs_core::{RunningStats, Shaper, State};
use rrs_embedded::{entry, exit, hprintln};

#[entry]
fn main() -> ! {
    hprintln!(
        "State<I16F16> {} bytes, Shaper<I16F16> {} bytes",
        size_of::<State<I16F16, RunningStats<I16F16>>>(),
        size_of::<Shaper<I16F16>>()
    );
    hprintln!(
        "State<I32F32> {} bytes, Shaper<I32F32> {} bytes",
        size_of::<State<I32F32, RunningStats<I32F32>>>(),
        size_of::<Shaper<I32F32>>()
    );
    hprintln!(
        "State<f32> {} bytes, Shaper<f32> {} bytes",
        size_of::<State<f32, RunningStats<f32>>>(),
        size_of::<Shaper<f32>>()
    );
    exit(true)
}
