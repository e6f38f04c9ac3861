//! Fuzz entry of the `rrs` command line (`rrs shape`, `rrs stats`): shared by
//! `fuzz_targets/cli.rs` (libFuzzer) and rrs-std's `tests/fuzz_corpus.rs` (stable replay).
//!
//! Input: the first line holds the arguments after `rrs`, split at spaces (`shape --type f32`);
//! the rest is the reward stream. Property: clap's parse and the command end in `Ok` or in an
//! error with a message, never a panic; a successful `shape` prints one well-formed row per
//! line with a finite shaped value and alpha, and a failed one names the line it stopped at
//! after printing the rows before it; `stats` prints a header and one finite row.

use clap::Parser;
use rrs_std::cli::{self, Cli, Command};

/// Runs one input; panics when the property is broken.
pub fn run(data: &[u8]) {
    let split = data.iter().position(|&b| b == b'\n').unwrap_or(data.len());
    let Ok(args) = std::str::from_utf8(&data[..split]) else { return };
    let stream = data.get(split + 1..).unwrap_or(&[]);
    let argv = std::iter::once("rrs").chain(args.split(' ').filter(|a| !a.is_empty()));
    let Ok(parsed) = Cli::try_parse_from(argv) else { return };
    let mut input = stream;
    let mut out = Vec::new();
    let result = match &parsed.command {
        Command::Shape(a) => cli::shape(a, &mut input, &mut out),
        Command::Stats(_) => cli::stats(&mut input, &mut out),
    };
    let text = String::from_utf8(out).expect("the output is UTF-8");
    let rows: Vec<&str> = text.lines().collect();
    match (&parsed.command, result) {
        (Command::Shape(a), result) => {
            let header = usize::from(!a.no_header);
            if header == 1 && !rows.is_empty() {
                assert_eq!(rows[0], "step,reward,shaped,alpha");
            }
            for (i, row) in rows.iter().skip(header).enumerate() {
                let f: Vec<&str> = row.split(',').collect();
                assert_eq!(f.len(), 4, "row {row:?}");
                assert_eq!(f[0], (i + 1).to_string(), "step numbers count lines");
                for v in &f[1..] {
                    let x: f64 = v.parse().unwrap_or_else(|_| panic!("field {v:?} of {row:?}"));
                    assert!(x.is_finite(), "row {row:?}");
                }
                assert!(f[3].parse::<f64>().unwrap() > 0.0, "alpha > 0 in {row:?}");
            }
            let lines = stream.split(|&b| b == b'\n').count()
                - usize::from(stream.is_empty() || stream.ends_with(b"\n"));
            match result {
                Ok(()) => assert_eq!(rows.len(), header + lines, "one row per line"),
                Err(e) => {
                    let msg = format!("{e:#}");
                    assert!(!msg.is_empty());
                    if let Some(n) = msg.strip_prefix("line ").and_then(|m| m.split(':').next()) {
                        let n: usize = n.parse().expect("a line number");
                        assert_eq!(rows.len().saturating_sub(header), n - 1, "{msg}");
                    }
                }
            }
        }
        (Command::Stats(_), Ok(())) => {
            assert_eq!(rows.len(), 2);
            assert_eq!(rows[0], "count,mean,std,min,max");
            for v in rows[1].split(',') {
                assert!(v.parse::<f64>().is_ok_and(f64::is_finite), "stats row {:?}", rows[1]);
            }
        }
        (Command::Stats(_), Err(e)) => {
            assert!(rows.is_empty() && !format!("{e:#}").is_empty());
        }
    }
}
