//! libFuzzer target: see `entries/sim_checkpoint.rs`.
#![no_main]

#[path = "../entries/sim_checkpoint.rs"]
mod entry;

libfuzzer_sys::fuzz_target!(|data: &[u8]| entry::run(data));
