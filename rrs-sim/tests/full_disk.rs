//! Full disks and read-only folders (issue 17): checkpoint, metrics and report writes on a full
//! filesystem (a small tmpfs this test mounts, as root) and in a read-only one (the tmpfs
//! remounted read-only). Each must end with a clear error naming the path, leave the previous
//! checkpoint intact and loadable, and a resume once there is room again must end exactly as a
//! run that never failed.
//!
//! The full disk is a tmpfs filled by a filler file to within `room` bytes of its size, for a
//! sweep of `room` values from nothing to more than a checkpoint: each value makes a different
//! write of the resumed run fail first (the metrics file it rewrites, a metrics row, a
//! checkpoint). The test needs root (to mount); without it, it says so and does nothing.
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use rrs_sim::TaskName;
use rrs_sim::algo::AlgoName;
use rrs_sim::train::{self, Outcome, RunOptions, Shaping, TrainConfig, files};

mod common;
use common::{checkpoint_state, curve, learner_bytes, summary};

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rrs-sim-disk-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn quiet() -> RunOptions {
    RunOptions { quiet: true, ..RunOptions::default() }
}

fn config() -> TrainConfig {
    let mut c = TrainConfig::new(TaskName::Hopper, AlgoName::Td3);
    c.shaping = Shaping::RrsAuto;
    c.reward_noise = 0.01;
    (c.steps, c.start_steps, c.eval_every, c.eval_episodes) = (1500, 300, 50, 1);
    (c.checkpoint_every, c.buffer_size, c.reward_std_window, c.rrs_window) = (250, 3000, 100, 200);
    c.hyper.hidden = vec![16, 16];
    c.hyper.batch = 16;
    c
}

/// A tmpfs mounted for the test; unmounted when dropped.
struct Tmpfs(PathBuf);

impl Tmpfs {
    /// Mounts a tmpfs of `size` (e.g. `8m`) on a new folder; `None`, with the reason printed,
    /// when this process may not mount.
    fn mount(name: &str, size: &str) -> Option<Self> {
        let uid = std::fs::read_to_string("/proc/self/status").ok().and_then(|s| {
            s.lines().find_map(|l| l.strip_prefix("Uid:")?.split_whitespace().next()?.parse().ok())
        });
        if uid != Some(0u32) {
            eprintln!("SKIPPED: the full-disk test mounts a tmpfs and needs root (uid {uid:?})");
            return None;
        }
        let dir = tmp(name);
        std::fs::create_dir_all(&dir).unwrap();
        let out = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(&dir)
            .output()
            .unwrap();
        if !out.status.success() {
            eprintln!(
                "SKIPPED: root, but mounting a tmpfs is not permitted here: {}",
                String::from_utf8_lossy(&out.stderr).trim()
            );
            return None;
        }
        Some(Self(dir))
    }

    fn remount(&self, mode: &str) {
        let ok = Command::new("mount")
            .args(["-o", &format!("remount,{mode}")])
            .arg(&self.0)
            .status()
            .unwrap();
        assert!(ok.success(), "remount {mode}");
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
        let _ = std::fs::remove_dir(&self.0);
    }
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
}

/// Fills the filesystem of `dir` with `dir/filler` to within about `room` bytes; returns its
/// path.
fn fill(dir: &Path, room: u64) -> PathBuf {
    let path = dir.join("filler");
    let mut f = std::fs::File::create(&path).unwrap();
    let chunk = vec![0xa5u8; 64 << 10];
    let mut len = 0u64;
    loop {
        match f.write(&chunk) {
            Ok(0) | Err(_) => break,
            Ok(n) => len += n as u64,
        }
    }
    f.set_len(len.saturating_sub(room)).unwrap();
    f.sync_all().unwrap();
    path
}

/// The checkpoint in `dir` loads and passes resume's check; its step.
fn loadable(dir: &Path) -> u64 {
    let st = checkpoint_state(dir);
    st.check(11, 3).unwrap();
    st.step
}

/// Resumes `dir` to the end and compares it with the uninterrupted run `whole`.
fn resume_matches(dir: &Path, whole: &Path) {
    let out = train::resume(dir, &quiet()).unwrap_or_else(|e| panic!("resume with room: {e}"));
    assert!(matches!(out, Outcome::Finished(_)));
    assert_eq!(curve(dir), curve(whole), "metrics after the fault");
    assert_eq!(summary(dir), summary(whole), "summary after the fault");
    let learner = |d| learner_bytes(&checkpoint_state(d));
    assert!(learner(dir) == learner(whole), "final state after the fault");
}

/// The uninterrupted run, and a copy of the same run stopped with a checkpoint at step 300 or
/// a little after.
fn reference(c: &TrainConfig, name: &str) -> (PathBuf, PathBuf, u64) {
    let whole = tmp(&format!("{name}-whole"));
    train::start(c, &whole, &quiet()).unwrap();
    let base = tmp(&format!("{name}-base"));
    let stop = RunOptions { stop_after: Some(300), ..quiet() };
    let Outcome::Stopped(at) = train::start(c, &base, &stop).unwrap() else {
        panic!("did not stop")
    };
    (whole, base, at)
}

