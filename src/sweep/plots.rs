//! The sweep's plots, each as SVG and PNG (plotters): correct bits vs width, LUTs vs width,
//! Fmax and latency (ns) vs width, and the accuracy–cost Pareto front with the baselines.
//!
//! Text needs a font: the PNG (bitmap) backend rasterizes glyphs with `ab_glyph`, so a TrueType
//! file is loaded at run time — `$SCHLICK_FONT` if set, else DejaVu Sans from the Debian package
//! `fonts-dejavu-core` (which `scripts/install-tools.sh` installs). Without a font no plot is
//! drawn and the report says why.

use crate::fsutil::StagedPath;
use crate::sweep::row::Row;
use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

/// Font files tried in order after `$SCHLICK_FONT`.
pub const FONT_CANDIDATES: [&str; 4] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation2/LiberationSans-Regular.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
];

/// Registers a font for plotters once; returns the file used, or why none could be.
pub fn ensure_font() -> Result<String, String> {
    static FONT: OnceLock<Result<String, String>> = OnceLock::new();
    FONT.get_or_init(|| {
        let env = std::env::var("SCHLICK_FONT").ok();
        let candidates = env.iter().map(String::as_str).chain(FONT_CANDIDATES);
        for path in candidates {
            let Ok(bytes) = std::fs::read(path) else { continue };
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                return Ok(path.to_string());
            }
        }
        Err("no TrueType font found (install fonts-dejavu-core or set SCHLICK_FONT): plots not drawn".into())
    })
    .clone()
}

/// The plot files written (title, file name of the PNG) and a note on anything skipped.
#[derive(Clone, Debug, Default)]
pub struct PlotFiles {
    /// (title, PNG file name relative to the output directory).
    pub files: Vec<(String, String)>,
    /// Plots skipped and why.
    pub note: String,
}

/// Line style of a series.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Look {
    Line,
    Dashed,
}

struct Series {
    name: String,
    color: RGBColor,
    points: Vec<(f64, f64)>,
    look: Look,
    /// Text drawn beside each point (empty: none).
    tags: Vec<String>,
}

struct Panel {
    title: String,
    x_label: String,
    y_label: String,
    log_y: bool,
    log_x: bool,
    series: Vec<Series>,
}

/// Colour of a design in every plot.
fn color(design: &str) -> RGBColor {
    match design {
        "unit" => RGBColor(31, 90, 180),
        "naive_divide" => RGBColor(200, 40, 40),
        "naive_square" => RGBColor(230, 140, 0),
        "pipelined_divide" => RGBColor(140, 60, 160),
        _ => RGBColor(60, 140, 60),
    }
}

/// A person's name for a design.
fn label(design: &str) -> &'static str {
    match design {
        "unit" => "generated unit",
        "naive_divide" => "(a) naive divide",
        "naive_square" => "(b) naive square",
        "pipelined_divide" => "(d) pipelined divide",
        _ => "(c) lone W×W multiplier",
    }
}

/// The unit configurations (reciprocal/output) among the rows, in order of appearance.
fn unit_configs(rows: &[Row]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for r in rows.iter().filter(|r| r.design == "unit") {
        let name = crate::sweep::best::config_name(r);
        if !out.contains(&name) {
            out.push(name);
        }
    }
    out
}

/// Colours of the unit's configurations (the first is the unit's colour of every plot).
const UNIT_COLORS: [RGBColor; 6] = [
    RGBColor(31, 90, 180),
    RGBColor(0, 150, 160),
    RGBColor(20, 30, 100),
    RGBColor(110, 170, 235),
    RGBColor(120, 90, 200),
    RGBColor(0, 95, 110),
];

