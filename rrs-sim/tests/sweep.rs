//! `rrs-sim sweep` with the local executor, end to end through the binary: expansion into run
//! folders, workers, skipping finished runs, retrying failed ones with `--resume`, Ctrl-C.
//!
//! The runs are `tests/fixtures/stand-in-train.sh`, a shell stand-in with `rrs-sim train`'s
//! folder contract (it learns nothing), so that these tests take seconds.
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_rrs-sim")
}

fn stand_in() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/stand-in-train.sh")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rrs-sweep-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn plan(dir: &Path, fixed_extra: &str) -> PathBuf {
    let text = format!(
        "name = \"test\"\ntrain = [\"bash\", {:?}]\n[grid]\ntask = [\"hopper\", \"halfcheetah\"]\n\
         shaping = [\"none\", \"rrs:auto\"]\nseed = [0, 1]\n[fixed]\nsteps = 1000\neval_every = 250\n{fixed_extra}",
        stand_in().display().to_string()
    );
    let p = dir.join("plan.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn sweep(args: &[&str]) -> Output {
    Command::new(bin()).arg("sweep").args(args).stdin(Stdio::null()).output().unwrap()
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

fn run_dirs(out: &Path) -> Vec<PathBuf> {
    let mut v: Vec<_> =
        std::fs::read_dir(out.join("runs")).unwrap().map(|e| e.unwrap().path()).collect();
    v.sort();
    v
}

fn attempts(run: &Path) -> Vec<String> {
    std::fs::read_to_string(run.join("train.log"))
        .unwrap_or_default()
        .lines()
        .filter(|l| l.starts_with("== rrs-sim sweep: attempt"))
        .map(String::from)
        .collect()
}

#[test]
fn runs_every_run_then_skips_them() {
    let d = tmp("skip");
    let p = plan(&d, "");
    let out = d.join("out");
    let o = sweep(&[p.to_str().unwrap(), "--out", out.to_str().unwrap(), "--workers", "2"]);
    assert!(o.status.success(), "{}", text(&o));
    let runs = run_dirs(&out);
    assert_eq!(runs.len(), 8, "2 tasks x 2 variants x 2 seeds");
    for r in &runs {
        assert!(r.join("summary.toml").exists(), "{}: {}", r.display(), text(&o));
        let csv = std::fs::read_to_string(r.join("metrics.csv")).unwrap();
        assert_eq!(csv.lines().count(), 5, "{csv}");
        assert_eq!(attempts(r).len(), 1);
        assert!(attempts(r)[0].contains("\"--out\""), "{:?}", attempts(r));
        // The run's folder name is its id, which the record repeats.
        let record = std::fs::read_to_string(r.join("sweep-run.toml")).unwrap();
        assert!(record.contains(r.file_name().unwrap().to_str().unwrap()));
    }
    // Plain progress lines when stderr is no terminal.
    assert!(text(&o).contains("finished"), "{}", text(&o));
    // Issue 19: each attempt records where it ran (this host, its CPU as /proc says).
    let read = |p: &str| std::fs::read_to_string(p).unwrap();
    let host = read("/proc/sys/kernel/hostname").trim().to_string();
    let cpu = read("/proc/cpuinfo")
        .lines()
        .find_map(|l| {
            l.strip_prefix("model name")?.split_once(':').map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into());
    for r in &runs {
        let a = std::fs::read_to_string(r.join("attempts.tsv")).unwrap();
        let lines: Vec<&str> = a.lines().collect();
        assert_eq!(lines[0], "unix_time\thost\tcpu\tslurm_task\tslurm_restarts", "{a}");
        assert_eq!(lines.len(), 2, "{a}");
        let f: Vec<&str> = lines[1].split('\t').collect();
        assert_eq!(f[1..], [host.as_str(), cpu.as_str(), "-", "-"], "{a}");
    }

    let st = sweep(&["--status", out.to_str().unwrap()]);
    assert!(st.status.success());
    assert!(text(&st).contains("8 runs: 8 finished"), "{}", text(&st));

    // The same command again starts nothing.
    let o = sweep(&[p.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("8 runs in"), "{}", text(&o));
    assert!(text(&o).contains("0 to do"), "{}", text(&o));
    for r in &runs {
        assert_eq!(attempts(r).len(), 1, "{} was started again", r.display());
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_failed_run_is_reported_and_resumed_by_the_next_sweep() {
    let d = tmp("fail");
    let p = plan(&d, "fail_once = true\n");
    let out = d.join("out");
    let o = sweep(&[p.to_str().unwrap(), "--out", out.to_str().unwrap(), "--workers", "3"]);
    assert!(!o.status.success(), "every run fails once: {}", text(&o));
    assert!(text(&o).contains("8 run(s) failed"), "{}", text(&o));
    let st = sweep(&["--status", out.to_str().unwrap()]);
    assert!(text(&st).contains("8 runs: 8 failed"), "{}", text(&st));
    assert!(text(&st).contains("exit status: 3"), "{}", text(&st));

    let o = sweep(&[p.to_str().unwrap(), "--out", out.to_str().unwrap(), "--workers", "3"]);
    assert!(o.status.success(), "{}", text(&o));
    for r in run_dirs(&out) {
        let a = attempts(&r);
        assert_eq!(a.len(), 2, "{a:?}");
        assert!(a[1].contains("\"--resume\""), "{a:?}");
        assert!(!r.join("sweep-failed").exists());
        assert!(r.join("summary.toml").exists());
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn ctrl_c_stops_every_run_and_the_next_sweep_resumes_them() {
    let d = tmp("ctrlc");
    // 8 runs of 4 evaluations, 0.4 s each: about 6.4 s with 2 workers unless stopped.
    let p = plan(&d, "sleep = 0.4\n");
    let out = d.join("out");
    let mut child = Command::new(bin())
        .args(["sweep", p.to_str().unwrap(), "--out", out.to_str().unwrap(), "--workers", "2"])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until two runs have written an evaluation.
    let t0 = Instant::now();
    loop {
        let rows = std::fs::read_dir(out.join("runs"))
            .map(|rd| {
                rd.filter_map(|e| {
                    std::fs::read_to_string(e.unwrap().path().join("metrics.csv")).ok()
                })
                .filter(|csv| csv.lines().count() >= 2)
                .count()
            })
            .unwrap_or(0);
        if rows >= 2 {
            break;
        }
        assert!(t0.elapsed() < Duration::from_secs(30), "no run got going");
        std::thread::sleep(Duration::from_millis(50));
    }
    nix::sys::signal::kill(
        nix::unistd::Pid::from_raw(child.id() as i32),
        nix::sys::signal::Signal::SIGINT,
    )
    .unwrap();
    let stopped_at = Instant::now();
    let status = child.wait().unwrap();
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert!(!status.success(), "{err}");
    assert!(
        stopped_at.elapsed() < Duration::from_secs(5),
        "took {:?} to stop",
        stopped_at.elapsed()
    );
    assert!(err.contains("stopping: SIGINT to 2 training process(es)"), "{err}");
    assert!(err.contains("run the same command again to resume"), "{err}");
    let runs = run_dirs(&out);
    let finished = runs.iter().filter(|r| r.join("summary.toml").exists()).count();
    assert!(finished < 8, "the sweep should have been stopped early: {err}");
    // No stand-in is left running: each stopped at its evaluation, with its own line.
    let stopped = runs
        .iter()
        .filter(|r| {
            std::fs::read_to_string(r.join("train.log"))
                .unwrap_or_default()
                .contains("stopped at step")
        })
        .count();
    assert_eq!(stopped, 2, "{err}");
    for r in &runs {
        assert!(!r.join("sweep-failed").exists(), "an interrupted run is not a failed one");
    }

    let o = sweep(&[p.to_str().unwrap(), "--out", out.to_str().unwrap(), "--workers", "2"]);
    assert!(o.status.success(), "{}", text(&o));
    for r in &runs {
        assert!(r.join("summary.toml").exists());
        let csv = std::fs::read_to_string(r.join("metrics.csv")).unwrap();
        let steps: Vec<&str> = csv.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
        assert_eq!(
            steps,
            ["250", "500", "750", "1000"],
            "{}: no row lost or repeated",
            r.display()
        );
    }
    let resumed =
        runs.iter().filter(|r| attempts(r).last().unwrap().contains("\"--resume\"")).count();
    assert_eq!(resumed, 2, "the two interrupted runs resume");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_bad_plan_is_refused_before_anything_starts() {
    let d = tmp("bad");
    let p = d.join("plan.toml");
    std::fs::write(&p, "name = \"x\"\n[grid]\nseed = [0, 0]\n").unwrap();
    let o = sweep(&[p.to_str().unwrap(), "--out", d.join("out").to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(text(&o).contains("two runs have the id"), "{}", text(&o));
    assert!(!d.join("out").exists());
    let _ = std::fs::remove_dir_all(&d);
}

/// The real `rrs-sim train`, tiny: each run (of tasks whose random-action episodes end within
/// a few dozen steps, so that an episode boundary comes soon after step 300) stops itself early with a checkpoint (train's
/// hidden `--stop-after`, exit status 130), which the sweep counts as interrupted, not failed;
/// the next sweep resumes every run with `--resume` and finishes it.
#[test]
fn real_train_runs_stop_and_resume_through_the_sweep() {
    let d = tmp("real");
    let p = d.join("plan.toml");
    std::fs::write(
        &p,
        "name = \"real\"\n[grid]\ntask = [\"hopper\", \"walker2d\"]\nshaping = [\"none\", \"rrs:auto\"]\n\
         seed = [0]\n[fixed]\nsteps = 600\nstart_steps = 200\neval_every = 200\neval_episodes = 1\n\
         hidden = \"16,16\"\nbatch_size = 16\nbuffer_size = 1000\ncheckpoint_every = 100\nrrs_window = 100\n\
         quiet = true\nstop_after = 300\n",
    )
    .unwrap();
    let out = d.join("out");
    let o = sweep(&[p.to_str().unwrap(), "--out", out.to_str().unwrap(), "--workers", "2"]);
    assert!(!o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("4 interrupted"), "{}", text(&o));
    let st = sweep(&["--status", out.to_str().unwrap()]);
    assert!(text(&st).contains("4 runs: 4 partial"), "{}", text(&st));

    let o = sweep(&[p.to_str().unwrap(), "--out", out.to_str().unwrap(), "--workers", "2"]);
    assert!(o.status.success(), "{}", text(&o));
    for r in run_dirs(&out) {
        let a = attempts(&r);
        assert_eq!(a.len(), 2, "{a:?}");
        assert!(a[1].contains("\"--resume\""), "{a:?}");
        let csv = std::fs::read_to_string(r.join("metrics.csv")).unwrap();
        let steps: Vec<&str> = csv.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
        assert_eq!(steps, ["0", "200", "400", "600"], "{}: {csv}", r.display());
        assert!(r.join("summary.toml").exists());
        // A finished run's checkpoint (its replay buffer) is deleted: the plan does not keep it.
        assert!(!r.join("checkpoint.bin").exists(), "{}", r.display());
    }
    let report = d.join("report");
    let o = Command::new(bin())
        .args(["report", out.to_str().unwrap(), "--out", report.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let md = std::fs::read_to_string(report.join("report.md")).unwrap();
    assert!(
        md.contains("| task | none | rrs:auto |")
            && md.contains("| Hopper |")
            && md.contains("| Walker2d |"),
        "{md}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// Issue 19: ids hashed the output-only flags too, so a changed `checkpoint_every` started
/// every run again under a new id. Now a failed run resumes in its folder after such a change,
/// and a finished one stays finished; no folder is added, and the new flag reaches the record.
#[test]
fn output_only_flag_changes_continue_the_same_runs() {
    let d = tmp("output-only");
    let out = d.join("out");
    let p = plan(&d, "fail_once = true\n");
    let o = sweep(&[p.to_str().unwrap(), "--out", out.to_str().unwrap(), "--workers", "2"]);
    assert!(text(&o).contains("8 run(s) failed"), "{}", text(&o));
    let runs = run_dirs(&out);
    assert_eq!(runs.len(), 8);

    let p = plan(&d, "fail_once = true\ncheckpoint_every = 100\n");
    let o = sweep(&[p.to_str().unwrap(), "--out", out.to_str().unwrap(), "--workers", "2"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("8 runs in"), "{}", text(&o));
    assert_eq!(run_dirs(&out), runs, "no new run folder");
    for r in &runs {
        let a = attempts(r);
        assert_eq!(a.len(), 2, "{a:?}");
        assert!(a[1].contains("\"--resume\""), "{a:?}");
        assert!(r.join("summary.toml").exists());
        let record = std::fs::read_to_string(r.join("sweep-run.toml")).unwrap();
        assert!(record.contains("checkpoint-every"), "{record}");
    }

    let p = plan(&d, "fail_once = true\ncheckpoint_every = 200\nquiet = true\nstop_after = 900\n");
    let o = sweep(&[p.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("0 to do"), "{}", text(&o));
    assert_eq!(run_dirs(&out), runs);
    for r in &runs {
        assert_eq!(attempts(r).len(), 2, "{} was started again", r.display());
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// A folder made while ids still hashed the output-only flags keeps its runs: the committed
/// first study (whose plan sets `quiet`), copied, and swept again with its own plan finds all
/// 18 runs finished under their old ids. (Its `train` is replaced by `false`, so that a run
/// wrongly found unfinished fails at once instead of training.)
#[test]
fn the_first_study_folder_keeps_its_old_ids() {
    let study = Path::new(env!("CARGO_MANIFEST_DIR")).join("../results/first-study/sweep");
    let d = tmp("first-study");
    let out = d.join("sweep");
    let cp = Command::new("cp").arg("-r").arg(&study).arg(&out).status().unwrap();
    assert!(cp.success());
    let before = run_dirs(&out);
    assert_eq!(before.len(), 18);
    let plan_text = std::fs::read_to_string(out.join("plan.toml")).unwrap();
    let p = d.join("plan.toml");
    std::fs::write(&p, format!("train = [\"false\"]\n{plan_text}")).unwrap();
    let o = sweep(&[p.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("18 runs in"), "{}", text(&o));
    assert!(text(&o).contains("0 to do"), "{}", text(&o));
    assert_eq!(run_dirs(&out), before, "no new run folder");
    let st = sweep(&["--status", out.to_str().unwrap()]);
    assert!(text(&st).contains("18 runs: 18 finished"), "{}", text(&st));
    let _ = std::fs::remove_dir_all(&d);
}

/// Issue 19: a misspelt value (`rrs:autoo`) or flag (`eval_episodez`) is refused when the sweep
/// is prepared, before any run starts (it used to be found on a compute node after the queue's
/// wait), naming the run.
#[test]
fn invalid_train_flags_are_refused_before_any_run() {
    for (bad, says) in [
        ("shaping = [\"none\", \"rrs:autoo\"]", "rrs:autoo"),
        ("eval_episodez = [3]", "eval-episodez"),
        ("steps = [0]", "steps"),
    ] {
        let dir =
            std::env::temp_dir().join(format!("rrs-sweep-flags-{}-{}", std::process::id(), says));
        let _ = std::fs::remove_dir_all(&dir);
        let plan = format!("name = \"bad\"\n[grid]\ntask = [\"hopper\"]\nseed = [0]\n{bad}\n");
        let plan = rrs_sim::sweep::plan::Plan::parse(&plan).unwrap();
        let err = rrs_sim::sweep::prepare(&plan, "", &dir).unwrap_err().to_string();
        assert!(err.contains(says) && err.contains("run hopper"), "{err}");
        assert!(!dir.join("sweep.toml").exists(), "nothing is written for a bad plan");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// The committed study plans parse, expand to the runs their comments promise, pass train's
/// own checks, and list their runs in rounds of one seed.
#[test]
fn committed_study_plans_are_valid() {
    let plans = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../results/plans");
    for (name, count, per_round) in [
        ("study-2-m1", 90, 18),
        ("study-2-m2", 60, 12),
        ("study-2-pilot", 12, 4),
        ("first-study", 18, 18),
    ] {
        let plan = rrs_sim::sweep::plan::Plan::load(&plans.join(format!("{name}.toml"))).unwrap();
        let runs = plan.runs().unwrap();
        assert_eq!(runs.len(), count, "{name}");
        for run in &runs {
            rrs_sim::sweep::check_train_flags(run).unwrap();
        }
        if name.starts_with("study-2") {
            for (i, run) in runs.iter().enumerate() {
                assert_eq!(run.get("seed"), Some((i / per_round).to_string().as_str()), "{name}");
            }
        }
    }
}

/// The committed sweep folders' manifests list the ids that the plans gave their runs when
/// they were made (by earlier builds): the plans expand to those very ids and order still, so
/// that the studies keep their folders. The first study's ids predate the ids that leave out
/// the output-only flags: its runs are the same computations, in the same order, and keep
/// their ids in their folder (`runs_in_folder`).
#[test]
fn committed_studies_keep_their_run_ids_and_order() {
    let results = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../results");
    for folder in ["study-2/m1", "first-study/sweep"] {
        let dir = results.join(folder);
        let manifest = rrs_sim::sweep::layout::Manifest::load(&dir).unwrap();
        let plan = rrs_sim::sweep::plan::Plan::load(&dir.join("plan.toml")).unwrap();
        let runs = plan.runs().unwrap();
        let keys = |rs: &[rrs_sim::sweep::plan::Run]| -> Vec<String> {
            rs.iter().map(rrs_sim::sweep::plan::Run::result_key).collect()
        };
        assert_eq!(keys(&runs), keys(&manifest.runs), "{folder}");
        let ids = |rs: &[rrs_sim::sweep::plan::Run]| -> Vec<String> {
            rs.iter().map(|r| r.id.clone()).collect()
        };
        if folder.starts_with("study-2") {
            assert_eq!(ids(&runs), ids(&manifest.runs), "{folder}");
        }
        let kept = rrs_sim::sweep::runs_in_folder(&plan, Some(&manifest)).unwrap();
        assert_eq!(ids(&kept), ids(&manifest.runs), "{folder}");
    }
    // The committed plan of study 2 is the folder's.
    let a = std::fs::read_to_string(results.join("plans/study-2-m1.toml")).unwrap();
    let b = std::fs::read_to_string(results.join("study-2/m1/plan.toml")).unwrap();
    assert_eq!(a, b);
}

/// Issue 19: a second sweep into a folder whose runs are running used to start them again (two
/// writers of one folder). Now a sweep of another plan is refused, and one of the same plan
/// leaves the runs that the first is writing to it (their locks): every run has one attempt.
#[test]
fn a_second_sweep_never_writes_a_run_that_the_first_is_writing() {
    let d = tmp("twice");
    let p = plan(&d, "sleep = 0.3\n");
    let out = d.join("out");
    let o = out.to_str().unwrap();
    let mut first = Command::new(bin())
        .args(["sweep", p.to_str().unwrap(), "--out", o, "--workers", "2"])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while !(out.join("runs").exists() && run_dirs(&out).iter().any(|r| r.join("run.lock").exists()))
    {
        assert!(t0.elapsed() < Duration::from_secs(60), "the first sweep did not start");
        std::thread::sleep(Duration::from_millis(20));
    }
    let other = d.join("other.toml");
    std::fs::write(&other, std::fs::read_to_string(&p).unwrap().replace("[0, 1]", "[5, 6]"))
        .unwrap();
    let refused = sweep(&[other.to_str().unwrap(), "--out", o]);
    assert!(!refused.status.success(), "{}", text(&refused));
    assert!(text(&refused).contains("belongs to another plan"), "{}", text(&refused));
    // The same plan: it takes only runs that nobody writes.
    let _same = sweep(&[p.to_str().unwrap(), "--out", o, "--workers", "2"]);
    let _ = first.wait().unwrap();
    let last = sweep(&[p.to_str().unwrap(), "--out", o]);
    assert!(last.status.success(), "{}", text(&last));
    for r in run_dirs(&out) {
        assert!(r.join("summary.toml").exists(), "{}", r.display());
        assert_eq!(attempts(&r).len(), 1, "{}: {:?}", r.display(), attempts(&r));
        assert!(!r.join("run.lock").exists());
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_dry_run_lists_the_runs_and_writes_nothing() {
    let d = tmp("dry");
    let p = plan(&d, "");
    let out = d.join("out");
    let o = sweep(&[p.to_str().unwrap(), "--out", out.to_str().unwrap(), "--dry-run"]);
    assert!(o.status.success(), "{}", text(&o));
    let listed: Vec<String> =
        String::from_utf8_lossy(&o.stdout).lines().map(String::from).collect();
    let plan = rrs_sim::sweep::plan::Plan::load(&p).unwrap();
    let ids: Vec<String> = plan.runs().unwrap().into_iter().map(|r| r.id).collect();
    assert_eq!(listed, ids);
    assert!(!out.exists(), "a dry run made {}", out.display());
    let _ = std::fs::remove_dir_all(&d);
}
