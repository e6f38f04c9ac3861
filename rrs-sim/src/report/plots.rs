//! Plots, as PNG and SVG (plotters): learning curves with a band of ± one standard deviation
//! over seeds, the alpha trajectory of `rrs:auto` runs (the paper's Figure 1), the standard
//! deviation of the training rewards over the last 5,000 steps (Figure 2), and each diagnostic
//! column of [`DIAGNOSTICS`] that the runs log. One figure per algorithm and setting, one panel
//! per task. [`write_figure`] draws any panels of bands (the performance profiles too).
//!
//! Text is drawn with DejaVu Sans, which the `dejavu` crate carries: no system font is needed.
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Once;

use anyhow::{Context as _, Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::data::{DIAGNOSTICS, Group, Row, RunData};
use super::stats::{mean, std};
use super::tables::task_title;

/// What a figure shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Mean evaluation return against steps.
    Learning,
    /// Alpha of the `rrs:auto` runs against steps.
    Alpha,
    /// Standard deviation of the recent training rewards against steps.
    RewardStd,
    /// The diagnostic column `DIAGNOSTICS[i]` against steps.
    Diagnostic(usize),
}

impl Kind {
    /// The file-name part and the y axis label.
    fn names(self) -> (String, &'static str) {
        match self {
            Kind::Learning => ("learning-curves".into(), "evaluation return"),
            Kind::Alpha => ("alpha".into(), "alpha (rrs:auto)"),
            Kind::RewardStd => ("reward-std".into(), "std of the last 5,000 training rewards"),
            Kind::Diagnostic(i) => {
                (DIAGNOSTICS[i].0.replace('_', "-").to_ascii_lowercase(), DIAGNOSTICS[i].1)
            }
        }
    }

    fn value(self, r: &Row) -> f64 {
        match self {
            Kind::Learning => r.eval_mean,
            Kind::Alpha => r.alpha,
            Kind::RewardStd => r.reward_std,
            Kind::Diagnostic(i) => r.diagnostics[i],
        }
    }

    /// The figure's name in the report.
    pub fn title(self) -> String {
        match self {
            Kind::Learning => "learning curves".into(),
            Kind::Alpha => "alpha of rrs:auto".into(),
            Kind::RewardStd => "std of the recent training rewards".into(),
            Kind::Diagnostic(i) => DIAGNOSTICS[i].1.into(),
        }
    }

    /// Every kind of figure, in the report's order.
    pub fn all() -> Vec<Kind> {
        let mut k = vec![Kind::Learning, Kind::Alpha, Kind::RewardStd];
        k.extend((0..DIAGNOSTICS.len()).map(Kind::Diagnostic));
        k
    }
}

/// One line with its band: (step, mean, mean - std, mean + std) over the seeds, at the steps
/// that every seed has a finite value for.
pub fn band(runs: &[&RunData], kind: Kind) -> Vec<(f64, f64, f64, f64)> {
    let mut at: BTreeMap<u64, Vec<f64>> = BTreeMap::new();
    for r in runs {
        for row in &r.rows {
            let v = kind.value(row);
            if v.is_finite() && row.step.is_finite() {
                at.entry(row.step as u64).or_default().push(v);
            }
        }
    }
    at.into_iter()
        .filter(|(_, vs)| vs.len() == runs.len())
        .map(|(step, vs)| {
            let (m, s) = (mean(&vs), if vs.len() > 1 { std(&vs) } else { 0.0 });
            (step as f64, m, m - s, m + s)
        })
        .collect()
}

const COLORS: [RGBColor; 8] = [
    RGBColor(40, 40, 40),
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
];

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font shipped by the crate; failing here is a bug.
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .unwrap_or_else(|_| panic!("the DejaVu Sans font of the dejavu crate does not load"));
    });
}

/// One line of a panel: its label, color and points (x, y, band low, band high).
pub type Series = (String, RGBColor, Vec<(f64, f64, f64, f64)>);

/// The color of the `i`-th variant.
pub fn color(i: usize) -> RGBColor {
    COLORS[i % COLORS.len()]
}

