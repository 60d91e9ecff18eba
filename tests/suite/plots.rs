//! The pictures (issue 23, item 8): every axis of every plot writes its labels alike, the
//! heat-map colour bar keeps its tick marks off their labels, the label font has no two
//! glyphs alike (`W` is not `H`), and `compare --out` draws exactly the exponents asked for.

use crate::common;

use schlick_rtl::compare::plot::{MAX_SHAPE_PANELS, shape_exponents};
use schlick_rtl::scene::image::{self, FONT, Rgb8, glyph};
use schlick_rtl::sweep::plots::{axis_ticks, decimals, ensure_font, tick_labels};
use std::collections::BTreeMap;
use std::path::Path;

/// How a label is written: its decimals and its suffix, or `pow` for a power of ten (`10⁻³`).
fn form(label: &str) -> String {
    if label.starts_with("10") && label.chars().skip(2).any(|c| "⁰¹²³⁴⁵⁶⁷⁸⁹⁻".contains(c))
    {
        return "pow".into();
    }
    let suffix: String = label
        .chars()
        .rev()
        .take_while(|c| c.is_alphabetic())
        .collect();
    let number = label.trim_end_matches(char::is_alphabetic);
    let decimals = number.split_once('.').map_or(0, |(_, f)| f.len());
    format!("{decimals} decimals{suffix}")
}

/// Asserts that every label of one axis is written alike.
fn alike(labels: &[String], what: &str) {
    let forms: Vec<String> = labels.iter().map(|l| form(l)).collect();
    assert!(
        forms.windows(2).all(|w| w[0] == w[1]),
        "{what}: labels written differently: {labels:?}"
    );
}

/// The decimals of an axis come from its tick step (a pure function of the step).
#[test]
fn decimals_come_from_the_tick_step() {
    for (step, want) in [
        (1.0, 0),
        (2.0, 0),
        (5.0, 0),
        (1000.0, 0),
        (0.5, 1),
        (0.2, 1),
        (0.1, 1),
        (0.25, 2),
        (0.05, 2),
        (0.001, 3),
    ] {
        assert_eq!(decimals(step), want, "step {step}");
    }
    // The labels of error_bits.png's y axis once read 16, 14, 12, 10, 8.0, 6.0.
    let labels = tick_labels(&[6.0, 8.0, 10.0, 12.0, 14.0, 16.0], 2.0);
    assert_eq!(labels, ["6", "8", "10", "12", "14", "16"]);
    let labels = tick_labels(&[0.0, 0.5, 1.0, 1.5], 0.5);
    assert_eq!(labels, ["0.0", "0.5", "1.0", "1.5"]);
    let labels = tick_labels(&[-0.000_000_1, 0.2], 0.2);
    assert_eq!(labels, ["0.0", "0.2"], "no -0.0");
    let labels = tick_labels(&[0.0, 5000.0, 10_000.0, 15_000.0], 5000.0);
    assert_eq!(labels, ["0k", "5k", "10k", "15k"]);
}

/// Reproduces the mixed formats (`10` beside `8.0`): on any range, linear or log, an axis's
/// labels share one form, stand for their tick values, and increase.
#[test]
fn every_axis_writes_its_labels_alike() {
    let ranges = [
        (5.6, 13.4),
        (0.0, 1.05),
        (-0.3, 0.7),
        (0.0, 90.0),
        (7.5, 10.5),
        (120.0, 240.0),
        (0.0, 21_000.0),
        (3.1, 3.2),
    ];
    for (lo, hi) in ranges {
        let t = axis_ticks(lo, hi, false, 10, 0.0);
        assert!(t.positions.len() >= 2, "{lo}..{hi}: {t:?}");
        assert!(t.positions.windows(2).all(|w| w[0] < w[1]), "{t:?}");
        assert!(
            t.positions
                .iter()
                .all(|p| (lo - 1e-9..=hi + 1e-9).contains(p))
        );
        alike(&t.labels, &format!("linear {lo}..{hi}"));
        for (p, l) in t.positions.iter().zip(&t.labels) {
            let (number, k) = match l.strip_suffix('k') {
                Some(n) => (n, 1000.0),
                None => (l.as_str(), 1.0),
            };
            let v: f64 = number.parse().unwrap();
            assert!((v * k - p).abs() <= 1e-6 * p.abs().max(1.0), "{l} at {p}");
        }
    }
    // Log axes over exponents of ten: the lobes down to 10⁻⁴, LUTs, the equivalent n, and
    // spans of less than a decade.
    for (lo, hi) in [
        (-4.0, 0.18),
        (1.9, 4.4),
        (0.0, 3.2),
        (-0.2, 3.5),
        (2.5, 3.3),
        (2.48, 2.78),
        (-1.5, -0.2),
    ] {
        let t = axis_ticks(lo, hi, true, 10, 0.0);
        assert!(t.positions.len() >= 2, "log {lo}..{hi}: {t:?}");
        assert!(t.positions.windows(2).all(|w| w[0] < w[1]), "{t:?}");
        alike(&t.labels, &format!("log {lo}..{hi}"));
    }
    // A W axis steps by whole widths.
    let w = axis_ticks(7.5, 10.5, false, 12, 1.0);
    assert_eq!(w.labels, ["8", "9", "10"]);
}

