//! Regression tests of the faults that fuzzing rrs-sim's loaders (fuzz/README.md) and the
//! crash and full-disk harnesses found, each failing before its fix.
use std::path::PathBuf;

use rrs_sim::algo::{Agent, AlgoName};
use rrs_sim::train::{self, RunOptions, Shaping, TrainConfig, TrainState, files};
use rrs_sim::{TaskName, make};
use rrs_std::checkpoint;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rrs-sim-findings-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn tiny() -> TrainConfig {
    let mut c = TrainConfig::new(TaskName::Hopper, AlgoName::Td3);
    c.shaping = Shaping::RrsAuto;
    (c.steps, c.start_steps, c.eval_every, c.eval_episodes) = (120, 40, 60, 1);
    (c.checkpoint_every, c.buffer_size, c.reward_std_window, c.rrs_window) = (50, 500, 20, 20);
    c.hyper.hidden = vec![8];
    c.hyper.batch = 8;
    c
}

fn quiet_stop(at: u64) -> RunOptions {
    RunOptions { quiet: true, stop_after: Some(at), ..RunOptions::default() }
}

/// A checkpoint whose checksum holds but whose learner does not fit its run was resumed: one
/// of other hidden widths went on as another run than its configuration says (silently), one
/// of another observation size panicked at its first action (`forward: input has the wrong
/// length`). Resume checks the loaded state now, and the error names the file.
#[test]
fn a_checkpoint_with_a_learner_of_other_shapes_is_an_error_not_a_panic() {
    let dir = tmp("learner");
    let c = tiny();
    train::start(&c, &dir, &quiet_stop(60)).unwrap();
    let path = dir.join(files::CHECKPOINT);
    let mut st: TrainState = checkpoint::load(&path).unwrap();
    let mut other = c.hyper.clone();
    other.hidden = vec![5];
    st.agent = Agent::new(AlgoName::Td3, &other, 11, 3, 1);
    checkpoint::save(&path, &st).unwrap();
    let e = train::resume(&dir, &RunOptions { quiet: true, ..RunOptions::default() }).unwrap_err();
    assert!(e.contains(&path.display().to_string()), "{e}");
    assert!(e.contains("other hyperparameters"), "{e}");
    // The same learner with its own hyperparameters matching but other layer widths.
    let env = make(TaskName::Hopper).unwrap();
    let (od, ad) = (env.observation_dim(), env.action_dim());
    st.agent = Agent::new(AlgoName::Td3, &c.hyper, od + 1, ad, 1);
    let e = st.check(od, ad).unwrap_err();
    assert!(e.contains("12 observations"), "{e}");
    let _ = std::fs::remove_dir_all(dir);
}

/// A process stopped by a full disk (or killed) while appending a metrics row leaves the row
/// cut short; resume kept such a row when its first cell still read as a step at or before
/// the checkpoint's last evaluation (a cut after `1`, of a row `100,...`), a row that was then
/// wrong and repeated.
#[test]
fn resume_drops_a_metrics_row_cut_short() {
    let dir = tmp("cut-row");
    let c = tiny();
    train::start(&c, &dir, &quiet_stop(70)).unwrap();
    let csv = dir.join(files::METRICS_CSV);
    let before = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(before.lines().count(), 3, "header, steps 0 and 60");
    std::fs::write(&csv, format!("{before}1")).unwrap();
    train::resume(&dir, &quiet_stop(70)).unwrap();
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), before);
    // And a row repeated (a second writer, a copied file) is kept once.
    let row = before.lines().nth(2).unwrap();
    std::fs::write(&csv, format!("{before}{row}\n")).unwrap();
    train::resume(&dir, &quiet_stop(70)).unwrap();
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), before);
    let _ = std::fs::remove_dir_all(dir);
}

/// Length fields of a configuration (`config.toml`, `config.bin`, the flags) asked for any
/// allocation: a reward-std window of 2^64 - 1 panicked (`capacity overflow`) in the run's
/// set-up, a batch or a hidden width of 2^40 aborted allocating. The window reserves at most
/// 2^16 rewards up front now; batch and widths have caps, checked with a message.
#[test]
fn huge_length_fields_of_a_configuration_are_errors_or_grow() {
    let mut c = tiny();
    c.reward_std_window = usize::MAX;
    let st = TrainState::fresh(&c, 11, 3).unwrap();
    assert!(st.recent.capacity() < 1 << 20);
    let mut c = tiny();
    c.hyper.batch = 1 << 40;
    assert!(c.validate().unwrap_err().contains("--batch-size"));
    let mut c = tiny();
    c.hyper.hidden = vec![1 << 40];
    assert!(c.validate().unwrap_err().contains("--hidden"));
    let mut c = tiny();
    c.hyper.hidden = vec![1; 65];
    assert!(c.validate().unwrap_err().contains("--hidden"));
    let mut c = tiny();
    c.hyper.gamma = f32::NAN;
    assert!(c.validate().unwrap_err().contains("finite"));
}

/// Finding 7: a plan of a few hundred bytes whose grid has 8 axes of 40 values asked
/// `Plan::runs` for `Vec::with_capacity(40^8)` and aborted the process (12 such axes overflowed
/// the product). The product is checked now and a grid above `MAX_RUNS` is a clear error.
#[test]
fn a_grid_of_too_many_runs_is_an_error_not_an_abort() {
    use rrs_sim::sweep::plan::{MAX_RUNS, Plan};
    let axis = (0..40).map(|i| i.to_string()).collect::<Vec<_>>().join(", ");
    for axes in [8, 12] {
        let grid: String = (0..axes).map(|a| format!("k{a} = [{axis}]\n")).collect();
        // Parsing expands the grid to check it, so the plan itself is refused.
        let err =
            format!("{:#}", Plan::parse(&format!("name = \"big\"\n[grid]\n{grid}")).unwrap_err());
        assert!(err.contains(&format!("more than {MAX_RUNS} runs")), "{axes} axes: {err}");
    }
    // At the cap itself, still runs: 10^5 = 10 * 10 * 10 * 10 * 10.
    let ten = (0..10).map(|i| i.to_string()).collect::<Vec<_>>().join(", ");
    let grid: String = (0..5).map(|a| format!("k{a} = [{ten}]\n")).collect();
    let plan = Plan::parse(&format!("name = \"cap\"\n[grid]\n{grid}")).unwrap();
    assert_eq!(plan.runs().unwrap().len(), MAX_RUNS);
}
