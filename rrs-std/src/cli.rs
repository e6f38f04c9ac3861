//! The `rrs` command line as a library: its options, and the two commands on any reader and
//! writer (the binary `src/bin/rrs.rs` wires them to files and stdio; `fuzz/` feeds them bytes).
//!
//! * `rrs shape [OPTIONS] [FILE]`: one reward per line (stdin without FILE); for each reward in
//!   order, observe it, then shape it; print `step,reward,shaped,alpha` per line.
//! * `rrs stats [FILE]`: count, mean, population std, min and max of the rewards.
//!
//! Both stream their input. A line that is not a finite number stops the run with an error that
//! names the line, after everything before it was written.

use std::fmt::Display;
use std::fs::File;
use std::io::{self, BufRead, BufReader, Read, Write};
use std::path::PathBuf;

use crate::{ReplayStats, Reward};
use anyhow::{Context, Result, anyhow};
use clap::{Parser, Subcommand, ValueEnum};
use rrs_core::fixed::types::{I16F16, I32F32};
use rrs_core::{Config, Real, RunningStats, Scale, Shaper, Statistics};

/// Rational Reward Shaping (RRS) of reward streams.
#[derive(Parser, Debug)]
#[command(name = "rrs", version, about)]
pub struct Cli {
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Observe then shape each reward of a stream; print `step,reward,shaped,alpha` lines.
    Shape(ShapeArgs),
    /// Print count, mean, std (population), min and max of a stream of rewards.
    Stats(StatsArgs),
}

/// Options of `rrs shape`.
#[derive(Parser, Debug)]
pub struct ShapeArgs {
    /// `auto` for the adaptive rule, or a fixed alpha > 0.
    #[arg(long, default_value = "auto")]
    pub alpha: String,
    /// Steps per adaptive-alpha update.
    #[arg(long, default_value_t = 100_000)]
    pub window: u32,
    /// Lower bound of the adaptive alpha.
    #[arg(long, default_value_t = 0.5)]
    pub alpha_min: f64,
    /// Upper bound (and initial value) of the adaptive alpha.
    #[arg(long, default_value_t = 1.0)]
    pub alpha_max: f64,
    /// Normalization scale: max (paper), max_abs or std.
    #[arg(long, value_enum, default_value_t = ScaleArg::Max)]
    pub scale: ScaleArg,
    /// Floor of the scale (default 1e-8 for floats, one LSB in fixed point).
    #[arg(long)]
    pub eps: Option<f64>,
    /// Statistics over the last N rewards instead of all rewards seen.
    #[arg(long, value_name = "N")]
    pub window_stats: Option<usize>,
    /// Arithmetic to shape in.
    #[arg(long = "type", value_enum, default_value_t = TypeArg::F64)]
    pub ty: TypeArg,
    /// Omit the `step,reward,shaped,alpha` header line.
    #[arg(long)]
    pub no_header: bool,
    /// Input file, one reward per line (stdin when absent or `-`).
    pub file: Option<PathBuf>,
}

/// Options of `rrs stats`.
#[derive(Parser, Debug)]
pub struct StatsArgs {
    /// Input file, one reward per line (stdin when absent or `-`).
    pub file: Option<PathBuf>,
}

/// `--scale`.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum ScaleArg {
    /// `max_D` (the paper's; `max(|min|, |max|)` when `max_D <= 0`).
    Max,
    /// `max(|min_D|, |max_D|)`.
    #[value(name = "max_abs", alias = "max-abs")]
    MaxAbs,
    /// Population standard deviation.
    Std,
}

/// `--type`.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum TypeArg {
    /// 64-bit float.
    F64,
    /// 32-bit float.
    F32,
    /// Fixed point, 16 integer and 16 fractional bits (saturating).
    I16f16,
    /// Fixed point, 32 integer and 32 fractional bits (saturating).
    I32f32,
}

/// A reward type the command line can parse and print.
trait CliReal: Reward + Display {
    /// Parses a trimmed line; `Err` says why it is not a valid reward.
    fn parse_reward(s: &str) -> Result<Self, String>;
}

fn parse_finite_f64(s: &str) -> Result<f64, String> {
    let x: f64 = s.parse().map_err(|_| format!("not a number: {s:?}"))?;
    if x.is_nan() {
        return Err("NaN is not a valid reward".into());
    }
    if x.is_infinite() {
        return Err(format!("infinite reward {s:?}"));
    }
    Ok(x)
}

impl CliReal for f64 {
    fn parse_reward(s: &str) -> Result<Self, String> {
        parse_finite_f64(s)
    }
}

impl CliReal for f32 {
    fn parse_reward(s: &str) -> Result<Self, String> {
        parse_finite_f64(s)?;
        // Parse again as f32 directly: one rounding, not two.
        let x: f32 = s.parse().map_err(|_| format!("not a number: {s:?}"))?;
        if x.is_infinite() {
            return Err(format!("{s} is out of range for f32"));
        }
        Ok(x)
    }
}

