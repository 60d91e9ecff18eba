//! The sweep's text outputs: `sweep.csv`, `sweep.json` and `report.md` (the plots are
//! [`crate::sweep::plots`]'s).

use crate::datapath::output::{OutputFormat, Reciprocal};
use crate::eda::synth;
use crate::fsutil::write_atomic;
use crate::sweep::accuracy::{ENERGY_MAX_BITS, UnitAccuracy, WidthAccuracy};
use crate::sweep::baselines::Baseline;
use crate::sweep::best;
use crate::sweep::options::SweepOptions;
use crate::sweep::row::{self, DesignKind, Row};
use crate::sweep::text::{fmt_count, fmt_fits, fmt_opt, ratio};
use serde::Serialize;

/// What a sweep did.
#[derive(Clone, Debug, Serialize, schemars::JsonSchema)]
pub struct SweepSummary {
    /// Rows written.
    pub rows: Vec<Row>,
    /// Whether each row came from the cache (same order as `rows`).
    pub from_cache: Vec<bool>,
    /// Per-width accuracy details (the default unit and the baselines).
    pub widths: Vec<WidthAccuracy>,
    /// The accuracy of every other unit configuration measured.
    pub units: Vec<UnitAccuracy>,
    /// Results computed in this run.
    pub computed: usize,
    /// Results loaded from the cache.
    pub cached: usize,
    /// The longest tool runs of this sweep (computed or cached): (seconds, what).
    pub longest: Vec<(f64, String)>,
}

/// One element of `rows` in `sweep.json`: a [`Row`] and where it came from.
#[derive(Clone, Debug, Serialize, schemars::JsonSchema)]
pub struct JsonRow {
    /// The row, as `sweep.csv` holds it.
    #[serde(flatten)]
    pub row: Row,
    /// True when the row was loaded from the cache.
    pub from_cache: bool,
}

/// One column of `sweep.csv`, as `sweep.json` describes it.
#[derive(Clone, Debug, Serialize, schemars::JsonSchema)]
pub struct ColumnInfo {
    /// The column's name.
    pub name: String,
    /// What it holds.
    pub meaning: String,
}

/// The options a sweep ran with, as `sweep.json` records them.
#[derive(Clone, Debug, Serialize, schemars::JsonSchema)]
pub struct OptionsInfo {
    /// The widths.
    pub bits: Vec<u32>,
    /// The lobe's form.
    pub form: &'static str,
    /// The largest exponent.
    pub n_max: u32,
    /// Whether synthesis ran.
    pub synth: bool,
    /// The widest W checked exhaustively.
    pub exhaustive_max_bits: u32,
    /// Random inputs above that width.
    pub random_inputs: u64,
    /// Their seed.
    pub seed: u64,
    /// Placement seeds of each place and route (seeds 1..=N; Fmax is their median).
    pub pnr_seeds: u32,
    /// Cycles of the simulation-rate run.
    pub sim_cycles: u64,
    /// The widest W whose energy is checked.
    pub energy_max_bits: u32,
    /// The reciprocal methods swept.
    pub reciprocals: Vec<Reciprocal>,
    /// The output formats swept.
    pub outputs: Vec<OutputFormat>,
}

/// `sweep.json`: the rows, their columns, the options, tools and accuracy details.
#[derive(Clone, Debug, Serialize, schemars::JsonSchema)]
pub struct SweepFile {
    /// The CSV's columns and their meanings.
    pub columns: Vec<ColumnInfo>,
    /// The options.
    pub options: OptionsInfo,
    /// The synthesis flow's version.
    pub flow: &'static str,
    /// The tools and their versions.
    pub tools: String,
    /// The rows.
    pub rows: Vec<JsonRow>,
    /// Per-width accuracy details.
    pub widths: Vec<WidthAccuracy>,
    /// The accuracy of every other unit configuration measured.
    pub unit_accuracy: Vec<UnitAccuracy>,
}

impl crate::formats::PublicFormat for SweepFile {
    const NAME: &'static str = "sweep";
    // Version 2 named itself with `"schema": "schlick-rtl sweep v2"`. Version 4: rows with the
    // Fmax spread over seeds and the pipelined divide in each float output format, options
    // with `pnr_seeds`; the configurations' `reciprocal` takes multipartite and poly.
    const VERSION: u32 = 4;
}

