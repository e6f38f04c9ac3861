//! libFuzzer target: see `entries/plan.rs`.
#![no_main]

#[path = "../entries/plan.rs"]
mod entry;

libfuzzer_sys::fuzz_target!(|data: &[u8]| entry::run(data));
