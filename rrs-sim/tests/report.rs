//! `rrs-sim report` on a synthetic sweep folder that this test writes (run records, metrics CSVs
//! with train's columns, summaries), with figures chosen so that the expected table cells,
//! stars and improvements can be computed here by hand.
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use rrs_sim::sweep::exec::RunRecord;
use rrs_sim::sweep::plan::Plan;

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

fn write_sweep(dir: &Path) {
    let plan = Plan::parse(PLAN).unwrap();
    for run in plan.runs().unwrap() {
        let rd = dir.join("runs").join(&run.id);
        RunRecord { train: vec!["unused".into()], run: run.clone() }.save(&rd).unwrap();
        let (task, shaping) = (run.get("task").unwrap(), run.get("shaping").unwrap());
        let seed: usize = run.get("seed").unwrap().parse().unwrap();
        let (top, wall) = best(task, shaping, seed);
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
    // Header in the paper's order; the best mean of a row in bold; stars only where earned.
    assert!(md.contains("| task | none | rrs:1 | rrs:auto |"), "{md}");
    for (task, key) in [("Hopper", "hopper"), ("HalfCheetah", "halfcheetah")] {
        let r = row(task);
        assert!(r.contains(&format!("| {} |", cell(key, "none"))), "{r}");
        assert!(r.contains(&format!("| {} |", cell(key, "rrs:1"))), "{r}");
        let auto = format!("**{}** \\*", cell(key, "rrs:auto"));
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
    assert!(md.contains("| Hopper | 10.0 ± 0.0 | 10.5 ± 0.0 | 11.0 ± 0.0 |"), "{md}");
    assert!(md.contains("| overhead (wall clock) | – | +5.0% | +10.0% |"), "{md}");
    // The paper's TD3 claim beside ours.
    assert!(
        md.contains(&format!(
            "| improvement of rrs:auto (td3, clean rewards) | +15.5% | {} |",
            imp("rrs:auto")
        )),
        "{md}"
    );
    assert!(md.contains("not in this sweep"), "the DDPG and SAC claims: {md}");

    for stem in
        ["td3-steps-3000-learning-curves", "td3-steps-3000-alpha", "td3-steps-3000-reward-std"]
    {
        let png = std::fs::read(out.join("plots").join(format!("{stem}.png"))).unwrap();
        assert!(png.starts_with(b"\x89PNG\r\n\x1a\n") && png.len() > 10_000, "{stem}.png");
        let svg = std::fs::read_to_string(out.join("plots").join(format!("{stem}.svg"))).unwrap();
        assert!(
            svg.contains("<svg") && svg.contains("Hopper") && svg.contains("HalfCheetah"),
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
        String::from_utf8_lossy(&o.stderr).contains("none of the 18 runs"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = run(&["--include-partial"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("18 in the tables"), "{md}");
    let _ = std::fs::remove_dir_all(&d);
}
