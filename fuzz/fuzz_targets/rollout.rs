//! libFuzzer target: see `entries/rollout.rs`.
#![no_main]

#[path = "../entries/rollout.rs"]
mod entry;

libfuzzer_sys::fuzz_target!(|data: &[u8]| entry::run(data));