#[test]
fn a_full_disk_is_a_clear_error_the_checkpoint_survives_and_resume_works_with_room() {
    let Some(fs) = Tmpfs::mount("full", "4m") else { return };
    let (whole, base, base_step) = reference(&config(), "full");
    let (mut faults, mut failed_checkpoints, mut failed_metrics) = (0, 0, 0);
    let rooms = [0u64, 2, 4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128, 192, 256].map(|k| k << 10);
    for room in rooms {
        let dir = fs.0.join("run");
        let _ = std::fs::remove_dir_all(&dir);
        copy_dir(&base, &dir);
        let before = std::fs::read(dir.join(files::CHECKPOINT)).unwrap();
        let filler = fill(&fs.0, room);
        match train::resume(&dir, &quiet()) {
            Err(e) => {
                faults += 1;
                eprintln!("room {room} B: {e}");
                assert!(e.contains("No space left on device"), "room {room}: {e}");
                assert!(e.contains(&dir.display().to_string()), "no path in: {e}");
                if e.contains("cannot write the checkpoint") {
                    failed_checkpoints += 1;
                    assert!(e.contains(files::CHECKPOINT) && e.contains("--resume"), "{e}");
                } else if e.contains(files::METRICS_CSV) {
                    failed_metrics += 1;
                }
                // The previous checkpoint, or a later one that was written in full.
                let step = loadable(&dir);
                let now = std::fs::read(dir.join(files::CHECKPOINT)).unwrap();
                assert!(now == before || step > base_step, "room {room}: checkpoint changed");
            }
            Ok(out) => eprintln!("room {room} B: no fault ({out:?})"),
        }
        std::fs::remove_file(filler).unwrap();
        resume_matches(&dir, &whole);
        // Nothing is left over but the run's files (a partial temporary file would hold the
        // space the disk lacked).
        let names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with('.'))
            .collect();
        assert!(names.is_empty(), "left over: {names:?}");
    }
    // The disk fills while the run goes on (another process takes the space): the next write
    // that needs a new page fails, here a metrics row (one every 10 steps, a page's worth in
    // about 200 steps) before the first checkpoint (after step 1200).
    for d in [whole, base] {
        let _ = std::fs::remove_dir_all(d);
    }
    let mut c = config();
    (c.eval_every, c.checkpoint_every) = (10, 1200);
    let (whole, base, _) = reference(&c, "full-rows");
    let mut failed_rows = 0;
    for rows in [40, 50, 60, 70] {
        let dir = fs.0.join("run");
        let _ = std::fs::remove_dir_all(&dir);
        copy_dir(&base, &dir);
        let run = std::thread::spawn({
            let dir = dir.clone();
            move || train::resume(&dir, &quiet())
        });
        let csv = dir.join(files::METRICS_CSV);
        let t = std::time::Instant::now();
        while std::fs::read_to_string(&csv).map_or(0, |s| s.lines().count()) < rows
            && !run.is_finished()
            && t.elapsed().as_secs() < 60
        {
            std::thread::sleep(std::time::Duration::from_micros(300));
        }
        let filler = fill(&fs.0, 0);
        match run.join().unwrap() {
            Err(e) => {
                faults += 1;
                eprintln!("filled after {rows} rows: {e}");
                assert!(e.contains("No space left on device"), "{e}");
                assert!(e.contains(&dir.display().to_string()), "no path in: {e}");
                if e.contains("cannot write the checkpoint") {
                    failed_checkpoints += 1;
                } else if e.contains(&format!("{}:", csv.display())) {
                    failed_rows += 1;
                }
                loadable(&dir);
            }
            Ok(out) => eprintln!("filled after {rows} rows: no fault ({out:?})"),
        }
        std::fs::remove_file(filler).unwrap();
        resume_matches(&dir, &whole);
    }
    for d in [whole, base] {
        let _ = std::fs::remove_dir_all(d);
    }
    eprintln!(
        "full disk: {faults} faults injected ({failed_checkpoints} checkpoint writes, \
         {failed_metrics} rewrites of the metrics file, {failed_rows} metrics rows), every \
         resume equal to the uninterrupted run"
    );
    assert!(failed_checkpoints >= 1 && failed_metrics >= 1, "a kind of write never failed");
    assert!(failed_rows >= 1, "no metrics row was refused");
}

