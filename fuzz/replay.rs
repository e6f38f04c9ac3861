//! The stable replay of the fuzz corpora, shared by the `tests/fuzz_corpus.rs` of rrs-std,
//! rrs-capi and rrs-sim (each includes this file with `#[path]`; it is no part of the fuzz
//! crate): every input of a target, a seed or a reproducer of a finding, goes through the
//! target's entry function. See README.md.
use std::path::{Path, PathBuf};

/// Which files of `corpus/<target>/` a replay takes (`regressions/<target>/` it takes whole).
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Corpus {
    /// Every file: the committed seeds and whatever local fuzzing added.
    All,
    /// The committed seeds only (`seed-*`).
    Seeds,
}

/// The fuzz folder of the repository, beside the crate that includes this file.
pub fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz")
}

/// `corpus/<target>/`, created, for a seed writer (an ignored test) to write in; `None` unless
/// `RRS_FUZZ_WRITE_SEEDS` is set, so that a writer run by accident writes nothing.
pub fn seed_dir(target: &str) -> Option<PathBuf> {
    std::env::var_os("RRS_FUZZ_WRITE_SEEDS")?;
    let dir = fuzz_dir().join("corpus").join(target);
    std::fs::create_dir_all(&dir).unwrap();
    Some(dir)
}

/// The inputs of `target` that `corpus` says, and its regressions, sorted; at least 3.
pub fn inputs(target: &str, corpus: Corpus) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for dir in ["corpus", "regressions"] {
        let Ok(entries) = std::fs::read_dir(fuzz_dir().join(dir).join(target)) else { continue };
        files.extend(entries.map(|e| e.unwrap().path()).filter(|p| {
            p.is_file()
                && (dir == "regressions"
                    || corpus == Corpus::All
                    || p.file_name().unwrap().to_string_lossy().starts_with("seed-"))
        }));
    }
    files.sort();
    assert!(files.len() >= 3, "fuzz/corpus/{target}: seeds missing");
    files
}

/// Feeds each of [`inputs`] to `run` (a target's entry function), naming it first.
pub fn replay(target: &str, corpus: Corpus, run: fn(&[u8])) {
    for file in inputs(target, corpus) {
        eprintln!("replaying {}", file.display());
        run(&std::fs::read(&file).unwrap());
    }
}
