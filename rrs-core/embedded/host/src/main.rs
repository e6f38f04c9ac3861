//! Host half of the on-target tests (`rrs-core/embedded/run-qemu-tests` runs it).
//!
//! `rrs-embedded-host TRACE.csv TARGET=ELF...` builds the reward streams (a seeded generator
//! and the recorded locomotion trace), and for every target and every numeric type: quantizes
//! them to the type, computes the f64 reference of the whole shaper and, from the same error
//! model as rrs-core's own tests (`rrs-core/tests/shaper.rs`, `stream_matches`, with the
//! tolerance table `rrs-core/tests/common/tolerance.rs`), the accepted range of every shaped
//! value. It writes them to `rrs-in.bin`, runs the firmware under QEMU, which checks every value
//! on the target and exits with a pass or fail code, then reads `rrs-out.bin` and checks again
//! on the host: every shaped value and the alpha trajectory. It prints one line per case and
//! closes with `N passed, M failed`; `--report FILE` also writes the accuracy table as markdown.

#[path = "../../../tests/common/mod.rs"]
mod common;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

use common::reference::{self, Alpha};
use common::{quantize, tolerance};
use rrs_core::fixed::types::{I16F16, I32F32};
use rrs_core::{Activation, Real};

/// Mirrors `rrs_embedded::MAGIC` ("RRS1").
const MAGIC: u32 = u32::from_le_bytes(*b"RRS1");
/// Capacity of the firmware's windowed statistics (`qemu-tests.rs`, `WINDOW`).
const WINDOW: usize = 32;
/// A QEMU run that takes longer than this has hung.
const QEMU_TIMEOUT: Duration = Duration::from_secs(600);

/// SplitMix64 (Steele, Lea, Flood 2014): the seeded generator of the synthetic streams.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    /// Standard normal (Box-Muller).
    fn normal(&mut self) -> f64 {
        let u = 1.0 - self.uniform();
        let v = self.uniform();
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// Numeric type and activation under test, as the firmware numbers them.
#[derive(Clone, Copy, Debug)]
enum Kind {
    I16F16,
    I32F32,
    F32Rational,
    F32Exact,
}

impl Kind {
    const ALL: [Kind; 4] = [Kind::I16F16, Kind::I32F32, Kind::F32Rational, Kind::F32Exact];
    fn code(self) -> u32 {
        self as u32
    }
    fn name(self) -> &'static str {
        match self {
            Kind::I16F16 => "I16F16",
            Kind::I32F32 => "I32F32",
            Kind::F32Rational => "f32 rational",
            Kind::F32Exact => "f32 exact",
        }
    }
}

/// The raw encoding of a value of the type (`rrs_embedded::Raw`).
trait Raw: Real {
    fn to_raw(self) -> u64;
    fn from_raw(raw: u64) -> Self;
    /// The largest value `<= x` (`up = false`) or smallest `>= x` (`up = true`), saturating.
    fn round_dir(x: f64, up: bool) -> Self;
}

macro_rules! raw_fixed {
    ($t:ty, $bits:ty) => {
        impl Raw for $t {
            fn to_raw(self) -> u64 {
                self.to_bits() as i64 as u64
            }
            fn from_raw(raw: u64) -> Self {
                <$t>::from_bits(raw as $bits)
            }
            fn round_dir(x: f64, up: bool) -> Self {
                let scaled = x * 2f64.powi(<$t>::FRAC_NBITS as i32);
                let r = if up { scaled.ceil() } else { scaled.floor() };
                <$t>::from_bits(r.clamp(<$bits>::MIN as f64, <$bits>::MAX as f64) as $bits)
            }
        }
    };
}
raw_fixed!(I16F16, i32);
raw_fixed!(I32F32, i64);

impl Raw for f32 {
    fn to_raw(self) -> u64 {
        u64::from(self.to_bits())
    }
    fn from_raw(raw: u64) -> Self {
        f32::from_bits(raw as u32)
    }
    fn round_dir(x: f64, up: bool) -> Self {
        let y = x as f32;
        match (up, f64::from(y) < x, f64::from(y) > x) {
            (true, true, _) => y.next_up(),
            (false, _, true) => y.next_down(),
            _ => y,
        }
    }
}

