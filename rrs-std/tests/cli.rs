//! The `rrs` binary, run as a user would.

use std::io::Write;
use std::process::{Command, Output, Stdio};

use rrs_core::{Config, Shaper, Statistics, WindowStats};

fn rrs(args: &[&str], stdin: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rrs"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The child may exit before reading (bad options): a broken pipe is fine then.
    let _ = child.stdin.take().unwrap().write_all(stdin.as_bytes());
    child.wait_with_output().unwrap()
}

fn table(out: &Output) -> Vec<Vec<String>> {
    String::from_utf8(out.stdout.clone())
        .unwrap()
        .lines()
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect()
}

#[test]
fn shape_prints_full_precision_rows_matching_rrs_core() {
    let rewards = [0.3, -1.25, 2.0, 7.5e-3, 4.0, 1.0 / 3.0, -0.1];
    let input: String = rewards.iter().map(|r| format!("{r}\n")).collect();
    let out = rrs(&["shape", "--alpha", "auto", "--window", "3", "--window-stats", "4"], &input);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let rows = table(&out);
    assert_eq!(rows[0], ["step", "reward", "shaped", "alpha"]);
    assert_eq!(rows.len(), rewards.len() + 1);
    let config = Config::<f64>::new().with_adaptive_alpha(3, 0.5, 1.0);
    let mut shaper = Shaper::<f64, WindowStats<f64, 4>>::new(config).unwrap();
    for (i, &r) in rewards.iter().enumerate() {
        let expected = shaper.step(r).unwrap();
        let row = &rows[i + 1];
        assert_eq!(row[0], (i + 1).to_string());
        assert_eq!(row[1].parse::<f64>().unwrap(), r);
        // Full precision: the printed value reads back to the very same f64 (to a few ULPs:
        // the window statistics here and in rrs-core round differently).
        let shaped: f64 = row[2].parse().unwrap();
        assert!(
            (shaped - expected).abs() <= 4.0 * f64::EPSILON * expected.abs(),
            "{shaped} vs {expected}"
        );
        assert_eq!(row[3].parse::<f64>().unwrap(), shaper.alpha());
    }
    // Fixed alpha, all-time statistics: bit-identical to rrs-core's default shaper.
    let out = rrs(&["shape", "--alpha", "0.5", "--no-header"], &input);
    let mut shaper = Shaper::<f64>::new(Config::new().with_fixed_alpha(0.5)).unwrap();
    for (row, &r) in table(&out).iter().zip(&rewards) {
        assert_eq!(row[2].parse::<f64>().unwrap().to_bits(), shaper.step(r).unwrap().to_bits());
        assert_eq!(row[3], "0.5");
    }
}

#[test]
fn shape_in_every_type() {
    let input = "1\n2.5\n-3\n0.125\n";
    for ty in ["f64", "f32", "i16f16", "i32f32"] {
        let out = rrs(&["shape", "--type", ty, "--scale", "max_abs", "--alpha", "1"], input);
        assert!(out.status.success(), "{ty}: {}", String::from_utf8_lossy(&out.stderr));
        let rows = table(&out);
        assert_eq!(rows.len(), 5, "{ty}");
        let shaped: Vec<f64> = rows[1..].iter().map(|r| r[2].parse().unwrap()).collect();
        assert!(shaped.iter().all(|&y| y > 0.0), "{ty}: {shaped:?}");
        // Row 2: stats {1, 2.5}: x = (2.5 - 1.75) / 2.5 = 0.3; f_1(x) = sigmoid(x) softplus(x).
        let x = 0.3f64;
        let expected = (1.0 / (1.0 + (-x).exp())) * x.exp().ln_1p();
        assert!((shaped[1] - expected).abs() < 1e-4, "{ty}: {} vs {expected}", shaped[1]);
    }
    let out = rrs(&["shape", "--type", "i16f16"], "40000\n");
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("line 1: 40000 is out of range for I16F16")
    );
}

#[test]
fn bad_line_stops_after_earlier_lines_were_written() {
    for (bad, why) in
        [("abc", "not a number"), ("NaN", "NaN"), ("inf", "infinite"), ("", "not a number")]
    {
        let input = format!("1.0\n 2.0 \n3\n{bad}\n4.0\n");
        let out = rrs(&["shape", "--alpha", "1"], &input);
        assert!(!out.status.success(), "{bad:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("line 4") && err.contains(why), "{bad:?}: {err}");
        let rows = table(&out);
        assert_eq!(rows.len(), 4, "header and the three good lines: {rows:?}");
        assert_eq!(rows[3][0], "3");
    }
}

#[test]
fn stats_prints_count_mean_std_min_max() {
    let dir = std::env::temp_dir().join(format!("rrs-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("rewards.txt");
    let rewards: Vec<f64> = (0..1000).map(|i| ((i * 7919) % 1009) as f64 * 0.01 - 3.0).collect();
    std::fs::write(&path, rewards.iter().map(|r| format!("{r}\n")).collect::<String>()).unwrap();
    let out = rrs(&["stats", path.to_str().unwrap()], "");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let rows = table(&out);
    assert_eq!(rows[0], ["count", "mean", "std", "min", "max"]);
    let v: Vec<f64> = rows[1].iter().map(|x| x.parse().unwrap()).collect();
    let n = rewards.len() as f64;
    let mean = rewards.iter().sum::<f64>() / n;
    let std = (rewards.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / n).sqrt();
    assert_eq!(v[0], n);
    assert!((v[1] - mean).abs() < 1e-12 && (v[2] - std).abs() < 1e-12, "{v:?} vs {mean} {std}");
    assert_eq!(v[3], rewards.iter().copied().fold(f64::INFINITY, f64::min));
    assert_eq!(v[4], rewards.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    // stdin, a bad line, an empty input, a missing file.
    let out = rrs(&["stats"], "1\n3\n");
    assert_eq!(table(&out)[1], ["2", "2", "1", "1", "3"]);
    let out = rrs(&["stats"], "1\nx\n");
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("line 2"));
    let out = rrs(&["stats"], "");
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("no rewards"));
    let out = rrs(&["stats", dir.join("missing.txt").to_str().unwrap()], "");
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("missing.txt"));
    std::fs::remove_dir_all(&dir).unwrap();
    // The replay statistics agree with `rrs stats` on the same numbers.
    let mut stats = rrs_std::ReplayStats::<f64>::new(2000).unwrap();
    rewards.iter().for_each(|&r| stats.push(r).unwrap());
    assert!((stats.summary().unwrap().mean - v[1]).abs() < 1e-12);
}

#[test]
fn bad_options_are_refused() {
    for args in [
        &["shape", "--alpha", "-1"][..],
        &["shape", "--alpha", "fast"],
        &["shape", "--alpha-min", "2"],
        &["shape", "--window", "0"],
        &["shape", "--window-stats", "0"],
        &["shape", "--scale", "median"],
    ] {
        let out = rrs(args, "1\n");
        assert!(!out.status.success(), "{args:?}");
        assert!(out.stdout.is_empty(), "{args:?}");
    }
}
