//! The rrs-sim targets link MuJoCo's shared library; rrs-sim's own build script gives only its
//! own binaries the rpath to it, so this one gives it to the fuzz targets (the directory that
//! the root's .cargo/config.toml names, as `bash scripts/setup` made it).
fn main() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if let Some(dir) = std::env::var_os("MUJOCO_DYNAMIC_LINK_DIR") {
        println!("cargo::rustc-link-arg=-Wl,-rpath,{}", dir.to_string_lossy());
    }
}