/// Statistics of the shaper under test.
#[derive(Clone, Copy, Debug)]
enum Stats {
    Running,
    Window,
}

/// One stream and configuration, run in every type.
struct Case {
    name: String,
    rewards: Vec<f64>,
    scale: reference::Scale,
    alpha: Alpha,
    stats: Stats,
}

/// What one type and case expect and accept.
struct Expected {
    kind: Kind,
    case: usize,
    /// Reference shaped value, its accepted error, reference alpha and accepted alpha error.
    steps: Vec<(f64, f64, f64, f64)>,
    /// One unit (LSB or machine epsilon) of the type.
    unit: f64,
    fixed: bool,
}

/// The accepted ranges of one case in `T`, by `stream_matches`' error model: a type whose values
/// and statistics carry `u` of absolute error puts `(2 + |x|) u / scale + u` on `x`, 1.1 times
/// that on `f` (its slope stays below 1.1) plus the activation's error; alpha is off by at most
/// `(max - min) / 4` times the error of `Xi / w`. Unlike the test, which uses the alpha error it
/// sees, this uses the bound of the alpha error, so that the target can check before the host
/// has seen anything.
fn expect<T: Raw>(
    kind: Kind,
    index: usize,
    case: &Case,
    activation: Activation,
    input: &mut Vec<u8>,
) -> Expected {
    let tol = tolerance::of::<T>();
    let rewards: Vec<f64> = case.rewards.iter().map(|&r| quantize::<T>(r)).collect();
    let eps = T::DEFAULT_EPS;
    let alpha = match case.alpha {
        Alpha::Fixed(a) => Alpha::Fixed(quantize::<T>(a)),
        Alpha::Adaptive { window, min, max } => {
            Alpha::Adaptive { window, min: quantize::<T>(min), max: quantize::<T>(max) }
        }
    };
    let window = match case.stats {
        Stats::Running => None,
        Stats::Window => Some(WINDOW),
    };
    let want = reference::stream(&rewards, case.scale, eps.to_f64(), alpha, window);
    let magnitude = rewards.iter().fold(1.0f64, |m, r| m.max(r.abs()));
    let u = if tol.fixed {
        tol.unit
    } else {
        tol.unit * magnitude * 16.0 * (rewards.len() as f64).sqrt()
    };
    let act = if matches!(activation, Activation::Exact) { 8.0 * tol.unit } else { tol.g_rational };

    let (scale, (mode, win, a, b)) = (
        match case.scale {
            reference::Scale::Max => 0u32,
            reference::Scale::MaxAbs => 1,
            reference::Scale::Std => 2,
        },
        match alpha {
            Alpha::Fixed(a) => (0u32, 0u32, a, 0.0),
            Alpha::Adaptive { window, min, max } => (1, window, min, max),
        },
    );
    let stats = match case.stats {
        Stats::Running => 0u32,
        Stats::Window => 1,
    };
    for w in [MAGIC, kind.code(), scale, stats, mode, win, rewards.len() as u32, 0] {
        input.extend_from_slice(&w.to_le_bytes());
    }
    for v in [T::from_f64(a), T::from_f64(b), eps] {
        input.extend_from_slice(&v.to_raw().to_le_bytes());
    }

    let mut steps = Vec::with_capacity(rewards.len());
    let (mut xi_err, mut n, mut da) = (0.0f64, 0u32, 0.0f64);
    for (&r, w) in rewards.iter().zip(&want) {
        if let Alpha::Adaptive { window, min, max } = alpha {
            if w.std > 0.0 {
                xi_err += (u / (w.std * w.std)).min(1.0 / w.std) + tol.unit / w.std;
            }
            n += 1;
            if n == window {
                n = 0;
                da = (max - min) / 4.0 * xi_err / window as f64 + 4.0 * tol.unit + tol.g_rational;
                xi_err = 0.0;
            }
        }
        let a = (w.alpha - da).max(f64::MIN_POSITIVE);
        let dx = (2.0 + w.x.abs()) * u / w.scale + u + w.x.abs() * da / a;
        let bound = 1.1 * dx + act / a + 2.0 * tol.unit * (1.0 + w.shaped) + w.shaped * da / a;
        let lo = T::round_dir(w.shaped - bound, false).max(T::TINY);
        let hi = T::round_dir(w.shaped + bound, true);
        for v in [T::from_f64(r), lo, hi] {
            input.extend_from_slice(&v.to_raw().to_le_bytes());
        }
        steps.push((w.shaped, bound, w.alpha, da));
    }
    Expected { kind, case: index, steps, unit: tol.unit, fixed: tol.fixed }
}