/// The y tick labels of an SVG plot, per panel (plotters writes them right-aligned).
fn y_labels(svg: &Path) -> BTreeMap<String, Vec<String>> {
    let text = std::fs::read_to_string(svg).unwrap();
    let mut out: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let mut lines = text.lines();
    while let Some(line) = lines.next() {
        if line.starts_with("<text") && line.contains("text-anchor=\"end\"") {
            let x = line
                .split("x=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap();
            let label = lines.next().unwrap().trim().to_string();
            out.entry(x.to_string()).or_default().push(label);
        }
    }
    out
}

/// Reproduces `16, 14, 12, 10, 8.0, 6.0` on error_bits.png and `0, 0.2, …, 1` on the compare
/// plots: in the files the tool writes, every y axis writes its labels alike.
#[test]
fn plots_written_by_the_tool_label_their_axes_alike() {
    if ensure_font().is_err() {
        eprintln!("no font: plots not drawn, test skipped");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let sweep = dir.path().join("sweep");
    let status = common::bin()
        .args(["sweep", "--bits", "8,10", "--target", "gates", "--out"])
        .arg(&sweep)
        .stdout(std::process::Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
    let compare = dir.path().join("compare");
    let status = common::bin()
        .args(["compare", "--n", "10,100", "--out"])
        .arg(&compare)
        .stdout(std::process::Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
    for svg in [
        sweep.join("error_bits.svg"),
        compare.join("lobes_linear.svg"),
        compare.join("lobes_log.svg"),
        compare.join("equivalent_phong_n.svg"),
    ] {
        let axes = y_labels(&svg);
        assert!(!axes.is_empty(), "{}: no y labels found", svg.display());
        for (x, labels) in axes {
            assert!(labels.len() >= 3, "{} at x={x}: {labels:?}", svg.display());
            alike(&labels, &format!("{} at x={x}", svg.display()));
        }
    }
}

/// Reproduces the colour bar's `-1`: a tick mark ran into its label. Renders the bar and
/// checks that between each tick mark's end and the first inked pixel of its label there
/// are at least 2 px of background.
#[test]
fn colour_bar_ticks_stand_apart_from_their_labels() {
    const INK: [u8; 3] = [255, 255, 255];
    for full in [1u8, 4, 9, 65, 255] {
        let heat = Rgb8::filled(40, 400, [0, 0, 0]);
        let out = image::with_colour_bar(&heat, full);
        let ground = out.get(out.width - 1, out.height - 1);
        // The bar: the columns right of the heat-map holding a colour neither ground nor ink.
        let bar: Vec<u32> = (heat.width..out.width)
            .filter(|&x| {
                (0..out.height).any(|y| {
                    let p = out.get(x, y);
                    p != ground && p != INK
                })
            })
            .collect();
        let (bar_left, bar_right) = (bar[0], *bar.last().unwrap());
        let ticks: Vec<u32> = (0..out.height)
            .filter(|&y| {
                let at_bar = out.get(bar_left, y);
                at_bar != ground && at_bar != INK && out.get(bar_right + 1, y) == INK
            })
            .collect();
        assert_eq!(ticks.len(), image::ticks(full).len(), "full scale {full}");
        for y in ticks {
            let mut end = bar_right + 1;
            while out.get(end + 1, y) == INK {
                end += 1;
            }
            let band = y.saturating_sub(10)..(y + 11).min(out.height);
            let first = band
                .flat_map(|r| {
                    let from = if r == y { end + 1 } else { bar_right + 1 };
                    (from..out.width).find(|&x| out.get(x, r) == INK)
                })
                .min()
                .expect("a tick has a label");
            let gap = first - end - 1;
            assert!(
                gap >= 2,
                "full scale {full}, tick at row {y}: {gap} px between the mark and its label"
            );
            assert!((end + 1..first).all(|x| out.get(x, y) == ground));
        }
    }
}

/// Dots in which two glyphs differ.
fn distance(a: &[u8], b: &[u8]) -> u32 {
    a.iter().zip(b).map(|(x, y)| (x ^ y).count_ones()).sum()
}

/// Reproduces `H=6` in strip.png (the 3×5 font drew `W` two dots away from `H`): no two
/// glyphs of the font differ in fewer than 3 dots, and every character the labels use has one.
#[test]
fn no_two_glyphs_look_alike() {
    const K: u32 = 3;
    for (i, (a, ga)) in FONT.iter().enumerate() {
        for (b, gb) in &FONT[i + 1..] {
            assert_ne!(a, b, "{a} twice");
            let d = distance(ga, gb);
            assert!(d >= K, "{a} and {b} differ in {d} dots (fewer than {K})");
        }
    }
    // The strip's labels and caption, the colour bar's title and numbers.
    let used = "W=0123456789 EXACT ERROR LEVELS TOP: THE MODEL AT EACH WIDTH W, AND EXACT; \
                CROP 80X60 AT (395,212), ZOOM 3. BOTTOM: PER-PIXEL ERROR AGAINST EXACT, \
                BLACK = 0, BRIGHTEST = 4 OR MORE OUTPUT LEVELS (8-BIT).";
    for c in used.chars().filter(|c| *c != ' ') {
        assert!(glyph(c).is_some(), "no glyph for {c:?}");
    }
    assert_eq!(glyph('w'), glyph('W'), "lower case is drawn as upper case");
    assert!(distance(&glyph('W').unwrap(), &glyph('H').unwrap()) >= K);
}

/// The `n = …: lobe / its peak` panel titles of a compare SVG, in order.
fn panel_titles(svg: &Path) -> Vec<String> {
    std::fs::read_to_string(svg)
        .unwrap()
        .lines()
        .filter_map(|l| l.trim().strip_prefix("n = "))
        .filter_map(|l| {
            l.split_once(": lobe / its peak")
                .map(|(n, _)| n.to_string())
        })
        .collect()
}

/// Width of a PNG, from its header.
fn png_width(path: &Path) -> u32 {
    let bytes = std::fs::read(path).unwrap();
    u32::from_be_bytes(bytes[16..20].try_into().unwrap())
}

/// Reproduces `compare --n 10,100 --out DIR` drawing panels for 10, 100 and 1000: the shape
/// plots have exactly one panel per requested exponent.
#[test]
fn compare_draws_exactly_the_requested_exponents() {
    if ensure_font().is_err() {
        eprintln!("no font: plots not drawn, test skipped");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&[&str], &[&str]); 4] = [
        (&["--n", "10,100"], &["10", "100"]),
        (&["--n", "1000,5,5"], &["5", "1000"]),
        (&["--n", "7"], &["7"]),
        (&[], &["10", "100", "1000"]),
    ];
    for (i, (args, want)) in cases.iter().enumerate() {
        let out = dir.path().join(format!("c{i}"));
        let status = common::bin()
            .arg("compare")
            .args(*args)
            .arg("--out")
            .arg(&out)
            .stdout(std::process::Stdio::null())
            .status()
            .unwrap();
        assert!(status.success(), "{args:?}");
        for stem in ["lobes_linear", "lobes_log"] {
            let titles = panel_titles(&out.join(format!("{stem}.svg")));
            assert_eq!(titles, *want, "{stem} for {args:?}");
            let one = png_width(&out.join("equivalent_phong_n.png"));
            assert_eq!(
                png_width(&out.join(format!("{stem}.png"))),
                one * want.len() as u32,
                "{stem}.png for {args:?}: one panel per exponent"
            );
        }
    }
}

/// A long list is thinned to the panels a figure holds, its ends kept.
#[test]
fn a_long_list_of_exponents_is_thinned_to_its_ends_and_between() {
    let ns: Vec<f64> = (1..=1000).map(f64::from).collect();
    let picked = shape_exponents(&ns);
    assert_eq!(picked.len(), MAX_SHAPE_PANELS);
    assert_eq!(picked[0], 1.0);
    assert_eq!(*picked.last().unwrap(), 1000.0);
    assert!(picked.windows(2).all(|w| w[0] < w[1]), "{picked:?}");
    assert!(picked.iter().all(|n| ns.contains(n)));
    assert_eq!(shape_exponents(&[100.0, 10.0, 100.0]), [10.0, 100.0]);
}