#[test]
fn a_read_only_folder_is_a_clear_error_and_resume_works_once_writable() {
    let Some(fs) = Tmpfs::mount("ro", "8m") else { return };
    let (whole, base, _) = reference(&config(), "ro");
    let dir = fs.0.join("run");
    copy_dir(&base, &dir);
    let before = std::fs::read(dir.join(files::CHECKPOINT)).unwrap();
    fs.remount("ro");
    let d = dir.to_str().unwrap();
    // The library: the first write (the metrics file that resume rewrites) fails.
    let e = train::resume(&dir, &quiet()).unwrap_err();
    assert!(e.contains("Read-only file system") && e.contains(d), "{e}");
    // The command line: its lock, first.
    let out = Command::new(env!("CARGO_BIN_EXE_rrs-sim"))
        .args(["train", "--resume", d, "--quiet"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("Read-only file system") && err.contains(&format!("{d}/run.lock")),
        "{err}"
    );
    // A new run in the read-only folder.
    let new = fs.0.join("new");
    let e = train::start(&config(), &new, &quiet()).unwrap_err();
    assert!(e.contains("Read-only file system") && e.contains(new.to_str().unwrap()), "{e}");
    assert_eq!(std::fs::read(dir.join(files::CHECKPOINT)).unwrap(), before);
    loadable(&dir);
    fs.remount("rw");
    resume_matches(&dir, &whole);
    drop(fs);
    for d in [whole, base] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// A sweep folder of 2 tasks x 2 arms x 2 seeds with metrics and summaries written here (what
/// `rrs-sim report` reads), in the normal temporary folder.
fn synthetic_sweep() -> PathBuf {
    use rrs_sim::sweep::exec::RunRecord;
    use rrs_sim::sweep::layout::Manifest;
    use rrs_sim::sweep::plan::Plan;
    let dir = tmp("sweep");
    let plan = "name = \"disk\"\n[grid]\ntask = [\"hopper\", \"ant\"]\nalgo = [\"td3\"]\n\
                shaping = [\"none\", \"rrs:auto\"]\nseed = [0, 1]\n";
    let runs = Plan::parse(plan).unwrap().runs().unwrap();
    for (i, run) in runs.iter().enumerate() {
        let rd = dir.join("runs").join(&run.id);
        RunRecord { train: vec!["unused".into()], run: run.clone() }.save(&rd).unwrap();
        let mut csv = String::from("step,eval_mean,eval_std,alpha,reward_std,wall_s\n");
        for step in [0u64, 1000, 2000] {
            let alpha = if run.get("shaping") == Some("rrs:auto") { "0.9" } else { "" };
            csv += &format!("{step},{},1.0,{alpha},0.5,{}\n", (step as f64) * 0.1 + i as f64, step);
        }
        std::fs::write(rd.join("metrics.csv"), csv).unwrap();
        std::fs::write(rd.join("config.bin"), "x").unwrap();
        let best = 200.0 + i as f64;
        std::fs::write(
            rd.join("summary.toml"),
            format!("best_eval_mean = {best:?}\nwall_s = 60.0\nlearn_steps_per_s = 100.0\n"),
        )
        .unwrap();
    }
    Manifest { name: "disk".into(), train: vec!["unused".into()], runs }.save(&dir).unwrap();
    dir
}

fn report(sweep: &Path, out: &Path) -> (bool, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_rrs-sim"))
        .args(["report", sweep.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    (o.status.success(), String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn report_writes_on_a_full_disk_and_in_a_read_only_folder_are_clear_errors() {
    let Some(fs) = Tmpfs::mount("report", "2m") else { return };
    let sweep = synthetic_sweep();
    let elsewhere = tmp("report-ok");
    let (ok, err) = report(&sweep, &elsewhere);
    assert!(ok, "{err}");
    let out = fs.0.join("report");
    // Full: from no room at all to room for some of the figures.
    let mut faults = 0;
    for room in [0u64, 8, 32, 64, 128].map(|k| k << 10) {
        let _ = std::fs::remove_dir_all(&out);
        let filler = fill(&fs.0, room);
        let (ok, err) = report(&sweep, &out);
        eprintln!("report, room {room} B: {}", err.trim());
        if !ok {
            faults += 1;
            assert!(err.contains("No space left on device"), "{err}");
            assert!(err.contains(&out.display().to_string()), "no path in: {err}");
        }
        std::fs::remove_file(filler).unwrap();
    }
    assert!(faults >= 3, "only {faults} of the full-disk reports failed");
    // Read-only.
    let _ = std::fs::remove_dir_all(&out);
    fs.remount("ro");
    let (ok, err) = report(&sweep, &out);
    assert!(!ok && err.contains("Read-only file system"), "{err}");
    assert!(err.contains(&out.display().to_string()), "no path in: {err}");
    fs.remount("rw");
    // With room again, the report is the one written elsewhere.
    let (ok, err) = report(&sweep, &out);
    assert!(ok, "{err}");
    let md = |d: &Path| std::fs::read_to_string(d.join("report.md")).unwrap();
    assert_eq!(md(&out), md(&elsewhere));
    eprintln!("report: {faults} full-disk faults and 1 read-only fault, each a clear error");
    drop(fs);
    for d in [sweep, elsewhere] {
        let _ = std::fs::remove_dir_all(d);
    }
}