/// Axis labels and legend position of a figure.
#[derive(Clone, Copy)]
pub struct Axes<'a> {
    /// The x axis label.
    pub x: &'a str,
    /// The y axis label.
    pub y: &'a str,
    /// Where the legend goes.
    pub legend: fn() -> SeriesLabelPosition,
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    panels: &[(String, Vec<Series>)],
    axes: Axes,
) -> Result<()> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("plotting: {e:?}");
    root.fill(&WHITE).map_err(err)?;
    // Long titles (a setting of many flags) shrink to the width instead of being cut off.
    let width = f64::from(root.dim_in_pixel().0);
    let font = (width / (0.56 * title.chars().count().max(1) as f64)).clamp(9.0, 22.0);
    let root = root.titled(title, ("sans-serif", font)).map_err(err)?;
    let cols = panels.len().clamp(1, 3);
    let rows = panels.len().div_ceil(cols);
    for (area, (task, series)) in root.split_evenly((rows, cols)).iter().zip(panels) {
        let pts = series.iter().flat_map(|(_, _, p)| p.iter());
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(x, _, lo, hi) in pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(lo);
            y1 = y1.max(hi);
        }
        if x0 > x1 {
            (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
        }
        if x1 - x0 < 1e-9 {
            x1 = x0 + 1.0;
        }
        let pad = ((y1 - y0) * 0.05).max(1e-6);
        let mut chart = ChartBuilder::on(area)
            .caption(task_title(task), ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(axes.x)
            .y_desc(axes.y)
            .x_label_formatter(&|x| {
                let (v, unit) = if x.abs() >= 1e6 {
                    (x / 1e6, "M")
                } else if x.abs() >= 1e3 {
                    (x / 1e3, "k")
                } else {
                    (*x, "")
                };
                let text = format!("{v:.2}");
                format!("{}{unit}", text.trim_end_matches('0').trim_end_matches('.'))
            })
            .y_label_formatter(&|y| {
                let text = if y.abs() >= 100.0 { format!("{y:.0}") } else { format!("{y:.3}") };
                if text.contains('.') {
                    text.trim_end_matches('0').trim_end_matches('.').to_string()
                } else {
                    text
                }
            })
            .light_line_style(WHITE.mix(0.0))
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 14))
            .draw()
            .map_err(err)?;
        for (label, color, p) in series {
            if p.len() > 1 {
                let outline: Vec<(f64, f64)> = p
                    .iter()
                    .map(|&(x, _, _, hi)| (x, hi))
                    .chain(p.iter().rev().map(|&(x, _, lo, _)| (x, lo)))
                    .collect();
                chart
                    .draw_series(std::iter::once(Polygon::new(outline, color.mix(0.18))))
                    .map_err(err)?;
            }
            let c = *color;
            chart
                .draw_series(LineSeries::new(
                    p.iter().map(|&(x, m, _, _)| (x, m)),
                    c.stroke_width(2),
                ))
                .map_err(err)?
                .label(label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                });
            if p.len() == 1 {
                chart
                    .draw_series(std::iter::once(Circle::new((p[0].0, p[0].1), 3, c.filled())))
                    .map_err(err)?;
            }
        }
        if series.iter().any(|(_, _, p)| !p.is_empty()) {
            chart
                .configure_series_labels()
                .position((axes.legend)())
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.4))
                .label_font(("sans-serif", 13))
                .draw()
                .map_err(err)?;
        }
    }
    root.present().map_err(err)?;
    Ok(())
}

/// Where the legend is least in the way: learning curves rise, alpha falls.
fn legend(kind: Kind) -> fn() -> SeriesLabelPosition {
    match kind {
        Kind::Alpha => || SeriesLabelPosition::LowerLeft,
        _ => || SeriesLabelPosition::UpperLeft,
    }
}

/// Lowercase letters, digits and `.`; anything else becomes `-`.
fn slug(s: &str) -> String {
    let s: String = s
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || c == '.' { c.to_ascii_lowercase() } else { '-' })
        .collect();
    let mut out = String::new();
    for part in s.split('-').filter(|p| !p.is_empty()) {
        if !out.is_empty() {
            out.push('-');
        }
        out.push_str(part);
    }
    out
}

/// The file stem of a group's figures.
pub fn group_stem(g: &Group) -> String {
    let setting = slug(&g.setting);
    if setting.is_empty() { g.algo.clone() } else { format!("{}-{setting}", g.algo) }
}

/// Draws panels as `dir/STEM.png` and `.svg` (one panel per entry, three to a row); returns
/// the PNG's path.
///
/// # Errors
/// When a file cannot be written.
pub fn write_figure(
    dir: &Path,
    stem: &str,
    title: &str,
    panels: &[(String, Vec<Series>)],
    axes: Axes,
) -> Result<PathBuf> {
    register_font();
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let cols = panels.len().clamp(1, 3) as u32;
    let rows = panels.len().div_ceil(cols as usize) as u32;
    let size = (520 * cols, 40 + 380 * rows);
    let png = dir.join(format!("{stem}.png"));
    // The backends' errors do not name the file (on a full disk or a read-only folder).
    let cannot = |p: &Path| format!("cannot write {}", p.display());
    draw(&BitMapBackend::new(&png, size).into_drawing_area(), title, panels, axes)
        .with_context(|| cannot(&png))?;
    let svg = dir.join(format!("{stem}.svg"));
    draw(&SVGBackend::new(&svg, size).into_drawing_area(), title, panels, axes)
        .with_context(|| cannot(&svg))?;
    Ok(png)
}

/// Draws one figure of a group as `dir/STEM-KIND.png` and `.svg`; returns the PNG's path, or
/// `None` when there is nothing to draw (no `rrs:auto` run for the alpha figure, no run that
/// logs a diagnostic column).
///
/// # Errors
/// When a file cannot be written.
pub fn figure(g: &Group, kind: Kind, dir: &Path, sweep_name: &str) -> Result<Option<PathBuf>> {
    let (name, y_label) = kind.names();
    let mut panels = Vec::new();
    for t in &g.tasks {
        let mut series = Vec::new();
        for (i, v) in g.variants.iter().enumerate() {
            if kind == Kind::Alpha && v != "rrs:auto" {
                continue;
            }
            let runs = g.cell(t, v);
            if runs.is_empty() {
                continue;
            }
            let label =
                format!("{v} ({} seed{})", runs.len(), if runs.len() == 1 { "" } else { "s" });
            series.push((label, color(i), band(runs, kind)));
        }
        if !series.is_empty() {
            panels.push((t.clone(), series));
        }
    }
    if panels.iter().all(|(_, s)| s.iter().all(|(_, _, p)| p.is_empty())) {
        return Ok(None);
    }
    let title = format!(
        "{sweep_name}: {} {}{}, mean ± std over seeds",
        g.algo.to_uppercase(),
        name.replace('-', " "),
        if g.setting.is_empty() { String::new() } else { format!(" ({})", g.setting) }
    );
    let axes = Axes { x: "environment steps", y: y_label, legend: legend(kind) };
    let stem = format!("{}-{name}", group_stem(g));
    write_figure(dir, &stem, &title, &panels, axes).map(Some)
}
