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

fn nice(v: f64) -> String {
    if v.abs() < 1e-12 {
        "0".into()
    } else if v >= 10_000.0 {
        format!("{:.0}k", v / 1000.0)
    } else if v >= 1000.0 {
        format!("{:.1}k", v / 1000.0)
    } else if v >= 10.0 {
        format!("{v:.0}")
    } else if v >= 1.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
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
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 26))
        .margin(14)
        .x_label_area_size(56)
        .y_label_area_size(78)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    let log_x = panel.log_x;
    let log_y = panel.log_y;
    let xf = move |v: &f64| {
        if log_x {
            nice(10f64.powf(*v))
        } else if (v - v.round()).abs() < 1e-6 {
            format!("{v:.0}")
        } else {
            String::new()
        }
    };
    let yf = move |v: &f64| {
        if log_y {
            nice(10f64.powf(*v))
        } else {
            nice(*v)
        }
    };
    chart
        .configure_mesh()
        .x_desc(&panel.x_label)
        .y_desc(&panel.y_label)
        .label_style(("sans-serif", 18))
        .axis_desc_style(("sans-serif", 20))
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .x_labels(12)
        .y_labels(10)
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
        let gates = target == Some(crate::eda::target::Target::Gates);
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
