//! Plots of the comparison, each as SVG and PNG (plotters): the four lobes divided by their
//! peak against ψ at a few exponents, on a linear and on a log scale (the tail shows on the
//! log scale), and the equivalent Phong exponent against n.
//!
//! Everything is drawn in memory first (SVG into a string, PNG into a buffer encoded here);
//! the same form and n_max give the same bytes. Text uses the font of [`crate::sweep::plots`].

use super::{LobeModel, MODELS, TAIL_LEVEL, equivalent_phong_n, half_width, level_angle};
use crate::math::reference::Form;
use crate::sweep::plots::axis_ticks;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::f64::consts::FRAC_PI_2;

/// The exponents whose lobe shapes are drawn when none are asked for (those within 1..=n_max).
pub const SHAPE_EXPONENTS: [f64; 3] = [10.0, 100.0, 1000.0];
/// Most lobe-shape panels in one figure; a longer list is thinned (see [`shape_exponents`]).
pub const MAX_SHAPE_PANELS: usize = 6;
/// Lowest value shown on the log scale, relative to the peak.
pub const LOG_FLOOR: f64 = 1e-4;
/// Pixel size of one panel.
const PANEL: (u32, u32) = (700, 560);
/// Points per curve.
const POINTS: usize = 600;

/// Colour of a lobe in every plot.
fn color(model: LobeModel) -> RGBColor {
    match model {
        LobeModel::Phong => RGBColor(40, 40, 40),
        LobeModel::Schlick => RGBColor(200, 40, 40),
        LobeModel::Modified => RGBColor(31, 90, 180),
        LobeModel::Gauss => RGBColor(60, 140, 60),
    }
}

/// Legend text of a lobe.
fn label(model: LobeModel, form: Form) -> String {
    match model {
        LobeModel::Phong => "Phong cosⁿψ".into(),
        LobeModel::Schlick => "Schlick c/(n−nc+c)".into(),
        LobeModel::Modified => format!("modified ({})", form.name()),
        LobeModel::Gauss => "Gauss exp(−nψ²/2)".into(),
    }
}

/// One curve.
struct Curve {
    model: LobeModel,
    points: Vec<(f64, f64)>,
}

/// One chart: title, axes, scale and curves.
struct Chart {
    title: String,
    x_label: String,
    y_label: String,
    x_range: (f64, f64),
    y_range: (f64, f64),
    log_x: bool,
    log_y: bool,
    /// Legend in the upper left (else upper right).
    legend_left: bool,
    curves: Vec<Curve>,
}

type DrawResult = Result<(), String>;

fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &Chart,
    form: Form,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let tx = |v: f64| if chart.log_x { v.log10() } else { v };
    let ty = |v: f64| if chart.log_y { v.log10() } else { v };
    let (x0, x1) = (tx(chart.x_range.0), tx(chart.x_range.1));
    let (y0, y1) = (ty(chart.y_range.0), ty(chart.y_range.1));
    let xt = axis_ticks(x0, x1, chart.log_x, 10, 0.0);
    let yt = axis_ticks(y0, y1, chart.log_y, 10, 0.0);
    let mut ctx = ChartBuilder::on(area)
        .caption(&chart.title, ("sans-serif", 24))
        .margin(14)
        .x_label_area_size(52)
        .y_label_area_size(72)
        .build_cartesian_2d(xt.coord(x0, x1), yt.coord(y0, y1))
        .map_err(err)?;
    let xf = |v: &f64| xt.label_at(*v);
    let yf = |v: &f64| yt.label_at(*v);
    ctx.configure_mesh()
        .x_desc(&chart.x_label)
        .y_desc(&chart.y_label)
        .label_style(("sans-serif", 17))
        .axis_desc_style(("sans-serif", 19))
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
    for curve in &chart.curves {
        let c = color(curve.model);
        let style = ShapeStyle::from(&c).stroke_width(3);
        let pts: Vec<(f64, f64)> = curve.points.iter().map(|&(x, y)| (tx(x), ty(y))).collect();
        let anno = if curve.model == LobeModel::Phong {
            ctx.draw_series(DashedLineSeries::new(pts, 10, 6, style))
                .map_err(err)?
        } else {
            ctx.draw_series(LineSeries::new(pts, style)).map_err(err)?
        };
        anno.label(label(curve.model, form)).legend(move |(x, y)| {
            PathElement::new(
                vec![(x, y), (x + 24, y)],
                ShapeStyle::from(&c).stroke_width(3),
            )
        });
    }
    ctx.configure_series_labels()
        .position(if chart.legend_left {
            SeriesLabelPosition::UpperLeft
        } else {
            SeriesLabelPosition::UpperRight
        })
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(("sans-serif", 17))
        .draw()
        .map_err(err)?;
    Ok(())
}

