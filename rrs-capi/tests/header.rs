//! The checked-in header `include/rrs.h` must be what cbindgen makes of `src/lib.rs` now.
//! `RRS_BLESS=1 cargo test -p rrs-capi --test header` rewrites it.

use std::path::Path;

#[test]
fn header_is_current() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_config(config)
        .with_src(dir.join("src/lib.rs"))
        .generate()
        .expect("cbindgen parses src/lib.rs")
        .write(&mut generated);
    let path = dir.join("include/rrs.h");
    if std::env::var_os("RRS_BLESS").is_some() {
        std::fs::write(&path, &generated).expect("write include/rrs.h");
        return;
    }
    let current = std::fs::read(&path).unwrap_or_default();
    assert!(
        current == generated,
        "include/rrs.h is stale: regenerate it with `RRS_BLESS=1 cargo test -p rrs-capi --test header`"
    );
}
