//! Reports of a sweep: paper-style Markdown tables ([`tables`]) of per-run statistics
//! ([`scores`]) with Welch's t-test and Holm's correction ([`stats`]), per-seed paired
//! differences ([`paired`]), aggregates across tasks with bootstrap intervals ([`across`],
//! [`aggregate`], [`bootstrap`]), plots as PNG and SVG ([`plots`]), and the paper's published
//! figures beside the sweep's ([`compare`], [`paper`]). [`data`] reads the runs that the
//! sweep's manifest lists, each counted once.
pub mod across;
pub mod aggregate;
pub mod bootstrap;
pub mod compare;
pub mod data;
pub mod machines;
pub mod paired;
pub mod paper;
pub mod plots;
pub mod scores;
pub mod stats;
pub mod tables;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

use crate::sweep::layout::{MANIFEST, write_atomic};
use bootstrap::Bootstrap;
use data::RunData;
use scores::Statistic;

/// Arguments of `rrs-sim report`.
#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// The sweep folder (what `rrs-sim sweep --out` made): the runs that its `sweep.toml`
    /// lists are read; other folders under DIR/runs/ are ignored, with a warning.
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// Where the report goes: report.md, runs.csv, plots/*.png and *.svg.
    #[arg(long, value_name = "REPORT_DIR")]
    pub out: PathBuf,
    /// Add a table of the paper's published figures beside the sweep's.
    #[arg(long)]
    pub compare_paper: bool,
    /// With --compare-paper: the paper's figures from this file instead of the built-in one.
    #[arg(long, value_name = "FILE", requires = "compare_paper")]
    pub paper: Option<PathBuf>,
    /// Count unfinished runs, and the finished runs of incomplete rounds, too. By default only
    /// complete rounds enter the tables and plots: the seeds all of whose runs have finished,
    /// so that a sweep stopped at any moment is not biased toward fast tasks or arms.
    #[arg(long)]
    pub include_partial: bool,
    /// Accept runs made by different builds (commit or binary) in one report, naming the
    /// builds in it; by default such a report is refused.
    #[arg(long)]
    pub allow_mixed_builds: bool,
    /// The final return of a run is the mean of its last K evaluations.
    #[arg(long, value_name = "K", default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..))]
    pub final_evals: u64,
    /// Stratified-bootstrap resamples of every interval across tasks.
    #[arg(long, value_name = "N", default_value_t = 10_000, value_parser = clap::value_parser!(u64).range(100..))]
    pub bootstrap_reps: u64,
    /// The seed of the bootstrap's resampling (the report is deterministic given it).
    #[arg(long, value_name = "SEED", default_value_t = 0)]
    pub bootstrap_seed: u64,
}

/// The paragraph that says which statistic answers which question.
const READING: &str = "Which statistic answers which question:\n\n\
- *Best evaluation return* (the paper's figure, kept for comparison with it): how high did a \
  run's evaluations ever get? The maximum over noisy evaluations is biased upwards.\n\
- *Final return* (mean of the last K evaluations): where did training end, at this budget?\n\
- *Area under the learning curve* (trapezoidal area / steps, the mean return over training): \
  how fast did it learn?\n\
- Table cells: mean ± sample std over seeds and n, the runs it pools. **Bold**: the row's \
  highest mean. Stars: is the arm's mean different from the baseline's on this task beyond seed \
  noise? Welch's two-sided t-test of the per-seed values against the baseline's, with Holm's \
  correction across all comparisons of the table, so that the chance of any false star in the \
  table is at most the level (\\* p < 0.05, \\*\\* p < 0.01, \\*\\*\\* p < 0.001, adjusted p). \
  *improvement*: the paper's row, the mean over tasks of (arm mean / baseline mean - 1), over \
  tasks with a positive baseline mean.\n\
- *Paired differences*: does the arm beat the baseline seed by seed? Arms share seeds (the same \
  environment seeds and random-phase actions), so each seed's difference removes what the seed \
  alone explains; paired t-test, Holm-corrected across the table, Welch's test beside it.\n\
- *Across tasks*: scores normalized per task to (x - untrained) / (baseline mean - untrained), \
  0 the untrained policy, 1 the baseline's mean. *IQM*: how good is a typical run over all \
  tasks? The interquartile mean of all runs' normalized scores (robust to a single outlying \
  run, less noisy than the median). *P(arm > baseline)*: how likely does a run of the arm beat \
  a run of the baseline on a task drawn at random? (Mann-Whitney, averaged over tasks; 0.5 is \
  no difference; it does not depend on the normalization.) Both with stratified-bootstrap 95% \
  intervals over seeds (tasks fixed). *Performance profiles*: the whole distribution, the \
  fraction of runs above each normalized score. These follow Agarwal et al. (2021), \
  \"Deep RL at the edge of the statistical precipice\" (rliable); with few seeds and tasks the \
  intervals are wide, which is the point of showing them.\n\
- Runtime: wall-clock minutes per run; the overhead rows are the mean over tasks of (arm / \
  baseline - 1) of the minutes and of the learning phase's steps per second. Runs that shared \
  the machine with other runs have noisy times.\n";