/// The rows of one design split into its plot series — (name, colour, rows) — the unit into
/// one per configuration of `configs` when there are several (with a single configuration
/// the plots look as they always did).
fn design_groups<'a>(
    rows: &'a [Row],
    design: &str,
    configs: &[String],
) -> Vec<(String, RGBColor, Vec<&'a Row>)> {
    let mine = rows.iter().filter(|r| r.design == design);
    if design != "unit" || configs.len() < 2 {
        return vec![(label(design).into(), color(design), mine.collect())];
    }
    let mine: Vec<&Row> = mine.collect();
    configs
        .iter()
        .enumerate()
        .map(|(i, name)| {
            (
                format!("{} {name}", label(design)),
                UNIT_COLORS[i % UNIT_COLORS.len()],
                mine.iter()
                    .copied()
                    .filter(|r| crate::sweep::best::config_name(r) == *name)
                    .collect(),
            )
        })
        .collect()
}

/// The series of one design against W (see [`design_groups`]).
fn design_series(
    rows: &[Row],
    design: &str,
    configs: &[String],
    y: impl Fn(&Row) -> Option<f64>,
) -> Vec<Series> {
    design_groups(rows, design, configs)
        .into_iter()
        .map(|(name, color, rows)| Series {
            name,
            color,
            points: rows
                .iter()
                .filter_map(|r| y(r).map(|v| (f64::from(r.bits), v)))
                .collect(),
            look: Look::Line,
            tags: Vec::new(),
        })
        .collect()
}

/// One axis's ticks: where they sit (plot coordinates: log10 of the value on a log axis) and
/// their labels, all written alike (see [`axis_ticks`]).
#[derive(Clone, Debug, PartialEq)]
pub struct AxisTicks {
    /// Tick positions in plot coordinates, increasing.
    pub positions: Vec<f64>,
    /// The label of each tick.
    pub labels: Vec<String>,
    /// Positions of the light grid lines between the ticks.
    pub light: Vec<f64>,
}

impl AxisTicks {
    /// The label of the tick at `position` (empty if none is there).
    pub fn label_at(&self, position: f64) -> String {
        self.positions
            .iter()
            .zip(&self.labels)
            .find(|(p, _)| (*p - position).abs() <= 1e-9 * p.abs().max(1.0))
            .map_or(String::new(), |(_, l)| l.clone())
    }

    /// The axis of plotters over [lo, hi] with these ticks as its key points.
    pub fn coord(&self, lo: f64, hi: f64) -> TickedAxis {
        TickedAxis {
            inner: (lo..hi).into(),
            bold: self.positions.clone(),
            light: self.light.clone(),
        }
    }
}

/// A linear f64 axis whose key points are given (plotters' own `WithKeyPoints` over f64 has
/// no formatter, so the mesh could not label it).
pub struct TickedAxis {
    inner: RangedCoordf64,
    bold: Vec<f64>,
    light: Vec<f64>,
}

impl Ranged for TickedAxis {
    type ValueType = f64;
    type FormatOption = DefaultFormatting;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.light.clone()
        } else {
            self.bold.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }
}

/// The fewest decimals (at most 6) that write every multiple of `step` exactly: 2 → 0,
/// 0.5 → 1, 0.25 → 2.
pub fn decimals(step: f64) -> usize {
    let step = step.abs();
    (0..6)
        .find(|&d| {
            let scaled = step * 10f64.powi(d as i32);
            (scaled - scaled.round()).abs() <= 1e-6 * scaled.max(1.0)
        })
        .unwrap_or(6)
}

/// The smallest of 1, 2, 5 × 10^k at least `raw`.
fn nice_step(raw: f64) -> f64 {
    let raw = raw.max(1e-12);
    let decade = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|&s| s >= raw * (1.0 - 1e-9))
        .unwrap_or(10.0 * decade)
}

/// Multiples of `step` within [lo, hi].
fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// Labels of tick values, every one with the same number of decimals: those `step` needs, in
/// thousands (`12k`) when the largest reaches 10 000. `-0` is written `0`.
pub fn tick_labels(values: &[f64], step: f64) -> Vec<String> {
    let top = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (scale, suffix) = if top >= 10_000.0 {
        (1000.0, "k")
    } else {
        (1.0, "")
    };
    let d = decimals(step / scale);
    values
        .iter()
        .map(|v| {
            let text = format!("{:.d$}", v / scale);
            let text = if text.trim_start_matches(['-', '0', '.']).is_empty() {
                text.trim_start_matches('-').to_string()
            } else {
                text
            };
            format!("{text}{suffix}")
        })
        .collect()
}