/// Writes `sweep.csv`, `sweep.json`, the plots and `report.md` into `options.out`.
pub(super) fn write_outputs(
    options: &SweepOptions,
    summary: &SweepSummary,
    tool_versions: &str,
) -> Result<(), String> {
    let out = &options.out;
    let err = |e: std::io::Error| e.to_string();
    write_atomic(
        &out.join("sweep.csv"),
        row::to_csv(&summary.rows).as_bytes(),
    )
    .map_err(err)?;
    let file = SweepFile {
        columns: row::columns()
            .into_iter()
            .map(|(name, meaning)| ColumnInfo { name, meaning })
            .collect(),
        options: OptionsInfo {
            bits: options.bits.clone(),
            form: options.form.name(),
            n_max: options.n_max,
            synth: options.synth,
            exhaustive_max_bits: options.exhaustive_max_bits,
            random_inputs: options.random_inputs,
            seed: options.seed,
            pnr_seeds: options.pnr_seeds,
            sim_cycles: options.sim_cycles,
            energy_max_bits: ENERGY_MAX_BITS,
            reciprocals: options.reciprocals.clone(),
            outputs: options.outputs.clone(),
        },
        flow: synth::FLOW_VERSION,
        tools: tool_versions.to_string(),
        rows: summary
            .rows
            .iter()
            .zip(&summary.from_cache)
            .map(|(r, &from_cache)| JsonRow {
                row: r.clone(),
                from_cache,
            })
            .collect(),
        widths: summary.widths.clone(),
        unit_accuracy: summary.units.clone(),
    };
    let text =
        serde_json::to_vec_pretty(&crate::formats::versioned(&file)).map_err(|e| e.to_string())?;
    write_atomic(&out.join("sweep.json"), &text).map_err(err)?;
    let plots = crate::sweep::plots::write_all(&summary.rows, out)?;
    let report = report_markdown(options, summary, &plots, tool_versions);
    write_atomic(&out.join("report.md"), report.as_bytes()).map_err(err)?;
    Ok(())
}

