//! libFuzzer target: see `entries/cli.rs`.
#![no_main]

#[path = "../entries/cli.rs"]
mod entry;

libfuzzer_sys::fuzz_target!(|data: &[u8]| entry::run(data));