/// 10 to an integer power with a superscript exponent (`10⁻⁴`).
fn power_of_ten(k: i32) -> String {
    let digits: String = k
        .to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            d => ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'][d as usize - '0' as usize],
        })
        .collect();
    format!("10{digits}")
}

/// The ticks of an axis over [lo, hi] (on a log axis: exponents of ten), at most about
/// `max_count`, no closer than `min_step` on a linear axis. One rule writes every axis of
/// every plot: a linear axis steps by 1, 2 or 5 × 10^k and all its labels carry the decimals
/// of that step; a log axis ticks the decades (or 1, 2, 5 × 10^k, or 1…9 × 10^k when it spans
/// little), written with the decimals of its smallest tick, or as powers of ten (`10⁻³`) when
/// every tick is a decade and that would take more than two decimals.
pub fn axis_ticks(lo: f64, hi: f64, log: bool, max_count: usize, min_step: f64) -> AxisTicks {
    let max_count = max_count.max(2);
    if !log {
        let step = nice_step(((hi - lo) / max_count as f64).max(min_step));
        let values = multiples(lo, hi, step);
        return AxisTicks {
            labels: tick_labels(&values, step),
            light: multiples(lo, hi, step / 2.0),
            positions: values,
        };
    }
    let decades: Vec<i32> = ((lo - 1e-9).ceil() as i32..=(hi + 1e-9).floor() as i32).collect();
    let within = |mantissas: &[f64]| -> Vec<f64> {
        let mut out = Vec::new();
        for k in (lo.floor() as i32)..=(hi.ceil() as i32) {
            for &m in mantissas {
                let v = m * 10f64.powi(k);
                if (lo - 1e-9..=hi + 1e-9).contains(&v.log10()) {
                    out.push(v);
                }
            }
        }
        out
    };
    let every = decades.len().div_ceil(max_count).max(1);
    let decade_values: Vec<f64> = decades
        .iter()
        .filter(|k| k.rem_euclid(every as i32) == 0)
        .map(|&k| 10f64.powi(k))
        .collect();
    let values = [
        decade_values,
        within(&[1.0, 2.0, 5.0]),
        within(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]),
    ]
    .into_iter()
    .find(|v| v.len() >= 3)
    .unwrap_or_else(|| {
        let (a, b) = (10f64.powf(lo), 10f64.powf(hi));
        let step = nice_step((b - a) / 5.0);
        multiples(a, b, step)
            .into_iter()
            .filter(|&v| v > 0.0)
            .collect()
    });
    let smallest = values.iter().copied().fold(f64::INFINITY, f64::min);
    let all_decades = values.iter().all(|v| {
        let k = v.log10();
        (k - k.round()).abs() < 1e-9
    });
    let labels = if all_decades && (decimals(smallest) > 2 || smallest >= 1e5) {
        values
            .iter()
            .map(|v| power_of_ten(v.log10().round() as i32))
            .collect()
    } else {
        tick_labels(&values, smallest)
    };
    let light = if decades.len() <= 6 {
        within(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0])
    } else {
        decades.iter().map(|&k| 10f64.powi(k)).collect()
    };
    AxisTicks {
        positions: values.iter().map(|v| v.log10()).collect(),
        labels,
        light: light.iter().map(|v| v.log10()).collect(),
    }
}

