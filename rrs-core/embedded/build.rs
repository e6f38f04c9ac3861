//! Puts the memory map of the board that the target is emulated on (memory/TARGET.x) where
//! cortex-m-rt's link.x finds it, as `memory.x`; links the (Arm) examples with defmt's `defmt.x`.
use std::path::PathBuf;

fn main() {
    let target = std::env::var("TARGET").expect("cargo sets TARGET");
    let src = PathBuf::from(format!("memory/{target}.x"));
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    let map =
        std::fs::read(&src).unwrap_or_else(|e| panic!("no memory map {}: {e}", src.display()));
    std::fs::write(out.join("memory.x"), map).expect("write memory.x");
    println!("cargo::rustc-link-search={}", out.display());
    println!("cargo::rerun-if-changed={}", src.display());
    // The examples log with defmt (Arm only): its linker script keeps the interned strings.
    if std::env::var("CARGO_CFG_TARGET_ARCH").is_ok_and(|a| a == "arm") {
        println!("cargo::rustc-link-arg-examples=-Tdefmt.x");
    }
    println!("cargo::rerun-if-changed=build.rs");
}
