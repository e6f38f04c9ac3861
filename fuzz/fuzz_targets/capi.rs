//! libFuzzer target: see `entries/capi.rs`.
#![no_main]

#[path = "../entries/capi.rs"]
mod entry;

libfuzzer_sys::fuzz_target!(|data: &[u8]| entry::run(data));