macro_rules! cli_fixed {
    ($($t:ty),*) => {$(
        impl CliReal for $t {
            fn parse_reward(s: &str) -> Result<Self, String> {
                let x = parse_finite_f64(s)?;
                if x < <$t>::MIN.to_num::<f64>() || x > <$t>::MAX.to_num::<f64>() {
                    return Err(format!("{s} is out of range for {}", <$t as Real>::NAME));
                }
                Ok(<$t>::from_num(x))
            }
        }
    )*};
}

cli_fixed!(I16F16, I32F32);

/// Reads rewards line by line without loading the input, calling `each(line_number, reward)`.
fn for_each_reward<T: CliReal>(
    input: &mut dyn BufRead,
    mut each: impl FnMut(u64, T) -> Result<()>,
) -> Result<()> {
    let mut line = String::new();
    let mut number = 0u64;
    loop {
        line.clear();
        if input.read_line(&mut line).context("reading the input")? == 0 {
            return Ok(());
        }
        number += 1;
        let r = T::parse_reward(line.trim()).map_err(|why| anyhow!("line {number}: {why}"))?;
        each(number, r)?;
    }
}

/// The input of a command: `file`, or stdin when it is `None` or `-`.
///
/// # Errors
/// When the file cannot be opened.
pub fn open_input(file: Option<&PathBuf>) -> Result<Box<dyn BufRead>> {
    const CAPACITY: usize = 1 << 16;
    Ok(match file {
        Some(path) if path.as_os_str() != "-" => {
            let f = File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
            Box::new(BufReader::with_capacity(CAPACITY, f))
        }
        _ => Box::new(BufReader::with_capacity(CAPACITY, Box::new(io::stdin()) as Box<dyn Read>)),
    })
}

fn shape_stream<T: CliReal, S: Statistics<T>>(
    args: &ShapeArgs,
    stats: S,
    input: &mut dyn BufRead,
    out: &mut dyn Write,
) -> Result<()> {
    let mut config = Config::<T>::new().with_scale(match args.scale {
        ScaleArg::Max => Scale::Max,
        ScaleArg::MaxAbs => Scale::MaxAbs,
        ScaleArg::Std => Scale::Std,
    });
    if let Some(eps) = args.eps {
        config = config.with_eps(T::from_f64(eps));
    }
    config = if args.alpha == "auto" {
        config.with_adaptive_alpha(
            args.window,
            T::from_f64(args.alpha_min),
            T::from_f64(args.alpha_max),
        )
    } else {
        let a: f64 = args
            .alpha
            .parse()
            .map_err(|_| anyhow!("--alpha must be `auto` or a number, got {:?}", args.alpha))?;
        config.with_fixed_alpha(T::from_f64(a))
    };
    let mut shaper = Shaper::with_stats(config, stats).map_err(|e| anyhow!("{e}"))?;
    if !args.no_header {
        writeln!(out, "step,reward,shaped,alpha")?;
    }
    let result = for_each_reward::<T>(input, |step, r| {
        let shaped = shaper.step(r).map_err(|e| anyhow!("line {step}: {e}"))?;
        writeln!(out, "{step},{r},{shaped},{}", shaper.alpha())?;
        Ok(())
    });
    // Everything before a bad line is written before the error is reported.
    out.flush()?;
    result
}

fn shape_typed<T: CliReal>(
    args: &ShapeArgs,
    input: &mut dyn BufRead,
    out: &mut dyn Write,
) -> Result<()> {
    match args.window_stats {
        Some(n) => {
            let stats = ReplayStats::<T>::new(n).map_err(|e| anyhow!("--window-stats: {e}"))?;
            shape_stream::<T, _>(args, stats, input, out)
        }
        None => shape_stream::<T, _>(args, RunningStats::<T>::new(), input, out),
    }
}

/// `rrs shape` on `input` (`args.file` is not read), writing the rows to `out`.
///
/// # Errors
/// A bad option, a line that is not a finite reward in the chosen type (the error names the
/// line; the rows before it were written), or reading and writing errors.
pub fn shape(args: &ShapeArgs, input: &mut dyn BufRead, out: &mut dyn Write) -> Result<()> {
    match args.ty {
        TypeArg::F64 => shape_typed::<f64>(args, input, out),
        TypeArg::F32 => shape_typed::<f32>(args, input, out),
        TypeArg::I16f16 => shape_typed::<I16F16>(args, input, out),
        TypeArg::I32f32 => shape_typed::<I32F32>(args, input, out),
    }
}

/// `rrs stats` on `input`, writing the header and the one row to `out`.
///
/// # Errors
/// A line that is not a finite number (the error names it), an empty input, or reading and
/// writing errors.
pub fn stats(input: &mut dyn BufRead, out: &mut dyn Write) -> Result<()> {
    // Welford in f64 (rrs-core's running statistics): one pass, constant memory.
    let mut stats = RunningStats::<f64>::new();
    for_each_reward::<f64>(input, |line, r| {
        stats.push(r).map_err(|e| anyhow!("line {line}: {e}"))
    })?;
    let s = stats.summary().ok_or_else(|| {
        anyhow!("no rewards: the statistics of an empty population are undefined")
    })?;
    writeln!(out, "count,mean,std,min,max")?;
    writeln!(out, "{},{},{},{},{}", s.count, s.mean, s.std, s.min, s.max)?;
    Ok(())
}