/// One line per run: what the report read, for keeping beside it.
/// `final_k` is the mean of the last `k` evaluations; `auc` the area under the learning curve
/// divided by its steps ([`scores`]).
pub fn runs_csv(runs: &[RunData], k: usize) -> String {
    let mut s = String::from(
        "id,task,algo,shaping,seed,setting,finished,evaluations,last_step,best_eval,final_eval,final_k,auc,minutes,learn_steps_per_s\n",
    );
    for r in runs {
        let last = r.rows.last();
        let _ = writeln!(
            s,
            "{},{},{},{},{},\"{}\",{},{},{},{},{},{},{},{:.3},{}",
            r.id,
            r.task,
            r.algo,
            r.shaping,
            r.seed,
            r.setting,
            r.finished,
            r.rows.len(),
            last.map_or(String::new(), |l| format!("{}", l.step)),
            r.best(),
            last.map_or(f64::NAN, |l| l.eval_mean),
            Statistic::Final(k).of(r),
            Statistic::Auc.of(r),
            r.minutes(),
            r.learn_steps_per_s.map_or(String::new(), |x| format!("{x}")),
        );
    }
    s
}

/// Relative path from `from` (a folder) to `to`, when `to` lies inside it.
fn rel(from: &Path, to: &Path) -> String {
    to.strip_prefix(from).unwrap_or(to).display().to_string()
}