fn bounds(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    lo.is_finite().then_some((lo, hi))
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let tx = |v: f64| if panel.log_x { v.max(1e-9).log10() } else { v };
    let ty = |v: f64| if panel.log_y { v.max(1e-9).log10() } else { v };
    let all = || panel.series.iter().flat_map(|s| s.points.iter());
    let (x0, x1) = bounds(all().map(|p| tx(p.0))).unwrap_or((0.0, 1.0));
    let (y0, y1) = bounds(all().map(|p| ty(p.1))).unwrap_or((0.0, 1.0));
    let pad = |lo: f64, hi: f64, log: bool| {
        // Headroom above the data keeps the legend (upper left) off the points.
        if log {
            (lo.floor() - 0.05, hi + 0.9)
        } else {
            let span = (hi - lo).max(1e-9);
            let low = lo - 0.08 * span;
            (if lo >= 0.0 { low.max(0.0) } else { low }, hi + 0.45 * span)
        }
    };
    let (x0, x1) = if panel.log_x {
        (x0 - 0.1, x1 + 0.15)
    } else {
        (x0 - 0.5, x1 + 0.5)
    };
    let (y0, y1) = pad(y0, y1, panel.log_y);
    let xt = axis_ticks(x0, x1, panel.log_x, 12, if panel.log_x { 0.0 } else { 1.0 });
    let yt = axis_ticks(y0, y1, panel.log_y, 10, 0.0);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 26))
        .margin(14)
        .x_label_area_size(56)
        .y_label_area_size(78)
        .build_cartesian_2d(xt.coord(x0, x1), yt.coord(y0, y1))
        .map_err(err)?;
    let xf = |v: &f64| xt.label_at(*v);
    let yf = |v: &f64| yt.label_at(*v);
    chart
        .configure_mesh()
        .x_desc(&panel.x_label)
        .y_desc(&panel.y_label)
        .label_style(("sans-serif", 18))
        .axis_desc_style(("sans-serif", 20))
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
    for s in &panel.series {
        if s.points.is_empty() {
            continue;
        }
        let pts: Vec<(f64, f64)> = s.points.iter().map(|&(x, y)| (tx(x), ty(y))).collect();
        let color = s.color;
        let style = ShapeStyle::from(&color).stroke_width(3);
        let anno = match s.look {
            Look::Line => {
                chart
                    .draw_series(pts.iter().map(|&p| Circle::new(p, 5, color.filled())))
                    .map_err(err)?;
                chart
                    .draw_series(LineSeries::new(pts.clone(), style))
                    .map_err(err)?
            }
            Look::Dashed => chart
                .draw_series(DashedLineSeries::new(pts.clone(), 10, 6, style))
                .map_err(err)?,
        };
        anno.label(s.name.clone()).legend(move |(x, y)| {
            PathElement::new(
                vec![(x, y), (x + 24, y)],
                ShapeStyle::from(&color).stroke_width(3),
            )
        });
        for (&p, tag) in pts.iter().zip(&s.tags) {
            chart
                .draw_series(std::iter::once(Text::new(
                    tag.clone(),
                    p,
                    ("sans-serif", 15).into_font().color(&color),
                )))
                .map_err(err)?;
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(("sans-serif", 18))
        .draw()
        .map_err(err)?;
    Ok(())
}

fn render<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, panels: &[Panel]) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((1, panels.len()));
    for (area, panel) in areas.iter().zip(panels) {
        draw_panel(area, panel)?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Writes `stem.svg` and `stem.png` into `dir` (each through a temporary name and a rename).
fn write_plot(dir: &Path, stem: &str, panels: &[Panel]) -> Result<(), String> {
    let size = (1100 * panels.len() as u32, 700);
    let svg = StagedPath::new(&dir.join(format!("{stem}.svg"))).map_err(|e| e.to_string())?;
    let png = StagedPath::new(&dir.join(format!("{stem}.png"))).map_err(|e| e.to_string())?;
    render(
        SVGBackend::new(svg.path(), size).into_drawing_area(),
        panels,
    )?;
    render(
        BitMapBackend::new(png.path(), size).into_drawing_area(),
        panels,
    )?;
    svg.place().map_err(|e| e.to_string())?;
    png.place().map_err(|e| e.to_string())
}

/// Draws every plot of the sweep into `out`; plots without data are skipped (and named in
/// the note).
pub fn write_all(rows: &[Row], out: &Path) -> Result<PlotFiles, String> {
    let mut files = PlotFiles::default();
    if let Err(e) = ensure_font() {
        files.note = e;
        return Ok(files);
    }
    let lobe_designs = ["unit", "naive_divide", "naive_square", "pipelined_divide"];
    let all_designs = [
        "unit",
        "naive_divide",
        "naive_square",
        "multiplier",
        "pipelined_divide",
    ];
    let mut skipped: Vec<String> = Vec::new();
    let mut flows: Vec<(&str, &str)> = Vec::new();
    for r in rows {
        if !flows.iter().any(|f| f.0 == r.flow) {
            flows.push((&r.flow, &r.target));
        }
    }
    let first_flow = flows.first().map_or("", |f| f.0);
    let configs = unit_configs(rows);

    // 1. Correct bits vs width (target-independent: the first flow's rows).
    let acc_rows: Vec<Row> = rows
        .iter()
        .filter(|r| r.flow == first_flow)
        .cloned()
        .collect();
    let mut series: Vec<Series> = lobe_designs
        .iter()
        .flat_map(|d| design_series(&acc_rows, d, &configs, |r| r.correct_bits))
        .collect();
    let mut widths: Vec<f64> = acc_rows
        .iter()
        .filter(|r| r.design == "unit")
        .map(|r| f64::from(r.bits))
        .collect();
    widths.dedup();
    // correct bits are absolute: W is the faithful line of fixed point only.
    let floats = acc_rows
        .iter()
        .any(|r| r.design == "unit" && r.output.as_deref().is_some_and(|o| o != "fixed"));
    series.push(Series {
        name: if floats {
            "W (fixed point faithful: error ≤ 1 ulp)".into()
        } else {
            "W (faithful: error ≤ 1 ulp)".into()
        },
        color: RGBColor(90, 90, 90),
        points: widths.iter().map(|&w| (w, w)).collect(),
        look: Look::Dashed,
        tags: Vec::new(),
    });
    let mut plots: Vec<(String, String, Vec<Panel>)> = vec![(
        "error_bits".into(),
        "Correct bits vs width".into(),
        vec![Panel {
            title: "Correct fraction bits = −log2(max |error|)".into(),
            x_label: "W (input UQ1.W, output W fraction bits)".into(),
            y_label: "correct bits".into(),
            log_y: false,
            log_x: false,
            series,
        }],
    )];

    for (flow, target_name) in flows {
        let target = crate::eda::target::Target::parse(target_name).ok();
        let gates = target.is_some_and(|t| t.is_gates());
        let frows: Vec<Row> = rows.iter().filter(|r| r.flow == flow).cloned().collect();
        let area = |r: &Row| -> Option<f64> {
            if gates {
                r.nand2_eq
            } else {
                r.luts.map(|v| v as f64)
            }
        };
        let device = target.map_or(String::new(), |t| t.device().to_string());

        // 2. Area vs width.
        let mut luts: Vec<Series> = all_designs
            .iter()
            .flat_map(|d| design_series(&frows, d, &configs, area))
            .filter(|s| !s.points.is_empty())
            .collect();
        if luts.is_empty() {
            skipped.push(format!(
                "area vs width on {flow} (no synthesis data: run with --synth)"
            ));
        } else {
            if let (Some(cap), Some((lo, hi))) = (
                target.and_then(|t| t.capacity().luts),
                bounds(frows.iter().map(|r| f64::from(r.bits))),
            ) {
                luts.push(Series {
                    name: format!("{device}: {cap} LUT4 sites"),
                    color: RGBColor(120, 120, 120),
                    points: vec![(lo, cap as f64), (hi, cap as f64)],
                    look: Look::Dashed,
                    tags: Vec::new(),
                });
            }
            plots.push((
                format!("area-{flow}"),
                format!("Area vs width on {flow}"),
                vec![Panel {
                    title: if gates {
                        "Area: NAND2 equivalents (generic gates, flip-flops included)".into()
                    } else {
                        format!("Area: LUT4 sites on {device} (Yosys)")
                    },
                    x_label: "W".into(),
                    y_label: if gates {
                        "NAND2 equivalents (log scale)".into()
                    } else {
                        "LUTs (log scale)".into()
                    },
                    log_y: true,
                    log_x: false,
                    series: luts,
                }],
            ));
        }

        // 3. Fmax and latency in ns vs width (gates: depth in gate levels).
        if gates {
            let depth: Vec<Series> = all_designs
                .iter()
                .flat_map(|d| design_series(&frows, d, &configs, |r| r.depth.map(f64::from)))
                .filter(|s| !s.points.is_empty())
                .collect();
            if !depth.is_empty() {
                plots.push((
                    format!("depth-{flow}"),
                    format!("Logic depth vs width on {flow}"),
                    vec![Panel {
                        title: "Gate levels of the slowest stage (registers cut paths)".into(),
                        x_label: "W".into(),
                        y_label: "gate levels (log scale)".into(),
                        log_y: true,
                        log_x: false,
                        series: depth,
                    }],
                ));
            }
        } else {
            let fmax: Vec<Series> = all_designs
                .iter()
                .flat_map(|d| design_series(&frows, d, &configs, |r| r.fmax_mhz))
                .filter(|s| !s.points.is_empty())
                .collect();
            let lat: Vec<Series> = all_designs
                .iter()
                .flat_map(|d| design_series(&frows, d, &configs, |r| r.latency_ns))
                .filter(|s| !s.points.is_empty())
                .collect();
            if fmax.is_empty() {
                skipped.push(format!(
                    "Fmax and latency vs width on {flow} (no place-and-route data)"
                ));
            } else {
                plots.push((
                    format!("fmax_latency-{flow}"),
                    format!("Fmax and latency vs width on {flow}"),
                    vec![
                        Panel {
                            title: format!("Fmax on {device} (no point: does not fit)"),
                            x_label: "W".into(),
                            y_label: "Fmax (MHz)".into(),
                            log_y: false,
                            log_x: false,
                            series: fmax,
                        },
                        Panel {
                            title: "Latency = cycles / Fmax (no point: does not fit)".into(),
                            x_label: "W".into(),
                            y_label: "latency (ns, log scale)".into(),
                            log_y: true,
                            log_x: false,
                            series: lat,
                        },
                    ],
                ));
            }
        }

        // 4. Pareto: correct bits vs area.
        let pareto: Vec<Series> = lobe_designs
            .iter()
            .flat_map(|d| design_groups(&frows, d, &configs))
            .map(|(name, color, rows)| {
                let mut pts: Vec<(f64, f64, u32)> = rows
                    .iter()
                    .filter_map(|r| Some((area(r)?, r.correct_bits?, r.bits)))
                    .collect();
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                Series {
                    name,
                    color,
                    points: pts.iter().map(|p| (p.0, p.1)).collect(),
                    look: Look::Line,
                    tags: pts.iter().map(|p| format!(" W={}", p.2)).collect(),
                }
            })
            .filter(|s| !s.points.is_empty())
            .collect();
        if pareto.is_empty() {
            skipped.push(format!(
                "accuracy–cost Pareto on {flow} (no synthesis data)"
            ));
        } else {
            plots.push((
                format!("pareto-{flow}"),
                format!("Accuracy–cost Pareto front on {flow}"),
                vec![Panel {
                    title: format!("Accuracy vs area on {device}: up and left is better"),
                    x_label: if gates {
                        "NAND2 equivalents (log scale)".into()
                    } else {
                        "LUTs (log scale)".into()
                    },
                    y_label: "correct bits".into(),
                    log_y: false,
                    log_x: true,
                    series: pareto,
                }],
            ));
        }
    }

    for (stem, title, panels) in plots {
        write_plot(out, &stem, &panels)?;
        files.files.push((title, format!("{stem}.png")));
    }
    if !skipped.is_empty() {
        files.note = format!("Not drawn: {}.", skipped.join("; "));
    }
    Ok(files)
}
