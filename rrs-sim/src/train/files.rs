//! The files a run writes into its folder, their names, the metrics CSV's columns, and the
//! atomic write they share.
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

/// The run's configuration, written when it starts (TOML; [`super::TrainConfig::to_toml`]).
pub const CONFIG: &str = "config.toml";
/// The same configuration in binary form, read by `--resume`.
pub const CONFIG_BIN: &str = "config.bin";
/// One row per evaluation.
pub const METRICS_CSV: &str = "metrics.csv";
/// The latest checkpoint.
pub const CHECKPOINT: &str = "checkpoint.bin";
/// Written when the run is complete.
pub const SUMMARY: &str = "summary.toml";

/// The columns of the metrics CSV, in order. The first six are those of every earlier version
/// (readers look columns up by name; older files simply lack the later ones). An empty cell is a
/// value that does not exist at that row (alpha of a variant without one; the buffer and batch
/// figures at step 0; SAC's temperature for the other learners).
///
/// * `step`, `eval_mean`, `eval_std`: the evaluation (mean and population std of the returns).
/// * `alpha`: RRS's alpha; `reward_std`: std of the last `--reward-std-window` training rewards;
///   `wall_s`: wall-clock seconds of the run so far.
/// * `mean_D`, `max_D`, `min_D`, `std_D`: the replay buffer's reward statistics (raw, or noisy,
///   rewards; population std).
/// * `batch_mean`, `batch_std`: mean and population std of the last update's shaped rewards.
/// * `q_mean`: the last update's batch mean of `Q(s, a)` (first critic); `critic_loss`: its mean
///   squared error against the target (mean of both critics); `actor_loss`: the latest policy
///   loss (see `algo::UpdateStats`).
/// * `temperature`: SAC's entropy temperature.
/// * `rbar`: the reward-centering estimate subtracted by `rc:simple`, `rc:value` (empty for
///   the other variants).
/// * `eval_s`: seconds this evaluation took.
pub const METRICS_COLUMNS: [&str; 18] = [
    "step",
    "eval_mean",
    "eval_std",
    "alpha",
    "reward_std",
    "wall_s",
    "mean_D",
    "max_D",
    "min_D",
    "std_D",
    "batch_mean",
    "batch_std",
    "q_mean",
    "critic_loss",
    "actor_loss",
    "temperature",
    "rbar",
    "eval_s",
];

/// The header line of the metrics CSV (without its newline).
pub fn metrics_header() -> String {
    METRICS_COLUMNS.join(",")
}

/// An I/O error as a message naming the path.
pub(crate) fn io_err(path: &Path) -> impl Fn(std::io::Error) -> String + '_ {
    move |e| format!("cannot write {}: {e}", path.display())
}

/// Writes `text` to `path` through a temporary file beside it and a rename, so that a reader
/// sees the old file or the new one, never half. The temporary file's name is unique to this
/// host, process and write (`.NAME.HOST.PID.N.tmp`), so that two writers of one file (on one
/// machine or on two that share the folder) never write into each other's temporary file.
pub(crate) fn write_atomic(path: &Path, text: &[u8]) -> Result<(), String> {
    static COUNT: AtomicU64 = AtomicU64::new(0);
    let name = path.file_name().map_or("file".into(), |n| n.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(
        ".{name}.{}.{}.{}.tmp",
        super::lock::host_name(),
        std::process::id(),
        COUNT.fetch_add(1, Ordering::Relaxed)
    ));
    // On a full disk the write fails part way: the partial file goes, not to hold the space.
    std::fs::write(&tmp, text).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io_err(&tmp)(e)
    })?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io_err(path)(e)
    })
}

/// Whether `name` is a temporary file of [`write_atomic`] or of rrs-std's checkpoint `save`
/// (`.NAME.HOST.PID.N.tmp`, `.NAME.tmp-PID`) of one of the run's files.
pub(crate) fn is_temporary(name: &str) -> bool {
    [CONFIG, CONFIG_BIN, METRICS_CSV, CHECKPOINT, SUMMARY].iter().any(|f| {
        name.strip_prefix('.').and_then(|n| n.strip_prefix(f)).is_some_and(|rest| {
            (rest.starts_with('.') && rest.ends_with(".tmp")) || rest.starts_with(".tmp-")
        })
    })
}

/// Removes the temporary files that killed writers left in the run folder `dir` (the caller
/// is its one writer, so none is in use); returns how many.
pub(crate) fn remove_temporaries(dir: &Path) -> usize {
    let Ok(entries) = std::fs::read_dir(dir) else { return 0 };
    entries
        .filter_map(Result::ok)
        .filter(|e| is_temporary(&e.file_name().to_string_lossy()))
        .filter(|e| std::fs::remove_file(e.path()).is_ok())
        .count()
}

/// The rows of a metrics CSV `text` that a resumed run keeps: the complete rows (as many cells
/// as the header, ended by a newline) of the evaluations at or before `last` (the checkpoint's
/// last evaluation), in increasing step order, each step once. A process killed, or stopped by
/// a full disk, after its checkpoint may have written rows past it, the last one cut short.
pub fn kept_metrics_rows(text: &str, last: Option<u64>) -> String {
    let mut kept = format!("{}\n", metrics_header());
    let mut previous: Option<u64> = None;
    let complete = text.rfind('\n').map_or("", |end| &text[..end]);
    for line in complete.lines().skip(1) {
        if line.split(',').count() != METRICS_COLUMNS.len() {
            continue;
        }
        let Some(step) = line.split(',').next().and_then(|s| s.parse::<u64>().ok()) else {
            continue;
        };
        if last.is_some_and(|l| step <= l) && previous.is_none_or(|p| step > p) {
            kept.push_str(line);
            kept.push('\n');
            previous = Some(step);
        }
    }
    kept
}