/// Writes the report of the sweep in `args.dir` to `args.out`; returns the Markdown.
///
/// # Errors
/// When the sweep cannot be read, two of its runs share their setting and seed, no run
/// qualifies, or a file cannot be written.
pub fn write(args: &ReportArgs) -> Result<String> {
    let sweep = data::read_sweep(&args.dir)?;
    for dir in &sweep.ignored {
        eprintln!(
            "rrs-sim report: warning: ignored {}: {} does not list it",
            dir.display(),
            args.dir.join(MANIFEST).display()
        );
    }
    let (name, all) = (sweep.name, sweep.runs);
    let finished = all.iter().filter(|r| r.finished).count();
    let rounds = data::complete_rounds(&all);
    let used: Vec<RunData> = all
        .iter()
        .filter(|r| args.include_partial || (r.finished && rounds.complete.contains(&r.seed)))
        .cloned()
        .collect();
    if used.is_empty() {
        bail!(
            "no complete round (a seed all of whose runs have finished) among the {} runs in {} \
             ({finished} finished; --include-partial counts unfinished runs and incomplete rounds)",
            all.len(),
            args.dir.display()
        );
    }
    let builds = data::builds(&used);
    if builds.len() > 1 && !args.allow_mixed_builds {
        bail!(
            "the runs were made by {} different builds ({}); results are bit-identical only \
             within one build: report one build's runs, or pass --allow-mixed-builds",
            builds.len(),
            builds.iter().map(|(b, n)| format!("{b}: {n} runs")).collect::<Vec<_>>().join("; ")
        );
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let plots_dir = args.out.join("plots");
    let groups: Vec<_> = data::group(&used)
        .into_iter()
        .map(|g| {
            let f = tables::figures(&g);
            (g, f)
        })
        .collect();

    let mut md = String::new();
    let _ = writeln!(md, "# Report of the sweep `{name}`\n");
    let _ = writeln!(
        md,
        "{} runs in the sweep's manifest, {finished} finished; {} in the tables and plots{}. \
         Per-run figures: [runs.csv](runs.csv).\n",
        all.len(),
        used.len(),
        if args.include_partial {
            " (unfinished runs included with their best return so far)"
        } else {
            " (finished runs only)"
        }
    );
    if !args.include_partial && !rounds.incomplete.is_empty() {
        let _ = writeln!(
            md,
            "Complete rounds only: seeds {}. Left out: seeds {} (not every run finished; \
             `--include-partial` counts them).\n",
            if rounds.complete.is_empty() { "none".into() } else { rounds.complete.join(", ") },
            rounds.incomplete.join(", ")
        );
    }
    if let Some(list) = machines::mixed_cpu_types(&used) {
        eprintln!(
            "rrs-sim report: warning: the runs ran on several CPU types ({list}); gemm picks its \
             kernels (AVX2, AVX-512) by the CPU, so results are bit-identical only per CPU type"
        );
        let _ = writeln!(
            md,
            "**Mixed CPU types** (results are bit-identical only per CPU type): {list}.\n"
        );
    }
    if builds.len() > 1 {
        let _ = writeln!(
            md,
            "**Mixed builds** (`--allow-mixed-builds`): {}.\n",
            builds.iter().map(|(b, n)| format!("`{b}`: {n} runs")).collect::<Vec<_>>().join("; ")
        );
    } else if let Some((b, _)) = builds.first() {
        let _ = writeln!(md, "Build: `{b}`.\n");
    }
    if !sweep.ignored.is_empty() {
        let names: Vec<String> = sweep
            .ignored
            .iter()
            .map(|d| d.file_name().map_or(String::new(), |n| format!("`{}`", n.to_string_lossy())))
            .collect();
        let _ = writeln!(
            md,
            "Ignored: {} folder(s) under `runs/` that the manifest does not list: {}.\n",
            names.len(),
            names.join(", ")
        );
    }
    let k = usize::try_from(args.final_evals).unwrap_or(usize::MAX);
    let stats = [Statistic::Best, Statistic::Final(k), Statistic::Auc];
    let bs = Bootstrap {
        reps: usize::try_from(args.bootstrap_reps).unwrap_or(usize::MAX),
        seed: args.bootstrap_seed,
    };
    let _ = writeln!(md, "{}", READING.replace("last K", &format!("last {k}")));
    let _ = writeln!(
        md,
        "Arms marked *(ablation)* are this project's, not the paper's. The baseline is `{}`.\n",
        tables::BASELINE
    );
    for (g, f) in &groups {
        let _ = writeln!(
            md,
            "## {}{}\n",
            g.algo.to_uppercase(),
            if g.setting.is_empty() { String::new() } else { format!(" ({})", g.setting) }
        );
        let _ = writeln!(md, "{}\n", tables::seeds_line(g));
        for st in stats {
            let _ = writeln!(md, "### {}\n\n{}", st.title(), tables::returns_table(g, st));
        }
        let _ = writeln!(md, "### Runtime (minutes)\n\n{}", tables::runtime_table(g, f));
        for st in stats {
            let t = paired::table(g, st);
            if !t.is_empty() {
                let _ = writeln!(md, "### Paired differences per seed: {}\n\n{t}", st.short());
            }
        }
        if g.variants.iter().any(|v| v == tables::BASELINE) {
            let _ = writeln!(md, "### Across tasks\n\n{}", across::table(g, &stats, bs));
            if let Some(png) = across::profiles_figure(g, &stats, bs, &plots_dir, &name)? {
                let p = rel(&args.out, &png);
                let _ = writeln!(
                    md,
                    "![performance profiles]({p}) ([SVG]({}))\n",
                    p.replace(".png", ".svg")
                );
            }
        }
        let _ = writeln!(md, "### Plots\n");
        for kind in plots::Kind::all() {
            if let Some(png) = plots::figure(g, kind, &plots_dir, &name)? {
                let p = rel(&args.out, &png);
                let svg = p.replace(".png", ".svg");
                let _ = writeln!(md, "![{}]({p}) ([SVG]({svg}))\n", kind.title());
            }
        }
    }
    if args.compare_paper {
        let text = match &args.paper {
            Some(p) => std::fs::read_to_string(p)
                .with_context(|| format!("cannot read {}", p.display()))?,
            None => paper::BUILTIN.to_string(),
        };
        let paper = paper::Paper::parse(&text)?;
        let _ = writeln!(md, "## Compared with the paper\n\n{}", compare::section(&paper, &groups));
        let _ = writeln!(
            md,
            "The paper's figures are over six tasks, 5 seeds and 1e6 steps; a sweep with fewer tasks, \
             seeds or steps measures something smaller, and its figures are not expected to match."
        );
    }
    write_atomic(&args.out.join("report.md"), &md)?;
    write_atomic(&args.out.join("runs.csv"), &runs_csv(&all, k))?;
    Ok(md)
}

/// `rrs-sim report`.
///
/// # Errors
/// See [`write()`].
pub fn main(args: &ReportArgs) -> Result<()> {
    write(args)?;
    eprintln!("rrs-sim report: wrote {}", args.out.join("report.md").display());
    Ok(())
}