fn render<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    charts: &[Chart],
    form: Form,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((1, charts.len()));
    for (area, chart) in areas.iter().zip(charts) {
        draw_chart(area, chart, form)?;
    }
    root.present().map_err(|e| e.to_string())
}

/// The SVG text and PNG bytes of a row of charts.
fn draw(charts: &[Chart], form: Form) -> Result<(Vec<u8>, Vec<u8>), String> {
    let size = (PANEL.0 * charts.len() as u32, PANEL.1);
    let mut svg = String::new();
    render(
        SVGBackend::with_string(&mut svg, size).into_drawing_area(),
        charts,
        form,
    )?;
    let mut rgb = vec![0u8; size.0 as usize * size.1 as usize * 3];
    render(
        BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area(),
        charts,
        form,
    )?;
    let mut png_bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut png_bytes, size.0, size.1);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Balanced);
        let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
        writer.write_image_data(&rgb).map_err(|e| e.to_string())?;
    }
    Ok((svg.into_bytes(), png_bytes))
}

/// The shape g/g(0) of every lobe on [0, x_max] degrees, cut below `floor`.
fn shapes(form: Form, n: f64, x_max_deg: f64, floor: f64) -> Vec<Curve> {
    MODELS
        .iter()
        .map(|&model| {
            let peak = model.peak(form, n);
            let points = (0..=POINTS)
                .map(|k| x_max_deg * k as f64 / POINTS as f64)
                .map(|deg| (deg, model.at_angle(form, deg.to_radians(), n) / peak))
                .take_while(|&(_, y)| y >= floor)
                .collect();
            Curve { model, points }
        })
        .collect()
}

/// Exponents 1..=n_max on a roughly geometric grid (about 40 per decade, each integer once).
fn exponent_grid(n_max: u32) -> Vec<f64> {
    let mut out: Vec<u32> = Vec::new();
    let steps = (f64::from(n_max).log10() * 40.0).ceil() as u32;
    for k in 0..=steps {
        let n = 10f64
            .powf(f64::from(n_max).log10() * f64::from(k) / f64::from(steps.max(1)))
            .round() as u32;
        let n = n.clamp(1, n_max);
        if out.last() != Some(&n) {
            out.push(n);
        }
    }
    out.into_iter().map(f64::from).collect()
}

/// The exponents that get a lobe-shape panel: the distinct values of `ns` in increasing
/// order, or, when there are more than [`MAX_SHAPE_PANELS`], that many of them spread evenly
/// on a log scale (the smallest and the largest kept).
pub fn shape_exponents(ns: &[f64]) -> Vec<f64> {
    let mut distinct: Vec<f64> = ns.iter().copied().filter(|n| n.is_finite()).collect();
    distinct.sort_by(f64::total_cmp);
    distinct.dedup();
    if distinct.len() <= MAX_SHAPE_PANELS {
        return distinct;
    }
    let (lo, hi) = (distinct[0].log10(), distinct[distinct.len() - 1].log10());
    let mut picked: Vec<f64> = Vec::new();
    for k in 0..MAX_SHAPE_PANELS {
        let target = lo + (hi - lo) * k as f64 / (MAX_SHAPE_PANELS - 1) as f64;
        let nearest = distinct
            .iter()
            .copied()
            .filter(|n| !picked.contains(n))
            .min_by(|a, b| {
                (a.log10() - target)
                    .abs()
                    .total_cmp(&(b.log10() - target).abs())
            })
            .expect("more exponents than panels");
        picked.push(nearest);
    }
    picked.sort_by(f64::total_cmp);
    picked
}

