//! Which build made a run: the git commit the binary was built from (embedded by build.rs when
//! git could tell) and a fingerprint of the binary's bytes, read once per process from
//! [`std::env::current_exe`]. Recorded in `config.toml` (`[build]`, the process that started
//! the run) and `summary.toml` (the process that finished it, and every distinct binary that
//! worked on the run).
use std::sync::OnceLock;

use serde::{Deserialize, Serialize};

/// The build of a process.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Build {
    /// `git rev-parse HEAD` at build time, or `unknown` (no git, or not a checkout).
    pub git_commit: String,
    /// Whether the checkout had changes not committed (`git status --porcelain` not empty);
    /// false when unknown.
    pub git_dirty: bool,
    /// FNV-1a 64 of the running binary's bytes, 16 hex digits, or `unknown` when it could not be
    /// read. A fingerprint (two different builds almost surely differ), not a security hash.
    pub binary_hash: String,
}

/// FNV-1a, 64 bits (the `fnv` crate's hasher): a hash that stays the same across Rust versions
/// and platforms, unlike `std`'s `DefaultHasher`. The build fingerprint and the sweeps' run ids.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h = fnv::FnvHasher::default();
    std::hash::Hasher::write(&mut h, bytes);
    std::hash::Hasher::finish(&h)
}

/// The CPU model of this machine (`model name` of `/proc/cpuinfo`), or `unknown`. gemm picks
/// its kernels (AVX2, AVX-512) by the CPU at run time, so results are bit-identical only per
/// CPU type: the summary records it beside the build.
pub fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines().find_map(|l| {
                let (key, value) = l.split_once(':')?;
                (key.trim() == "model name").then(|| value.trim().to_string())
            })
        })
        .unwrap_or_else(|| "unknown".into())
}

/// This process's build (computed once).
pub fn current() -> &'static Build {
    static BUILD: OnceLock<Build> = OnceLock::new();
    BUILD.get_or_init(|| Build {
        // `option_env!`: a build without build.rs's git step (another build script in a shared
        // target folder, or a packaged source) still compiles, as `unknown`.
        git_commit: option_env!("RRS_SIM_GIT_COMMIT").unwrap_or("unknown").to_owned(),
        git_dirty: option_env!("RRS_SIM_GIT_DIRTY") == Some("true"),
        binary_hash: std::env::current_exe()
            .and_then(std::fs::read)
            .map_or_else(|_| "unknown".to_owned(), |b| format!("{:016x}", fnv1a64(&b))),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a64_matches_the_published_test_vectors() {
        // From the FNV reference (Fowler, Noll, Vo): "" and "a".
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn the_build_is_known() {
        let b = current();
        assert_eq!(b.binary_hash.len(), 16, "{b:?}");
        assert!(b.git_commit == "unknown" || b.git_commit.len() == 40, "{b:?}");
    }
}
