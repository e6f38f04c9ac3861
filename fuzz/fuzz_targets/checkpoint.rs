//! libFuzzer target: see `entries/checkpoint.rs`.
#![no_main]

#[path = "../entries/checkpoint.rs"]
mod entry;

libfuzzer_sys::fuzz_target!(|data: &[u8]| entry::run(data));