/// The streams: seeded synthetic ones and the recorded locomotion trace.
fn cases(trace: &Path) -> Result<Vec<Case>, String> {
    let text = std::fs::read_to_string(trace)
        .map_err(|e| format!("cannot read {}: {e}", trace.display()))?;
    let (mut cheetah, mut hopper) = (Vec::new(), Vec::new());
    for line in text.lines().filter(|l| !l.starts_with('#') && !l.starts_with("task,")) {
        let cells: Vec<&str> = line.split(',').collect();
        let [task, _, _, reward] = cells[..] else {
            return Err(format!("bad trace line {line:?}"));
        };
        let r: f64 = reward.parse().map_err(|_| format!("bad reward in {line:?}"))?;
        match task {
            "HalfCheetah" => cheetah.push(r),
            "Hopper" => hopper.push(r),
            other => return Err(format!("unknown task {other} in the trace")),
        }
    }
    if cheetah.is_empty() || hopper.is_empty() {
        return Err("the trace needs HalfCheetah and Hopper rewards".into());
    }
    let mut rng = SplitMix64(0x5252_5321);
    let normal: Vec<f64> = (0..2000).map(|_| 0.8 + 0.5 * rng.normal()).collect();
    let negative: Vec<f64> = (0..1000).map(|_| -(2.0 + rng.normal()).abs()).collect();
    // Wide magnitudes, with the edge values of the core's tests mixed in.
    let mut wide: Vec<f64> = (0..600).map(|_| -100.0 + 400.0 * rng.uniform()).collect();
    for (i, e) in [0.0, 1e-6, -1e-6, 1e-3, 123.456, -987.25, 0.0, 1.0, -1.0].into_iter().enumerate()
    {
        wide[37 * i + 5] = e;
    }
    let adaptive = |window| Alpha::Adaptive { window, min: 0.5, max: 1.0 };
    Ok(vec![
        Case {
            name: "seeded normal(0.8, 0.5), adaptive alpha w=100, all-time stats, scale max".into(),
            rewards: normal,
            scale: reference::Scale::Max,
            alpha: adaptive(100),
            stats: Stats::Running,
        },
        Case {
            name: "seeded -|normal(2, 1)|, alpha 0.5, all-time stats, scale max (max <= 0 guard)"
                .into(),
            rewards: negative,
            scale: reference::Scale::Max,
            alpha: Alpha::Fixed(0.5),
            stats: Stats::Running,
        },
        Case {
            name:
                "seeded uniform(-100, 300) + edge values, adaptive w=50, window 32, scale max_abs"
                    .into(),
            rewards: wide,
            scale: reference::Scale::MaxAbs,
            alpha: adaptive(50),
            stats: Stats::Window,
        },
        Case {
            name: format!(
                "HalfCheetah-v5 trace ({} steps), adaptive alpha w=100, all-time stats, scale max",
                cheetah.len()
            ),
            rewards: cheetah,
            scale: reference::Scale::Max,
            alpha: adaptive(100),
            stats: Stats::Running,
        },
        Case {
            name: format!(
                "Hopper-v5 trace ({} steps), alpha 1, window 32, scale std",
                hopper.len()
            ),
            rewards: hopper,
            scale: reference::Scale::Std,
            alpha: Alpha::Fixed(1.0),
            stats: Stats::Window,
        },
    ])
}

