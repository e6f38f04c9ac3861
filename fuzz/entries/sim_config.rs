//! Fuzz entry of rrs-sim's text loaders of a run: `config.toml` ([`TrainConfig::from_toml`],
//! what `report` and the tests read) and `summary.toml` (read by `sweep --status` and
//! `report`); shared by `fuzz_targets/sim_config.rs` (libFuzzer) and rrs-sim's
//! `tests/fuzz_corpus.rs` (stable replay).
//!
//! Property: a value or an error with a message, never a panic; a configuration that
//! [`TrainConfig::validate`] accepts has its shaping arm, writes to TOML and to `config.bin`
//! and reads back equal; a summary writes to TOML.
use rrs_sim::train::{Summary, TrainConfig};
use rrs_std::checkpoint;

/// Runs one input; panics when the property is broken.
pub fn run(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match TrainConfig::from_toml(text) {
        Ok(config) => match config.validate() {
            Ok(()) => valid(&config),
            Err(e) => assert!(!e.is_empty(), "an empty message for {config:?}"),
        },
        Err(e) => assert!(!e.is_empty()),
    }
    if let Ok(summary) = toml::from_str::<Summary>(text) {
        let _ = summary.to_toml();
    }
}

fn valid(config: &TrainConfig) {
    config.task_name().expect("a valid configuration names a task");
    config.arm().expect("a valid configuration has its arm");
    // A seed above i64::MAX has no TOML form: an error, not a panic.
    if let Ok(text) = config.to_toml() {
        let again = TrainConfig::from_toml(&text).expect("a written config.toml reads");
        assert_eq!(&again, config, "config.toml round trip of {text}");
    }
    let bin = checkpoint::to_bytes(config).expect("a configuration encodes");
    let again: TrainConfig = checkpoint::from_bytes(&bin).expect("a written config.bin loads");
    assert_eq!(&again, config, "config.bin round trip");
}
