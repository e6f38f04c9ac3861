//! `rrs-sim report` on a synthetic sweep folder that this test writes (run records, metrics CSVs
//! with train's columns, summaries), with figures chosen so that the expected table cells,
//! stars and improvements can be computed here by hand.
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use rrs_sim::sweep::exec::RunRecord;
use rrs_sim::sweep::layout::Manifest;
use rrs_sim::sweep::plan::{Flag, Plan, Run};

const PLAN: &str = r#"
name = "synthetic"
[grid]
task = ["hopper", "halfcheetah"]
algo = ["td3"]
shaping = ["none", "rrs:1", "rrs:auto"]
seed = [0, 1, 2]
[fixed]
steps = 3000
"#;

/// The best return of each (task, shaping, seed), and the runtime in seconds.
fn best(task: &str, shaping: &str, seed: usize) -> (f64, f64) {
    let base = if task == "hopper" { [100.0, 110.0, 90.0] } else { [50.0, 60.0, 55.0] };
    let b = base[seed];
    match shaping {
        "none" => (b, 600.0),
        // Barely different from the baseline: no star.
        "rrs:1" => (b + [1.0, -1.0, 0.5][seed], 630.0),
        // Far above it, with the same spread: stars.
        _ => (b * 2.0, 660.0),
    }
}

/// Writes the sweep folder of [`PLAN`]: its manifest, and each run's folder with the figures of
/// [`best`]. Returns the manifest.
fn write_sweep(dir: &Path) -> Manifest {
    let plan = Plan::parse(PLAN).unwrap();
    let runs = plan.runs().unwrap();
    for run in &runs {
        let (task, shaping) = (run.get("task").unwrap(), run.get("shaping").unwrap());
        let seed: usize = run.get("seed").unwrap().parse().unwrap();
        write_run(dir, run, best(task, shaping, seed));
    }
    let manifest = Manifest { name: "synthetic".into(), train: vec!["unused".into()], runs };
    manifest.save(dir).unwrap();
    manifest
}

