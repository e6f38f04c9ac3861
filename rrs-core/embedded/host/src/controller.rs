//! Checks the firmware example's runs (`examples/controller.rs` on the Cortex-M0,
//! `examples/controller.c` through the C API on the Cortex-M4F; `run-controller` runs them):
//! `rrs-embedded-host controller NAME=STATS:LOG[:DEFMT]...`, `STATS` `window` or `all-time`.
//!
//! The host makes the sensor's stream itself (the same formula, in f32 as on the target),
//! decides which samples are faults (NaN, or outside `I16F16`'s range), quantizes the others
//! (round to nearest, ties to even) and computes the f64 reference of the example's shaper
//! (scale max, adaptive alpha w=50 in [0.5, 1], the window of `WINDOW` or all-time statistics)
//! with the accepted range of every shaped value and alpha (`bounds::expect`, the error model
//! of the on-target tests). Every tick must be in the log exactly once, in order: the faults
//! reported as the host predicts and skipped, every other tick with the host's reward bits and
//! a shaped value and alpha within their bounds. With `DEFMT`, the defmt frames (rzCOBS,
//! 0-delimited) must be one per log line, and each shaped tick's frame must carry the tick and
//! the reward, shaped value and alpha as `f32` (the example's `{=u32} {=f32} {=f32} {=f32}`).

use rrs_core::Activation;
use rrs_core::fixed::types::I16F16;

use crate::Kind;
use crate::bounds::expect;
use crate::common::reference::{self, Alpha};
use crate::streams::{Case, Stats};

/// Control periods the example runs (`TICKS` in both examples).
const TICKS: u32 = 300;

/// What the host expects of one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Sample {
    Fault(&'static str),
    Reward(i32),
}

/// The example's sensor, tick by tick (`Sensor::read` in controller.rs, `sensor_read` in
/// controller.c): f32 arithmetic, as on the targets (IEEE single, round to nearest).
fn sensor() -> Vec<f32> {
    let mut lcg = 1u32;
    (0..TICKS)
        .map(|t| {
            lcg = lcg.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let noise = (lcg >> 8) as f32 * (1.0 / 4_194_304.0) - 1.0;
            match t {
                150 => 1.0e6,
                t if t % 97 == 50 => f32::NAN,
                t => noise + t as f32 * (1.0 / 128.0),
            }
        })
        .collect()
}

/// The sample as the firmware should take it: Q16.16 rounded to nearest, ties to even.
fn sample(x: f32) -> Sample {
    if !x.is_finite() {
        return Sample::Fault("nan");
    }
    let scaled = f64::from(x) * 65536.0;
    if !(-2_147_483_648.0..2_147_483_648.0).contains(&scaled) {
        return Sample::Fault("range");
    }
    Sample::Reward(scaled.round_ties_even() as i32)
}

/// One line of the example's log.
#[derive(Debug)]
enum Line {
    Fault(u32, String),
    Shaped { tick: u32, reward: i32, shaped: i32, alpha: i32 },
}

fn parse(log: &str) -> Result<(Vec<Line>, u32), String> {
    let mut lines = Vec::new();
    let mut done = None;
    let hex = |s: &str| u32::from_str_radix(s, 16).map(|v| v as i32).map_err(|e| e.to_string());
    for l in log.lines() {
        let w: Vec<&str> = l.split_whitespace().collect();
        match w[..] {
            ["tick", t, "fault", kind] => {
                lines.push(Line::Fault(t.parse().map_err(|_| l.to_string())?, kind.into()))
            }
            ["tick", t, "reward", r, "shaped", y, "alpha", a] => lines.push(Line::Shaped {
                tick: t.parse().map_err(|_| l.to_string())?,
                reward: hex(r)?,
                shaped: hex(y)?,
                alpha: hex(a)?,
            }),
            ["done", "ticks", n, "faults", f, ..] => {
                done = Some((n.parse::<u32>().map_err(|_| l.to_string())?, f.to_string()))
            }
            ["tick", ..] => return Err(format!("unexpected line {l:?} (an error reported?)")),
            _ => {}
        }
    }
    let (n, faults) = done.ok_or("no `done` line: the loop did not finish")?;
    if n != TICKS {
        return Err(format!("done after {n} ticks, expected {TICKS}"));
    }
    Ok((lines, faults.parse().map_err(|_| "bad fault count")?))
}

