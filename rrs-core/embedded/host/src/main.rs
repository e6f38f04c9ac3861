//! Host half of the on-target tests (`rrs-core/embedded/run-qemu-tests` runs it).
//!
//! `rrs-embedded-host TRACE.csv CORE=ELF...` (cores: `qemu::CORES`) builds the reward streams
//! (`streams`: a seeded generator and the recorded locomotion trace), and for every core and
//! every numeric type: quantizes them to the type, computes the f64 reference of the whole
//! shaper and the accepted range of every shaped value (`bounds`: fixed point by the error
//! model of rrs-core's own tests, `rrs-core/tests/shaper.rs`, `stream_matches`, with the
//! tolerance table `rrs-core/tests/common/tolerance.rs`; floats by a bound derived from the
//! crate's documented statistics and activation guarantees). It writes them to `rrs-in.bin`, runs the firmware under QEMU, which checks every value
//! on the target and exits with a pass or fail code, then reads `rrs-out.bin` and checks again
//! on the host: every shaped value and the alpha trajectory. It prints one line per case and
//! closes with `N passed, M failed`; `--report FILE` also writes the accuracy table as markdown.
//!
//! `rrs-embedded-host controller NAME=STATS:LOG[:DEFMT]...` checks the firmware example's runs
//! instead (`controller`, run by `run-controller`).

mod bounds;
#[path = "../../../tests/common/mod.rs"]
mod common;
mod controller;
mod qemu;
mod streams;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use bounds::expect;
use rrs_core::fixed::types::{I16F16, I32F32};
use rrs_core::{Activation, Real};
use streams::cases;

/// Mirrors `rrs_embedded::MAGIC` ("RRS1").
const MAGIC: u32 = u32::from_le_bytes(*b"RRS1");
/// Capacity of the firmware's windowed statistics (`WINDOW` of `qemu-tests.rs` and
/// `examples/controller.rs`).
const WINDOW: usize = 32;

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

/// What one type and case expect and accept.
struct Expected {
    kind: Kind,
    case: usize,
    /// Reference shaped value, its accepted error, reference alpha and accepted alpha error.
    steps: Vec<(f64, f64, f64, f64)>,
    /// One unit (LSB or machine epsilon) of the type.
    unit: f64,
    fixed: bool,
    /// Steps whose bound is infinite (nothing guaranteed there; see `bounds::FloatBound`).
    unchecked: usize,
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
    if args.first().is_some_and(|a| a == "controller") {
        return controller::run(&args[1..]);
    }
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
        return Err("usage: rrs-embedded-host [--report FILE] TRACE.csv CORE=ELF...".into());
    };
    let cases = cases(Path::new(trace))?;
    let (mut passed, mut failed) = (0u32, 0u32);
    let mut table = String::from(
        "| target | type | case | steps | max abs error | mean abs error | max error / bound | max alpha error |\n|---|---|---|---|---|---|---|---|\n",
    );
    for spec in targets {
        let Some((target, elf)) = spec.split_once('=') else {
            return Err(format!("expected CORE=ELF, got {spec}"));
        };
        let core = qemu::core(target)?;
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
        let firmware_pass = qemu::run(core, Path::new(elf), &dir)?;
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
            let lsb = if e.unchecked > 0 {
                format!("{lsb} ({} steps unbounded)", e.unchecked)
            } else {
                lsb
            };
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