/// `report.md`: per target the W = 16 (or widest ≤ 16) comparison, the tables, the lost bits,
/// the longest tool runs, and the plots.
pub fn report_markdown(
    options: &SweepOptions,
    summary: &SweepSummary,
    plots: &crate::sweep::plots::PlotFiles,
    tool_versions: &str,
) -> String {
    let rows = &summary.rows;
    let mut md = String::new();
    md += "# Bit-width sweep\n\n";
    md += &format!(
        "Form `{}`, n ∈ [1, {}], widths {}, targets {}. Accuracy is exhaustive (every c code × every integer n, each n with the unit's coefficient) up to W = {}, above that {} random inputs plus the hard cases of docs/math.md. Hardware: Yosys per target, nextpnr inside a registered-I/O wrapper (so the design itself is timed), {}; the gate-level proxy is the design alone. {}\n\n",
        options.form.name(),
        options.n_max,
        describe_bits(&options.bits),
        options
            .flows()
            .iter()
            .map(|f| format!("`{}` ({})", f.name(), f.target.device()))
            .collect::<Vec<_>>()
            .join(", "),
        options.exhaustive_max_bits,
        options.random_inputs,
        seeds_phrase(options.pnr_seeds),
        if tool_versions.is_empty() {
            "No --synth: hardware columns are empty.".to_string()
        } else {
            format!("Tools: {tool_versions}.")
        }
    );
    md += &format!(
        "Unit configurations (reciprocal/output): {}. Errors are in units of each output format's faithful bound (fixed point: 2^−W; a float: one ulp of the exact value's binade). The baselines (naive and pipelined divide, naive square, multiplier) divide or multiply without a reciprocal unit and are fixed point, except the two divides, which are also built in each float output format swept (the same exact quotient, correctly rounded in that format) and are what a unit of that format is compared with.\n\n",
        options
            .units()
            .iter()
            .map(|u| format!("`{}`", u.name()))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let head = options
        .bits
        .iter()
        .copied()
        .filter(|&w| w <= 16)
        .max()
        .or(options.bits.first().copied());
    if let Some(hw) = head {
        for flow in options.flows() {
            md += &headline(rows, hw, &flow.name());
        }
    }
    if options.selected_designs().any(|d| d == DesignKind::Unit) {
        md += &best::markdown(rows);
    }
    for flow in options.flows() {
        let name = flow.name();
        md += &format!("## The generated unit on `{name}`, per width\n\n");
        md += "| W | reciprocal | output | latency | max err (ulp) | RMS (ulp) | correct bits | ρ_q unit [min, max] | ρ_q fit max (n) | LUTs | FFs | DSPs | BRAMs | NAND2 eq. | depth | fits | Fmax MHz | latency ns | critical path |\n";
        md += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
        for r in rows
            .iter()
            .filter(|r| r.is(DesignKind::Unit) && r.flow == name)
        {
            let (recip, out) = (
                r.reciprocal.as_deref().unwrap_or("–"),
                r.output.as_deref().unwrap_or("–"),
            );
            if let Some(why) = &r.not_built {
                md += &format!(
                    "| {} | {recip} | {out} | not built: {} ||||||||||||||||\n",
                    r.bits,
                    why.replace('|', "/")
                );
                continue;
            }
            md += &format!(
                "| {} | {recip} | {out} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                r.bits,
                r.latency_cycles,
                fmt_opt(r.max_err_ulps, 3),
                fmt_opt(r.rms_err_ulps, 3),
                fmt_opt(r.correct_bits, 2),
                match (r.rho_unit_min, r.rho_unit_max) {
                    (Some(a), Some(b)) => format!(
                        "[{a:.6}, {b:.6}]{}",
                        if r.rho_n_sampled == Some(true) {
                            " (sampled n)"
                        } else {
                            ""
                        }
                    ),
                    _ => "not computed".into(),
                },
                match (r.rho_fit_max, r.rho_fit_max_n) {
                    (Some(a), Some(n)) => format!("{a:.4} ({n})"),
                    _ => "–".into(),
                },
                fmt_count(r.luts),
                fmt_count(r.ffs),
                fmt_count(r.dsps),
                fmt_count(r.brams),
                fmt_opt(r.nand2_eq, 0),
                fmt_count(r.depth.map(u64::from)),
                fmt_fits(r.fits),
                fmt_fmax(r),
                fmt_opt(r.latency_ns, 1),
                r.critical_path.as_deref().unwrap_or("–").replace('|', "/"),
            );
        }
        md += "\n";
    }
    md += "## All designs\n\n";
    md += "| W | flow | design | reciprocal | output | latency | max err (ulp) | failures | LUTs | LUT4 | FFs | carries | DSPs | BRAMs | NAND2 eq. | depth | fits | Fmax MHz | latency ns | Yosys s | nextpnr s | Verilator build s | vectors/s | note |\n";
    md += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for r in rows {
        md += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            r.bits,
            r.flow,
            r.design,
            r.reciprocal.as_deref().unwrap_or("–"),
            r.output.as_deref().unwrap_or("–"),
            if r.not_built.is_some() {
                "–".into()
            } else {
                r.latency_cycles.to_string()
            },
            fmt_opt(r.max_err_ulps, 3),
            fmt_count(r.failures),
            fmt_count(r.luts),
            fmt_count(r.lut4),
            fmt_count(r.ffs),
            fmt_count(r.carries),
            fmt_count(r.dsps),
            fmt_count(r.brams),
            fmt_opt(r.nand2_eq, 0),
            fmt_count(r.depth.map(u64::from)),
            fmt_fits(r.fits),
            fmt_fmax(r),
            fmt_opt(r.latency_ns, 1),
            fmt_opt(r.yosys_s, 1),
            fmt_opt(r.pnr_s, 1),
            fmt_opt(r.verilator_build_s, 1),
            r.vectors_per_s.map_or("–".into(), |v| format!("{v:.3e}")),
            r.note.replace('|', "/"),
        );
    }
    md += "\n## Bits the naive square loses\n\n";
    md += "Largest error over c (ulps) at each n, with the same coefficient loaded in every design; lost bits = log2 of the naive square's error (0 below one ulp), beside a first-order upper bound (`baselines::lost_bits_model`, evaluated with the worst-case rounding error of c² at every c; the measured loss is smaller).\n\n";
    md += "| W | n | unit (ulp) | naive divide (ulp) | naive square (ulp) | lost bits | bound |\n|---|---|---|---|---|---|---|\n";
    for w in &summary.widths {
        for l in &w.lost_bits {
            md += &format!(
                "| {} | {} | {:.3} | {:.3} | {:.1} | {:.1} | {:.1} |\n",
                w.bits,
                l.n,
                l.unit_ulps,
                l.divide_ulps,
                l.square_ulps,
                l.square_lost_bits,
                l.model_lost_bits
            );
        }
    }
    if !summary.longest.is_empty() {
        md += "\n## Longest tool runs\n\n| seconds | run |\n|---|---|\n";
        for (s, what) in &summary.longest {
            md += &format!("| {s:.0} | {what} |\n");
        }
    }
    md += "\n## Plots\n\n";
    for (title, file) in &plots.files {
        md += &format!("### {title}\n\n![{title}]({file})\n\n");
    }
    if !plots.note.is_empty() {
        md += &format!("{}\n\n", plots.note);
    }
    md += "## How it was measured\n\n";
    md += "* `correct bits` = −log2(largest absolute error); a faithful W-bit output has at least W.\n";
    md += "* ρ_q over n ∈ [1, 1000]: every n up to the exhaustive width; above it a sample of n (the unit's coefficient costs 2^W evaluations per bisection pass per n), none above W = 24. The fit's coefficient is `coef_fit(n)` rounded toward zero into the same format.\n";
    md += "* Resource counts are the design alone (it keeps its hierarchy inside the wrapper); `logic cells` and Fmax are for the placed wrapper. `LUTs` are LUT4 sites: on ECP5 a CCU2C adder cell takes two, so LUTs = LUT4 + 2 × CCU2C. A design that needs more of any resource than the device has is reported as not fitting and not placed.\n";
    md += &format!(
        "* `gates`: Yosys `synth -flatten` and ABC mapped to AND, NAND, OR, NOR, XOR, XNOR, MUX (and NOT); NAND2 equivalents: {}, D flip-flop {}, each enable +{:.2}, each synchronous set/reset +{:.2}; depth = gate levels of the longest path between registers or ports (`ltp -noff`). A proxy for an ASIC, not a sign-off figure.\n",
        crate::eda::target::NAND2_WEIGHTS
            .iter()
            .map(|(g, w)| format!("{g} {w:.2}"))
            .collect::<Vec<_>>()
            .join(", "),
        crate::eda::target::NAND2_DFF,
        7.0 / 3.0,
        4.0 / 3.0
    );
    md += "* Verilator: `--cc --exe --build -O3`, a generic harness applying one pseudo-random vector per clock; vectors/s is its simulation rate. Model evals/s: one core, 4096 inputs in a loop.\n";
    md += "* The naive divide and naive square are two-stage pipelines (products, then one combinational `/` and saturation); the pipelined divide feeds the same products into a restoring divider with one quotient bit per stage (latency output bits + 2); the multiplier registers its inputs and its product (on a DSP target one DSP multiplier: the Fmax ceiling).\n";
    md
}