/// Every plot as (file name, bytes): `lobes_linear`, `lobes_log` and `equivalent_phong_n`,
/// each `.svg` and `.png`. The shapes are drawn at the exponents `ns` (one panel each, see
/// [`shape_exponents`]); the equivalent Phong exponent over 1..=n_max.
pub fn plots(form: Form, ns: &[f64], n_max: u32) -> Result<Vec<(String, Vec<u8>)>, String> {
    crate::sweep::plots::ensure_font()?;
    let ns = shape_exponents(ns);
    let ns = if ns.is_empty() {
        vec![f64::from(n_max)]
    } else {
        ns
    };
    let tail_deg = |model: LobeModel, n: f64| {
        level_angle(|p| model.at_angle(form, p, n), TAIL_LEVEL)
            .unwrap_or(FRAC_PI_2)
            .to_degrees()
    };
    let mut linear = Vec::new();
    let mut log = Vec::new();
    for &n in &ns {
        // Linear: the epicentre and the shoulder, three Phong tail angles wide.
        let x_lin = (3.0 * tail_deg(LobeModel::Phong, n)).min(90.0);
        linear.push(Chart {
            title: format!("n = {n}: lobe / its peak"),
            x_label: "ψ (degrees) between R and V".into(),
            y_label: "g(ψ) / g(0)".into(),
            x_range: (0.0, x_lin),
            y_range: (0.0, 1.05),
            log_x: false,
            log_y: false,
            legend_left: false,
            curves: shapes(form, n, x_lin, 0.0),
        });
        // Log: out to the widest 1 % tail.
        let widest = MODELS
            .iter()
            .map(|&m| tail_deg(m, n))
            .fold(0.0f64, f64::max);
        let x_log = (1.15 * widest).min(90.0);
        log.push(Chart {
            title: format!("n = {n}: lobe / its peak, log scale"),
            x_label: "ψ (degrees) between R and V".into(),
            y_label: "g(ψ) / g(0)".into(),
            x_range: (0.0, x_log),
            y_range: (LOG_FLOOR, 1.5),
            log_x: false,
            log_y: true,
            legend_left: false,
            curves: shapes(form, n, x_log, LOG_FLOOR),
        });
    }
    let grid = exponent_grid(n_max);
    let equivalent: Vec<Curve> = MODELS
        .iter()
        .map(|&model| Curve {
            model,
            points: grid
                .iter()
                .filter_map(|&n| half_width(model, form, n).map(|h| (n, equivalent_phong_n(h))))
                .collect(),
        })
        .collect();
    let y_hi = equivalent
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.1))
        .fold(1.0f64, f64::max);
    let y_lo = equivalent
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.1))
        .fold(1.0f64, f64::min);
    let eq_chart = Chart {
        title: "Phong exponent with the same half-width".into(),
        x_label: "n".into(),
        y_label: "equivalent Phong n".into(),
        x_range: (1.0, f64::from(n_max).max(2.0)),
        y_range: (y_lo * 0.8, y_hi * 1.6),
        log_x: true,
        log_y: true,
        legend_left: true,
        curves: equivalent,
    };
    let mut files = Vec::new();
    for (stem, charts) in [
        ("lobes_linear", linear),
        ("lobes_log", log),
        ("equivalent_phong_n", vec![eq_chart]),
    ] {
        let (svg, png) = draw(&charts, form)?;
        files.push((format!("{stem}.svg"), svg));
        files.push((format!("{stem}.png"), png));
    }
    Ok(files)
}
