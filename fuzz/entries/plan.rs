//! Fuzz entry of sweep plans (`rrs-sim sweep PLAN.toml`): [`Plan::parse`] (TOML, its checks,
//! and the grid's expansion), then [`Plan::runs`] and, for the first runs,
//! [`check_train_flags`] (what `train` would say of each run's flags) and the run's command
//! line; shared by `fuzz_targets/plan.rs` (libFuzzer) and rrs-sim's `tests/fuzz_corpus.rs`.
//!
//! Property: a plan or an error with a message, never a panic, an abort or a huge allocation
//! (a grid's product is what its axes' lengths ask for); a parsed plan expands to at least one
//! run, with distinct ids, the same runs each time.
use std::collections::HashSet;

use rrs_sim::sweep::check_train_flags;
use rrs_sim::sweep::plan::Plan;

/// Runs one input; panics when the property is broken.
pub fn run(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let plan = match Plan::parse(text) {
        Ok(plan) => plan,
        Err(e) => {
            assert!(!format!("{e:#}").is_empty());
            return;
        }
    };
    let runs = plan.runs().expect("a parsed plan expands");
    assert!(!runs.is_empty(), "a plan without runs");
    let ids: HashSet<&str> = runs.iter().map(|r| r.id.as_str()).collect();
    assert_eq!(ids.len(), runs.len(), "two runs share an id");
    let again = plan.runs().unwrap();
    assert!(runs.iter().zip(&again).all(|(a, b)| a.id == b.id), "the expansion changed");
    for run in runs.iter().take(16) {
        assert!(!run.argv().is_empty() || run.args.is_empty());
        if let Err(e) = check_train_flags(run) {
            assert!(!format!("{e:#}").is_empty());
        }
    }
}