/// Writes the folder of `run`: its record, a metrics CSV that peaks at `top` and takes `wall`
/// seconds, and its summary.
fn write_run(dir: &Path, run: &Run, (top, wall): (f64, f64)) {
    let rd = dir.join("runs").join(&run.id);
    RunRecord { train: vec!["unused".into()], run: run.clone() }.save(&rd).unwrap();
    let shaping = run.get("shaping").unwrap();
    let seed: usize = run.get("seed").unwrap().parse().unwrap();
    let mut csv = String::from("step,eval_mean,eval_std,alpha,reward_std,wall_s\n");
    // Rises to its best at step 2000, then falls back a little.
    for (step, frac) in [(1000, 0.5), (2000, 1.0), (3000, 0.9)] {
        let alpha = if shaping == "rrs:auto" {
            format!("{}", 1.0 - step as f64 / 6000.0)
        } else {
            String::new()
        };
        let _ = writeln!(
            csv,
            "{step},{},2.0,{alpha},{},{}",
            top * frac,
            0.5 + seed as f64 * 0.1,
            wall * step as f64 / 3000.0
        );
    }
    std::fs::write(rd.join("metrics.csv"), csv).unwrap();
    std::fs::write(rd.join("config.bin"), "x").unwrap();
    std::fs::write(
        rd.join("summary.toml"),
        format!("best_eval_mean = {top:?}\nwall_s = {wall:?}\nlearn_steps_per_s = 100.0\n"),
    )
    .unwrap();
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rrs-report-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn mean_std(xs: &[f64]) -> (f64, f64) {
    let m = xs.iter().sum::<f64>() / xs.len() as f64;
    let v = xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (xs.len() - 1) as f64;
    (m, v.sqrt())
}

#[test]
fn report_has_the_paper_tables_and_the_plots() {
    let d = tmp("tables");
    let sweep = d.join("sweep");
    write_sweep(&sweep);
    let out = d.join("report");
    let o = Command::new(env!("CARGO_BIN_EXE_rrs-sim"))
        .args([
            "report",
            sweep.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--compare-paper",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();

    let row = |task: &str| {
        md.lines()
            .find(|l| l.starts_with(&format!("| {task} |")))
            .unwrap_or_else(|| panic!("no {task} row in\n{md}"))
            .to_string()
    };
    let cell = |task: &str, shaping: &str| {
        let xs: Vec<f64> = (0..3).map(|s| best(task, shaping, s).0).collect();
        let (m, s) = mean_std(&xs);
        format!("{m:.1} ± {s:.1}")
    };
    // Every cell states how many runs it pools.
    let n3 = |c: String| format!("{c} (n=3)");
    // Header in the paper's order; the best mean of a row in bold; stars only where earned.
    assert!(md.contains("| task | none | rrs:1 | rrs:auto |"), "{md}");
    for (task, key) in [("Hopper", "hopper"), ("HalfCheetah", "halfcheetah")] {
        let r = row(task);
        assert!(r.contains(&format!("| {} |", n3(cell(key, "none")))), "{r}");
        assert!(r.contains(&format!("| {} |", n3(cell(key, "rrs:1")))), "{r}");
        let auto = format!("**{}** \\*", cell(key, "rrs:auto"));
        assert!(r.ends_with(" (n=3) |"), "{r}");
        assert!(r.contains(&auto), "{r} lacks {auto}");
    }
    // Improvement: mean over the two tasks of (variant mean / baseline mean - 1).
    let imp = |shaping: &str| {
        let r: Vec<f64> = ["hopper", "halfcheetah"]
            .iter()
            .map(|t| {
                let v: Vec<f64> = (0..3).map(|s| best(t, shaping, s).0).collect();
                let b: Vec<f64> = (0..3).map(|s| best(t, "none", s).0).collect();
                mean_std(&v).0 / mean_std(&b).0 - 1.0
            })
            .collect();
        format!("{:+.1}%", 50.0 * (r[0] + r[1]))
    };
    let improvement = md.lines().find(|l| l.starts_with("| improvement |")).unwrap();
    assert_eq!(
        improvement,
        format!("| improvement | – | {} | {} |", imp("rrs:1"), imp("rrs:auto"))
    );
    // Runtime: minutes, and the overhead of 5% and 10%.
    assert!(
        md.contains("| Hopper | 10.0 ± 0.0 (n=3) | 10.5 ± 0.0 (n=3) | 11.0 ± 0.0 (n=3) |"),
        "{md}"
    );
    assert!(md.contains("Seeds: 0, 1, 2; n = 3 runs in every cell."), "{md}");
    assert!(md.contains("| overhead (wall clock) | – | +5.0% | +10.0% |"), "{md}");
    // The paper's TD3 table (Table 2) beside ours, matched by task and arm, with both
    // improvement rows.
    assert!(
        md.contains(&format!(
            "| Hopper | 3,580 ± 70 | {} | 1,096 ± 78 | 3,358 ± 140 | 3,450 ± 128 | {} | 3,352 ± 142 | {} |",
            n3(cell("hopper", "none")),
            n3(cell("hopper", "rrs:1")),
            n3(cell("hopper", "rrs:auto"))
        )),
        "{md}"
    );
    assert!(
        md.contains(&format!(
            "| improvement | – | – | -2.1% | 0.9%* | 19.5%** | {} | 15.5%*** | {} |",
            imp("rrs:1"),
            imp("rrs:auto")
        )),
        "{md}"
    );
    assert!(md.contains("| Walker2d | 5,147 ± 901 | – |"), "{md}");
    assert!(md.contains("No run of this sweep has this algorithm"), "DDPG and SAC: {md}");
    // The paper's repetitions flagged: noisy SAC RRS(1) = noiseless SAC RRS(1).
    assert!(md.contains("| Hopper | 3,115 ± 860 | 2,870 ± 1,757 | 3,384 ± 36 † |"), "{md}");
    assert!(
        md.contains(
            "- Table 3 (SAC), row Walker, column RRS(auto) (3,631 ± 2,615) is also printed at \
             Table 3 (SAC), row Ant, column RRS(auto)"
        ),
        "{md}"
    );

    // Final return (all 3 evaluations, fewer than k = 5: 0.8 of the best) and the area under
    // the curve (trapezoids over 1000..3000: (0.75 + 0.95) / 2 = 0.85 of the best).
    for (heading, frac) in
        [("### Final return (mean of the last 5 evaluations)", 0.8), ("### Area under", 0.85)]
    {
        let table = &md[md.find(heading).unwrap_or_else(|| panic!("{heading}: {md}"))..];
        let hopper = table.lines().find(|l| l.starts_with("| Hopper |")).unwrap();
        let scaled = |shaping: &str| {
            let xs: Vec<f64> = (0..3).map(|s| frac * best("hopper", shaping, s).0).collect();
            let (m, s) = mean_std(&xs);
            format!("{m:.1} ± {s:.1}")
        };
        assert!(hopper.starts_with(&format!("| Hopper | {} (n=3) |", scaled("none"))), "{hopper}");
        assert!(hopper.contains(&format!("**{}** \\*", scaled("rrs:auto"))), "{hopper}");
    }
    // Paired differences of the best returns: rrs:auto - none is +100, +110, +90 on Hopper and
    // +50, +60, +55 on HalfCheetah; with 2 degrees of freedom the t distribution's two-sided
    // p-value is 1 - |t| / sqrt(2 + t^2). Holm over the table's four comparisons (the rrs:1 ones
    // have p > 0.5): the smaller p times 4 for both rrs:auto rows.
    let p2 = |d: [f64; 3]| {
        let (m, s) = mean_std(&d);
        let t = m / (s / 3f64.sqrt());
        1.0 - t.abs() / (2.0 + t * t).sqrt()
    };
    let (ph, pc) = (p2([100.0, 110.0, 90.0]), p2([50.0, 60.0, 55.0]));
    let holm = 4.0 * ph.min(pc);
    assert!(
        md.contains(&format!(
            "| Hopper | rrs:auto | s0: +100.0, s1: +110.0, s2: +90.0 | +100.0 ± 10.0 | {ph:.3} | {holm:.3} |"
        )),
        "{md}"
    );
    // Across tasks: normalized (x - untrained) / (none's mean - untrained), the untrained return
    // being each run's first evaluation (half its best), averaged over the task's 9 runs. The
    // IQM of rrs:auto's 6 best returns drops the lowest and the highest.
    let mut norm: Vec<f64> = Vec::new();
    for t in ["hopper", "halfcheetah"] {
        let all: Vec<f64> = ["none", "rrs:1", "rrs:auto"]
            .iter()
            .flat_map(|v| (0..3).map(move |s| 0.5 * best(t, v, s).0))
            .collect();
        let u = all.iter().sum::<f64>() / 9.0;
        let b = (0..3).map(|s| best(t, "none", s).0).sum::<f64>() / 3.0;
        norm.extend((0..3).map(|s| (best(t, "rrs:auto", s).0 - u) / (b - u)));
    }
    norm.sort_by(f64::total_cmp);
    let iqm = norm[1..5].iter().sum::<f64>() / 4.0;
    // P(rrs:auto > none) is 1 on both tasks, in every resample.
    assert!(
        md.contains(&format!("| rrs:auto | {iqm:.2} [")) && md.contains("| 1.00 [1.00, 1.00] |"),
        "{iqm:.2}: {md}"
    );
    assert!(md.contains("10000 stratified-bootstrap resamples (seed 0)"), "{md}");
    // No diagnostic columns in these CSVs: no such figure.
    assert!(!md.contains("mean-d") && !md.contains("critic-loss"), "{md}");

    for stem in [
        "td3-steps-3000-learning-curves",
        "td3-steps-3000-alpha",
        "td3-steps-3000-reward-std",
        "td3-steps-3000-performance-profiles",
    ] {
        let png = std::fs::read(out.join("plots").join(format!("{stem}.png"))).unwrap();
        assert!(png.starts_with(b"\x89PNG\r\n\x1a\n") && png.len() > 10_000, "{stem}.png");
        let svg = std::fs::read_to_string(out.join("plots").join(format!("{stem}.svg"))).unwrap();
        let panels =
            if stem.ends_with("profiles") { ["best", "AUC"] } else { ["Hopper", "HalfCheetah"] };
        assert!(
            svg.contains("<svg") && svg.contains(panels[0]) && svg.contains(panels[1]),
            "{stem}.svg"
        );
        assert!(md.contains(&format!("plots/{stem}.png")), "{md}");
    }
    let runs = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert_eq!(runs.lines().count(), 1 + 18);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn unfinished_runs_stay_out_unless_asked() {
    let d = tmp("partial");
    let sweep = d.join("sweep");
    write_sweep(&sweep);
    for e in std::fs::read_dir(sweep.join("runs")).unwrap() {
        std::fs::remove_file(e.unwrap().path().join("summary.toml")).unwrap();
    }
    let out = d.join("report");
    let run = |extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_rrs-sim"))
            .args(["report", sweep.to_str().unwrap(), "--out", out.to_str().unwrap()])
            .args(extra)
            .output()
            .unwrap()
    };
    let o = run(&[]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("no complete round")
            && String::from_utf8_lossy(&o.stderr).contains("among the 18 runs"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = run(&["--include-partial"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("18 in the tables"), "{md}");
    let _ = std::fs::remove_dir_all(&d);
}

fn report(sweep: &Path, out: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_rrs-sim"))
        .args(["report", sweep.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap()
}

/// The run of `PLAN` with these task, shaping and seed.
fn run_of<'a>(m: &'a Manifest, task: &str, shaping: &str, seed: &str) -> &'a Run {
    m.runs
        .iter()
        .find(|r| {
            r.get("task") == Some(task)
                && r.get("shaping") == Some(shaping)
                && r.get("seed") == Some(seed)
        })
        .unwrap()
}

/// The cell `mean ± std (n=N)` of the given seeds of (task, shaping), computed here.
fn expected_cell(task: &str, shaping: &str, seeds: &[usize]) -> String {
    let xs: Vec<f64> = seeds.iter().map(|&s| best(task, shaping, s).0).collect();
    let (m, s) = mean_std(&xs);
    format!("{m:.1} ± {s:.1} (n={})", xs.len())
}

/// Issue 19: `report` read every folder under `runs/`, so a run left behind by an earlier plan
/// (here: the same setting and seed under the id that a changed `checkpoint_every` used to
/// give) was pooled with the current one.
#[test]
fn a_run_folder_that_the_manifest_does_not_list_is_ignored() {
    let d = tmp("stale");
    let sweep = d.join("sweep");
    let m = write_sweep(&sweep);
    let mut stale = run_of(&m, "hopper", "none", "0").clone();
    stale.id = "hopper-td3-none-s0-0123abcd".into();
    stale.args.push(Flag { flag: "checkpoint-every".into(), value: Some("500".into()) });
    stale.args.sort();
    write_run(&sweep, &stale, (1000.0, 6000.0));

    let out = d.join("report");
    let o = report(&sweep, &out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let stale_dir = sweep.join("runs").join(&stale.id);
    assert!(err.contains(&format!("ignored {}", stale_dir.display())), "{err}");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains(&format!(
            "Ignored: 1 folder(s) under `runs/` that the manifest does not list: `{}`",
            stale.id
        )),
        "{md}"
    );
    // The numbers are those of the 18 listed runs alone.
    assert!(md.contains("Seeds: 0, 1, 2; n = 3 runs in every cell."), "{md}");
    let hopper = md.lines().find(|l| l.starts_with("| Hopper |")).unwrap();
    assert!(
        hopper
            .starts_with(&format!("| Hopper | {} |", expected_cell("hopper", "none", &[0, 1, 2]))),
        "{hopper}"
    );
    assert!(md.contains("| Hopper | 10.0 ± 0.0 (n=3) |"), "{md}");
    let runs = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert_eq!(runs.lines().count(), 1 + 18);
    assert!(!runs.contains(&stale.id), "{runs}");
    let _ = std::fs::remove_dir_all(&d);
}

/// Issue 19: two runs of one setting and seed (here a second copy of a run with an output-only
/// flag added, as a sweep made before ids left those out could hold) are refused, naming both.
#[test]
fn two_runs_of_one_setting_and_seed_are_refused() {
    let d = tmp("dup");
    let sweep = d.join("sweep");
    let mut m = write_sweep(&sweep);
    let first = run_of(&m, "hopper", "rrs:1", "1").clone();
    let mut again = first.clone();
    again.id = "hopper-td3-rrs-1-s1-again".into();
    again.args.push(Flag { flag: "quiet".into(), value: None });
    again.args.sort();
    write_run(&sweep, &again, (500.0, 600.0));
    m.runs.push(again.clone());
    m.save(&sweep).unwrap();

    let out = d.join("report");
    let o = report(&sweep, &out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(err.contains("two runs have the same setting and seed"), "{err}");
    for id in [&first.id, &again.id] {
        assert!(err.contains(&sweep.join("runs").join(id).display().to_string()), "{id}: {err}");
    }
    assert!(!out.join("report.md").exists());
    let _ = std::fs::remove_dir_all(&d);
}

/// A cell that lacks a seed says so with its n, and the seeds line names it.
#[test]
fn a_cell_with_fewer_runs_states_its_n() {
    let d = tmp("n");
    let sweep = d.join("sweep");
    let mut m = write_sweep(&sweep);
    let gone = run_of(&m, "hopper", "rrs:1", "1").id.clone();
    m.runs.retain(|r| r.id != gone);
    m.save(&sweep).unwrap();

    let out = d.join("report");
    let o = report(&sweep, &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let seeds = "Seeds: 0, 1, 2; not every cell has every seed (n in each cell): Hopper rrs:1 \
                 lacks seed 1.";
    assert!(md.contains(seeds), "{md}");
    let want = format!(
        "| Hopper | {} | {} |",
        expected_cell("hopper", "none", &[0, 1, 2]),
        expected_cell("hopper", "rrs:1", &[0, 2])
    );
    assert!(md.contains(&want), "{want} in\n{md}");
    assert!(
        md.contains(&format!(
            "| HalfCheetah | {} | {} |",
            expected_cell("halfcheetah", "none", &[0, 1, 2]),
            expected_cell("halfcheetah", "rrs:1", &[0, 1, 2])
        )),
        "{md}"
    );
    assert!(
        md.contains("| Hopper | 10.0 ± 0.0 (n=3) | 10.5 ± 0.0 (n=2) | 11.0 ± 0.0 (n=3) |"),
        "{md}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// The diagnostic columns that train logs (any of `DIAGNOSTICS`, in any case) get a figure each,
/// one panel per task; those a CSV lacks get none.
#[test]
fn logged_diagnostics_are_plotted_when_present() {
    let d = tmp("diag");
    let sweep = d.join("sweep");
    write_sweep(&sweep);
    for e in std::fs::read_dir(sweep.join("runs")).unwrap() {
        let csv = e.unwrap().path().join("metrics.csv");
        let text = std::fs::read_to_string(&csv).unwrap();
        let mut out = String::new();
        for (i, line) in text.lines().enumerate() {
            let extra = if i == 0 {
                ",mean_D,critic_loss".to_string()
            } else {
                format!(",{i}.5,{}", 10 - i)
            };
            let _ = writeln!(out, "{line}{extra}");
        }
        std::fs::write(&csv, out).unwrap();
    }
    let out = d.join("report");
    let o = report(&sweep, &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for stem in ["td3-steps-3000-mean-d", "td3-steps-3000-critic-loss"] {
        assert!(md.contains(&format!("plots/{stem}.png")), "{stem}: {md}");
        let svg = std::fs::read_to_string(out.join("plots").join(format!("{stem}.svg"))).unwrap();
        assert!(svg.contains("Hopper") && svg.contains("HalfCheetah"), "{stem}.svg");
    }
    assert!(!md.contains("max-d") && !md.contains("temperature"), "{md}");
    let _ = std::fs::remove_dir_all(&d);
}

/// Issue 15: a sweep stopped in the middle of a round reports the complete rounds only (here
/// seeds 0 and 1: one run of seed 2 has not finished), unless `--include-partial`.
#[test]
fn only_complete_rounds_by_default() {
    let d = tmp("rounds");
    let sweep = d.join("sweep");
    let m = write_sweep(&sweep);
    let unfinished = run_of(&m, "hopper", "none", "2").id.clone();
    std::fs::remove_file(sweep.join("runs").join(&unfinished).join("summary.toml")).unwrap();
    let out = d.join("report");
    let o = report(&sweep, &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("12 in the tables"), "{md}");
    assert!(md.contains("Complete rounds only: seeds 0, 1. Left out: seeds 2"), "{md}");
    // Every cell holds seeds 0 and 1, the finished runs of seed 2 included nowhere.
    let want = format!(
        "| HalfCheetah | {} | {} |",
        expected_cell("halfcheetah", "none", &[0, 1]),
        expected_cell("halfcheetah", "rrs:1", &[0, 1])
    );
    assert!(md.contains(&want), "{want} in\n{md}");
    let o = Command::new(env!("CARGO_BIN_EXE_rrs-sim"))
        .args(["report", sweep.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .arg("--include-partial")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("18 in the tables"), "{md}");
    let _ = std::fs::remove_dir_all(&d);
}

/// Issue 14: runs made by different builds are not pooled silently (nor, issue 19, runs on
/// different CPU types).
#[test]
fn a_report_of_mixed_builds_is_refused_unless_allowed() {
    let d = tmp("builds");
    let sweep = d.join("sweep");
    let m = write_sweep(&sweep);
    let other = run_of(&m, "halfcheetah", "rrs:auto", "1").id.clone();
    for r in &m.runs {
        let path = sweep.join("runs").join(&r.id).join("summary.toml");
        let hash = if r.id == other { "00000000000000b2" } else { "00000000000000a1" };
        let cpu = if r.id == other { "CPU with AVX-512" } else { "CPU with AVX2" };
        let mut text = std::fs::read_to_string(&path).unwrap();
        let _ = write!(
            text,
            "git_commit = \"0123456789abcdef0123456789abcdef01234567\"\ngit_dirty = false\n\
             binary_hash = \"{hash}\"\nbinary_hashes = [\"{hash}\"]\ncpu = \"{cpu}\"\n"
        );
        std::fs::write(&path, text).unwrap();
    }
    let out = d.join("report");
    let o = report(&sweep, &out);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("2 different builds"), "{err}");
    assert!(err.contains("0123456789ab (00000000000000a1): 17 runs"), "{err}");
    assert!(err.contains("0123456789ab (00000000000000b2): 1 runs"), "{err}");
    let o = Command::new(env!("CARGO_BIN_EXE_rrs-sim"))
        .args(["report", sweep.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .arg("--allow-mixed-builds")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("**Mixed builds**"), "{md}");
    // Issue 19: and of CPU types (gemm's kernels differ), on stderr and in the report.
    let err = String::from_utf8_lossy(&o.stderr);
    let cpus = "CPU with AVX-512: 1 runs; CPU with AVX2: 17 runs";
    assert!(err.contains("several CPU types") && err.contains(cpus), "{err}");
    assert!(
        md.contains(&format!(
            "**Mixed CPU types** (results are bit-identical only per CPU type): {cpus}"
        )),
        "{md}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// Issue 19: a run whose attempts ran on two CPU types (requeued onto another node) makes the
/// report warn, although every summary names the same CPU (the one that finished it).
#[test]
fn a_run_that_moved_between_cpu_types_is_a_mixed_run() {
    let d = tmp("moved");
    let sweep = d.join("sweep");
    let m = write_sweep(&sweep);
    let moved = run_of(&m, "hopper", "none", "0").id.clone();
    for r in &m.runs {
        let dir = sweep.join("runs").join(&r.id);
        let path = dir.join("summary.toml");
        let mut text = std::fs::read_to_string(&path).unwrap();
        text.push_str("cpu = \"CPU with AVX2\"\n");
        std::fs::write(&path, text).unwrap();
        let first = if r.id == moved { "CPU with AVX-512" } else { "CPU with AVX2" };
        std::fs::write(
            dir.join("attempts.tsv"),
            format!(
                "unix_time\thost\tcpu\tslurm_task\tslurm_restarts\n1\tn1\t{first}\t5_0\t0\n\
                 2\tn2\tCPU with AVX2\t5_0\t1\n"
            ),
        )
        .unwrap();
    }
    let out = d.join("report");
    let o = report(&sweep, &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    let cpus = "CPU with AVX-512 + CPU with AVX2: 1 runs; CPU with AVX2: 17 runs";
    assert!(err.contains("several CPU types") && err.contains(cpus), "{err}");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("**Mixed CPU types**") && md.contains(cpus), "{md}");
    // Without the moved run's first attempt, nothing is mixed.
    let dir = sweep.join("runs").join(&moved);
    std::fs::write(
        dir.join("attempts.tsv"),
        "unix_time\thost\tcpu\tslurm_task\tslurm_restarts\n2\tn2\tCPU with AVX2\t5_0\t1\n",
    )
    .unwrap();
    let o = report(&sweep, &out);
    assert!(o.status.success());
    assert!(!String::from_utf8_lossy(&o.stderr).contains("several CPU types"));
    let _ = std::fs::remove_dir_all(&d);
}
