//! libFuzzer target: see `entries/sim_config.rs`.
#![no_main]

#[path = "../entries/sim_config.rs"]
mod entry;

libfuzzer_sys::fuzz_target!(|data: &[u8]| entry::run(data));