/// `(max |error| in LSB, max error / bound)` of one run, or why it failed.
fn check(stats: Stats, log: &str, defmt: Option<&[u8]>) -> Result<(f64, f64), String> {
    let want: Vec<Sample> = sensor().into_iter().map(sample).collect();
    let (lines, faults) = parse(log)?;
    if lines.len() != TICKS as usize {
        return Err(format!("{} tick lines, expected {TICKS}", lines.len()));
    }
    let mut rewards = Vec::new();
    for (t, (line, w)) in lines.iter().zip(&want).enumerate() {
        match (line, w) {
            (Line::Fault(tick, kind), Sample::Fault(k)) if *tick == t as u32 && kind == k => {}
            (Line::Shaped { tick, reward, .. }, Sample::Reward(r))
                if *tick == t as u32 && reward == r =>
            {
                rewards.push(f64::from(*r) / 65536.0);
            }
            _ => return Err(format!("tick {t}: logged {line:?}, expected {w:?}")),
        }
    }
    let want_faults = want.iter().filter(|s| matches!(s, Sample::Fault(_))).count();
    if faults as usize != want_faults {
        return Err(format!("{faults} faults reported, expected {want_faults}"));
    }
    let case = Case {
        name: "controller".into(),
        rewards,
        scale: reference::Scale::Max,
        alpha: Alpha::Adaptive { window: 50, min: 0.5, max: 1.0 },
        stats,
    };
    let e = expect::<I16F16>(Kind::I16F16, 0, &case, Activation::Rational, &mut Vec::new());
    let shaped = lines.iter().filter_map(|l| match *l {
        Line::Shaped { tick, reward, shaped, alpha } => Some((tick, reward, shaped, alpha)),
        Line::Fault(..) => None,
    });
    let (mut max_err, mut ratio) = (0.0f64, 0.0f64);
    for ((tick, _, y, a), &(want, bound, want_alpha, alpha_bound)) in shaped.clone().zip(&e.steps) {
        let (y, a) = (f64::from(y) / 65536.0, f64::from(a) / 65536.0);
        let err = (y - want).abs();
        if err > bound || y <= 0.0 {
            return Err(format!("tick {tick}: shaped {y} vs reference {want} (bound {bound:.3e})"));
        }
        if (a - want_alpha).abs() > alpha_bound + e.unit {
            return Err(format!("tick {tick}: alpha {a} vs reference {want_alpha}"));
        }
        max_err = max_err.max(err / e.unit);
        ratio = ratio.max(err / bound);
    }
    if let Some(bytes) = defmt {
        check_defmt(bytes, lines.len() + 2, shaped)?;
    }
    Ok((max_err, ratio))
}

/// The defmt frames: `frames` in all (the start line, one per tick, the summary), and each
/// shaped tick's payload after the 2-byte format index: tick (u32), reward, shaped value and
/// alpha (f32 of the Q16.16 bits, rounded to nearest), little-endian.
fn check_defmt(
    bytes: &[u8],
    frames: usize,
    shaped: impl Iterator<Item = (u32, i32, i32, i32)>,
) -> Result<(), String> {
    // The encoder writes one separator before its first frame.
    let decoded: Vec<Vec<u8>> = bytes
        .split(|&b| b == 0)
        .filter(|f| !f.is_empty())
        .map(|f| rzcobs::decode(f).map_err(|_| "malformed defmt frame".to_string()))
        .collect::<Result<_, _>>()?;
    if decoded.len() != frames {
        return Err(format!("{} defmt frames, expected {frames}", decoded.len()));
    }
    let f32_of = |bits: i32| (f64::from(bits) / 65536.0) as f32;
    let mut index = None;
    for (tick, r, y, a) in shaped {
        let mut want = tick.to_le_bytes().to_vec();
        for v in [r, y, a] {
            want.extend_from_slice(&f32_of(v).to_le_bytes());
        }
        // Frame 0 is the start line; tick t's frame is t + 1.
        // rzCOBS pads the last group of 7 bytes: the decoder may return up to 6 zeros more.
        let frame = &decoded[tick as usize + 1];
        let (args, pad) = frame.split_at(frame.len().min(2 + want.len()));
        if args.len() != 2 + want.len()
            || args[2..] != want[..]
            || pad.len() > 6
            || pad.iter().any(|&b| b != 0)
        {
            return Err(format!(
                "tick {tick}: defmt frame {frame:02x?}, expected payload {want:02x?}"
            ));
        }
        if *index.get_or_insert([frame[0], frame[1]]) != [frame[0], frame[1]] {
            return Err(format!("tick {tick}: defmt frame of another format string"));
        }
    }
    Ok(())
}

/// Runs the checks of `rrs-embedded-host controller ...`; `Ok(true)` when all passed.
pub fn run(specs: &[String]) -> Result<bool, String> {
    if specs.is_empty() {
        return Err("usage: rrs-embedded-host controller NAME=STATS:LOG[:DEFMT]...".into());
    }
    let mut pass = true;
    for spec in specs {
        let (name, rest) = spec.split_once('=').ok_or_else(|| format!("bad spec {spec}"))?;
        let mut parts = rest.split(':');
        let stats = match parts.next() {
            Some("window") => Stats::Window,
            Some("all-time") => Stats::Running,
            other => return Err(format!("{name}: statistics {other:?}, not window or all-time")),
        };
        let log_path = parts.next().ok_or_else(|| format!("{name}: no log"))?;
        let log = std::fs::read_to_string(log_path).map_err(|e| format!("{log_path}: {e}"))?;
        let defmt = match parts.next() {
            Some(p) => Some(std::fs::read(p).map_err(|e| format!("{p}: {e}"))?),
            None => None,
        };
        match check(stats, &log, defmt.as_deref()) {
            Ok((lsb, ratio)) => println!(
                "ok   controller {name}: {TICKS} ticks, faults reported and skipped, max |err| {lsb:.2} LSB, max err/bound {ratio:.3}{}",
                if defmt.is_some() { ", defmt frames match" } else { "" }
            ),
            Err(e) => {
                pass = false;
                println!("FAIL controller {name}: {e}");
            }
        }
    }
    Ok(pass)
}