/// A target to run on: its name and the QEMU machine.
fn qemu_args(target: &str) -> Result<[&'static str; 4], String> {
    match target {
        "thumbv6m-none-eabi" => Ok(["-cpu", "cortex-m0", "-machine", "microbit"]),
        "thumbv7m-none-eabi" => Ok(["-cpu", "cortex-m3", "-machine", "lm3s6965evb"]),
        other => Err(format!("no QEMU machine for {other}")),
    }
}

/// Runs the firmware in `dir` (which holds rrs-in.bin); `Ok(pass)` from QEMU's exit code.
fn run_qemu(target: &str, elf: &Path, dir: &Path) -> Result<bool, String> {
    let mut child = Command::new("qemu-system-arm")
        .args(qemu_args(target)?)
        .args(["-nographic", "-semihosting-config", "enable=on,target=native", "-kernel"])
        .arg(elf)
        .current_dir(dir)
        .stdin(Stdio::null())
        .spawn()
        .map_err(|e| format!("cannot start qemu-system-arm: {e}"))?;
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().map_err(|e| e.to_string())? {
            return Ok(status.success());
        }
        if start.elapsed() > QEMU_TIMEOUT {
            let _ = child.kill();
            return Err(format!("QEMU ran past {QEMU_TIMEOUT:?}"));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Accuracy of one case on one target.
struct Outcome {
    pass: bool,
    max_err: f64,
    mean_err: f64,
    worst_ratio: f64,
    alpha_err: f64,
    message: String,
}

fn decode(kind: Kind, raw: u64) -> f64 {
    match kind {
        Kind::I16F16 => I16F16::from_raw(raw).to_f64(),
        Kind::I32F32 => I32F32::from_raw(raw).to_f64(),
        Kind::F32Rational | Kind::F32Exact => f64::from(f32::from_raw(raw)),
    }
}

/// Host-side check of one case's output, starting at `pos` in the output file.
fn check(e: &Expected, out: &[u8], pos: &mut usize) -> Outcome {
    let fail = |message: String| Outcome {
        pass: false,
        max_err: 0.0,
        mean_err: 0.0,
        worst_ratio: 0.0,
        alpha_err: 0.0,
        message,
    };
    let word = |p: usize| out.get(p..p + 4).map(|b| u32::from_le_bytes(b.try_into().unwrap()));
    let dword = |p: usize| out.get(p..p + 8).map(|b| u64::from_le_bytes(b.try_into().unwrap()));
    if word(*pos) != Some(MAGIC)
        || word(*pos + 4) != Some(e.case as u32)
        || word(*pos + 8) != Some(e.steps.len() as u32)
    {
        return fail("output missing or malformed (did the firmware stop early?)".into());
    }
    *pos += 16;
    let (mut max_err, mut sum_err, mut worst_ratio, mut alpha_err) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (t, &(want, bound, want_alpha, alpha_bound)) in e.steps.iter().enumerate() {
        let (Some(y), Some(a), Some(status)) = (dword(*pos), dword(*pos + 8), dword(*pos + 16))
        else {
            return fail(format!("output ends at step {t}"));
        };
        *pos += 24;
        let (y, a) = (decode(e.kind, y), decode(e.kind, a));
        let err = (y - want).abs();
        if status != 0 || err > bound || y <= 0.0 {
            return fail(format!(
                "step {t}: shaped {y} vs reference {want} (bound {bound:.3e}, target status {status})"
            ));
        }
        if (a - want_alpha).abs() > alpha_bound + e.unit {
            return fail(format!(
                "step {t}: alpha {a} vs reference {want_alpha} (bound {alpha_bound:.3e})"
            ));
        }
        max_err = max_err.max(err);
        sum_err += err;
        worst_ratio = worst_ratio.max(err / bound);
        alpha_err = alpha_err.max((a - want_alpha).abs());
    }
    Outcome {
        pass: true,
        max_err,
        mean_err: sum_err / e.steps.len() as f64,
        worst_ratio,
        alpha_err,
        message: String::new(),
    }
}

fn run() -> Result<bool, String> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let report = match args.iter().position(|a| a == "--report") {
        Some(i) if i + 1 < args.len() => {
            let path = PathBuf::from(args.remove(i + 1));
            args.remove(i);
            Some(path)
        }
        Some(_) => return Err("--report needs a file".into()),
        None => None,
    };
    let Some((trace, targets)) = args.split_first() else {
        return Err("usage: rrs-embedded-host [--report FILE] TRACE.csv TARGET=ELF...".into());
    };
    let cases = cases(Path::new(trace))?;
    let (mut passed, mut failed) = (0u32, 0u32);
    let mut table = String::from(
        "| target | type | case | steps | max abs error | mean abs error | max error / bound | max alpha error |\n|---|---|---|---|---|---|---|---|\n",
    );
    for spec in targets {
        let Some((target, elf)) = spec.split_once('=') else {
            return Err(format!("expected TARGET=ELF, got {spec}"));
        };
        let mut input = Vec::new();
        let mut expected = Vec::new();
        let mut index = 0;
        for kind in Kind::ALL {
            for case in &cases {
                expected.push(match kind {
                    Kind::I16F16 => {
                        expect::<I16F16>(kind, index, case, Activation::Rational, &mut input)
                    }
                    Kind::I32F32 => {
                        expect::<I32F32>(kind, index, case, Activation::Rational, &mut input)
                    }
                    Kind::F32Rational => {
                        expect::<f32>(kind, index, case, Activation::Rational, &mut input)
                    }
                    Kind::F32Exact => {
                        expect::<f32>(kind, index, case, Activation::Exact, &mut input)
                    }
                });
                index += 1;
            }
        }
        let dir = std::env::temp_dir().join(format!("rrs-qemu-{}-{target}", std::process::id()));
        std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
        std::fs::write(dir.join("rrs-in.bin"), &input).map_err(|e| e.to_string())?;
        let _ = std::fs::remove_file(dir.join("rrs-out.bin"));
        let start = Instant::now();
        let firmware_pass = run_qemu(target, Path::new(elf), &dir)?;
        let elapsed = start.elapsed();
        let out = std::fs::read(dir.join("rrs-out.bin")).unwrap_or_default();
        let _ = std::fs::remove_dir_all(&dir);
        println!(
            "{target}: QEMU exit code {} after {:.1} s",
            if firmware_pass { "success" } else { "FAILURE" },
            elapsed.as_secs_f64()
        );
        let mut pos = 0;
        for e in &expected {
            let o = check(e, &out, &mut pos);
            let name = &cases[e.case % cases.len()].name;
            let lsb =
                if e.fixed { format!(" ({:.2} LSB)", o.max_err / e.unit) } else { String::new() };
            if o.pass {
                passed += 1;
                println!(
                    "ok   {target} {:<12} {name}: max |err| {:.2e}{lsb}, mean {:.2e}, max err/bound {:.3}, max alpha err {:.2e}",
                    e.kind.name(),
                    o.max_err,
                    o.mean_err,
                    o.worst_ratio,
                    o.alpha_err
                );
                let _ = writeln!(
                    table,
                    "| {target} | {} | {} | {} | {:.2e}{lsb} | {:.2e} | {:.3} | {:.2e} |",
                    e.kind.name(),
                    name.replace('|', "\\|"),
                    e.steps.len(),
                    o.max_err,
                    o.mean_err,
                    o.worst_ratio,
                    o.alpha_err
                );
            } else {
                failed += 1;
                println!("FAIL {target} {:<12} {name}: {}", e.kind.name(), o.message);
            }
        }
        // The firmware's own verdict must agree: it checks the same ranges on the target.
        if firmware_pass {
            passed += 1;
            println!("ok   {target}: firmware exit code");
        } else {
            failed += 1;
            println!("FAIL {target}: firmware exit code");
        }
    }
    if let Some(path) = report {
        std::fs::write(&path, table)
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    println!("{passed} passed, {failed} failed");
    Ok(failed == 0)
}

fn main() -> ExitCode {
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