/// How the report names the Fmax figures of `count` placement seeds.
fn seeds_phrase(count: u32) -> String {
    match count {
        1 => "placement seed 1 alone (Fmax is that one placement's)".into(),
        n => format!(
            "placement seeds 1..={n}: Fmax is their median, ratios are ratios of medians, and the min–max over the seeds is given beside"
        ),
    }
}

/// A median Fmax with its spread over the seeds: `66.4 (62.5–71.0)`.
fn fmt_fmax(r: &Row) -> String {
    match (r.fmax_mhz, r.fmax_min_mhz, r.fmax_max_mhz) {
        (Some(f), Some(lo), Some(hi)) if lo < hi => format!("{f:.1} ({lo:.1}–{hi:.1})"),
        (f, _, _) => fmt_opt(f, 1),
    }
}

fn describe_bits(bits: &[u32]) -> String {
    match (bits.first(), bits.last()) {
        (Some(a), Some(b)) if bits.len() as u32 == b - a + 1 => format!("{a}..={b}"),
        _ => bits
            .iter()
            .map(u32::to_string)
            .collect::<Vec<_>>()
            .join(", "),
    }
}

/// The comparison at width `w` on one flow: every design side by side (each unit
/// configuration on a line of its own when several are swept) and, per built unit
/// configuration, the ratios the goals name.
fn headline(rows: &[Row], w: u32, flow: &str) -> String {
    let here: Vec<&Row> = rows
        .iter()
        .filter(|r| r.bits == w && r.flow == flow)
        .collect();
    // A baseline in one output format (the pipelined divide is also swept in each float one).
    let at_in = |design: Baseline, output: &str| {
        here.iter().copied().find(|r| {
            r.is(DesignKind::Baseline(design)) && r.output.as_deref().unwrap_or("fixed") == output
        })
    };
    let at = |design: Baseline| at_in(design, "fixed");
    let units: Vec<&Row> = here
        .iter()
        .copied()
        .filter(|r| r.is(DesignKind::Unit))
        .collect();
    let several = units.len() > 1;
    let label = |r: &Row| {
        let output = r.output.as_deref().unwrap_or("fixed");
        if r.is(DesignKind::Unit) && several {
            format!("unit {}", best::config_name(r))
        } else if !r.is(DesignKind::Unit) && output != "fixed" {
            format!("{} ({output})", r.design)
        } else {
            r.design.clone()
        }
    };
    let mut md = format!("## At W = {w} on `{flow}`\n\n");
    md += "| design | latency | max err (ulp) | LUTs | FFs | DSPs | BRAMs | NAND2 eq. | depth | fits | Fmax MHz | latency ns |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for d in DesignKind::ALL {
        for r in here.iter().filter(|r| r.is(d)) {
            if let Some(why) = &r.not_built {
                md += &format!(
                    "| {} | not built: {} |||||||||||\n",
                    label(r),
                    why.replace('|', "/")
                );
                continue;
            }
            md += &format!(
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                label(r),
                r.latency_cycles,
                fmt_opt(r.max_err_ulps, 3),
                fmt_count(r.luts),
                fmt_count(r.ffs),
                fmt_count(r.dsps),
                fmt_count(r.brams),
                fmt_opt(r.nand2_eq, 0),
                fmt_count(r.depth.map(u64::from)),
                fmt_fits(r.fits),
                fmt_fmax(r),
                fmt_opt(r.latency_ns, 1),
            );
        }
    }
    md += "\n";
    let gates = here.iter().any(|r| r.target == "gates");
    let area = |r: Option<&Row>| {
        r.and_then(|r| {
            if gates {
                r.nand2_eq
            } else {
                r.luts.map(|x| x as f64)
            }
        })
    };
    let what = if gates { "NAND2 eq." } else { "LUTs" };
    let f = |r: Option<&Row>| r.and_then(|r| r.fmax_mhz);
    for &u in units.iter().filter(|r| r.not_built.is_none()) {
        let name = label(u);
        // The divides of the unit's own output format.
        for (base, goal) in [
            (Baseline::PipelinedDivide, Some(0.25)),
            (Baseline::NaiveDivide, None),
        ] {
            let Some(b) = at_in(base, base.output_name(u.output.as_deref())) else {
                continue;
            };
            if let Some(x) = ratio(area(Some(u)), area(Some(b))) {
                let base = label(b);
                md += &format!(
                    "* {what}: {name} / {base} = **{x:.2}**{}.\n",
                    goal.map_or(String::new(), |g| format!(
                        " (goal ≤ {g}: {})",
                        if x <= g { "met" } else { "not met" }
                    ))
                );
            }
        }
        if let Some(x) = ratio(f(Some(u)), f(at(Baseline::Multiplier))) {
            md += &format!(
                "* Fmax (median over the seeds): {name} {} MHz vs lone {w}×{w} multiplier {} MHz: ratio **{x:.2}**.\n",
                fmt_fmax(u),
                at(Baseline::Multiplier).map_or("–".into(), fmt_fmax),
            );
        } else if !gates {
            let why = std::iter::once(u)
                .chain(at(Baseline::Multiplier))
                .filter(|r| r.fmax_mhz.is_none())
                .map(|r| format!("{}: {}", label(r), r.note))
                .collect::<Vec<_>>()
                .join("; ");
            md += &format!("* Fmax ratio {name} / multiplier: no figure ({why}).\n");
        }
        if let Some(cp) = u.critical_path.as_deref() {
            md += &format!("* The critical path of {name} (nextpnr): `{cp}`.\n");
        }
        if let Some(d) = at(Baseline::PipelinedDivide) {
            md += &format!(
                "* Accuracy: {name} max {} ulp ({} failures), pipelined divide max {} ulp ({} failures).\n",
                fmt_opt(u.max_err_ulps, 3),
                fmt_count(u.failures),
                fmt_opt(d.max_err_ulps, 3),
                fmt_count(d.failures),
            );
        }
    }
    md += "\n";
    md
}
