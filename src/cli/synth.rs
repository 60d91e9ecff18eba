//! `schlick-rtl synth`: one design, one target: its cells, whether it fits, its Fmax and
//! latency, and the tools that measured them.

use super::common::{DatapathArgs, PnrArgs, YosysArgs, print_json};
use super::values::{SynthDesign, seconds};
use super::{Failure, Output};
use crate::eda::synth::{self, Flow, SynthOptions};
use crate::error::InputError;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Duration;

/// Arguments of `synth`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The design.
    #[arg(long, value_name = "DESIGN", default_value = "unit")]
    design: SynthDesign,
    #[command(flatten)]
    datapath: DatapathArgs,
    #[command(flatten)]
    yosys: YosysArgs,
    #[command(flatten)]
    pnr: PnrArgs,
    /// Yosys cell counts only, no place and route (no Fmax).
    #[arg(long)]
    no_pnr: bool,
    /// Time limit of each tool run in seconds (60..=86400).
    #[arg(long, value_name = "SECONDS", default_value_t = 3600, value_parser = seconds())]
    tool_limit: u64,
    /// Also place and time the design's lone primitives (its largest product tile, widest
    /// adder and largest block-RAM table, each registered) and report the slowest as the
    /// device's ceiling for it, with the design's Fmax over it.
    #[arg(long)]
    ceiling: bool,
    /// Keep the tools' files and logs in DIR (default: a temporary folder, removed).
    #[arg(long, value_name = "DIR")]
    keep: Option<PathBuf>,
}

/// What `synth --json` prints.
#[derive(Serialize, schemars::JsonSchema)]
pub struct Report {
    design: String,
    /// The SHA-256 prefix of the design handed to the tools (its top and every file): the
    /// identity a recorded measurement is checked against when the generator changes.
    design_digest: String,
    target: String,
    flow: String,
    bits: u32,
    form: String,
    /// The unit's reciprocal method (the baselines have none: null).
    reciprocal: Option<&'static str>,
    /// The output format (the baselines are fixed point, but pipelined_divide divides in the
    /// `--output` format).
    output: &'static str,
    luts: Option<u64>,
    lut4: Option<u64>,
    ffs: u64,
    carries: Option<u64>,
    dsps: Option<u64>,
    brams: Option<u64>,
    ram_bits: Option<u64>,
    fits: bool,
    /// Post-route Fmax, MHz: the median over the placement seeds.
    fmax_mhz: Option<f64>,
    /// The smallest Fmax over the seeds, MHz.
    fmax_min_mhz: Option<f64>,
    /// The largest Fmax over the seeds, MHz.
    fmax_max_mhz: Option<f64>,
    /// The placement seeds asked for (`--pnr-seeds N`: 1..=N; empty without place and route).
    seeds: Vec<u32>,
    /// Each seed's place and route as it ran, in seed order.
    seed_timings: Vec<synth::SeedTiming>,
    latency_cycles: u32,
    latency_ns: Option<f64>,
    nand2_eq: Option<f64>,
    depth: Option<u32>,
    gates: Option<u64>,
    logic_cells: Option<u64>,
    critical_path: Option<String>,
    yosys_s: f64,
    pnr_s: Option<f64>,
    note: String,
    tools: Vec<String>,
    /// The device's ceiling for the design (`--ceiling`): its slowest lone primitive, each
    /// primitive measured with the same flow and seeds; null without `--ceiling`.
    ceiling: Option<crate::eda::ceiling::Ceiling>,
    /// The design's median Fmax over the ceiling's.
    fmax_to_ceiling: Option<f64>,
}

impl crate::formats::PublicFormat for Report {
    const NAME: &'static str = "synth";
    // Version 2: the seeds, each seed's Fmax, and the min and max beside the median; the
    // pipelined divide's `output` is the `--output` format it divides in. Version 3: the
    // ceiling and the Fmax over it. Version 4: the design's digest.
    const VERSION: u32 = 4;
}

/// Runs `synth`.
pub fn run(args: Args, print: Output) -> Result<i32, Failure> {
    let config = args.datapath.config()?;
    let target = config.target;
    let (yosys, booth) = args.yosys.choice()?;
    let design_name = args.design.0;
    // A sweep design, or none for the reciprocal alone.
    let kind = match crate::sweep::DesignKind::parse(design_name) {
        Some(kind) => Some(kind),
        None if design_name == crate::sweep::RECIPROCAL_DESIGN => None,
        None => {
            return Err(InputError::new(
                "--design",
                design_name,
                "unit, naive_divide, naive_square, multiplier, pipelined_divide or reciprocal",
            )
            .into());
        }
    };
    let (dp, design) = match kind {
        None => crate::sweep::reciprocal_design(&config)?,
        Some(kind) => {
            let dp = crate::datapath::Datapath::new(&config)?;
            let design = crate::sweep::design_source(&dp, kind);
            (dp, design)
        }
    };
    let flow = Flow::with(target, yosys, booth);
    let place_and_route = !args.no_pnr;
    synth::check_flow_tools(&flow, place_and_route).map_err(|e| {
        InputError::new(
            "--target",
            target.name(),
            format!("its tools installed: {e}"),
        )
    })?;
    if let Some(dir) = &args.keep {
        crate::fsutil::check_output_dir(dir)?;
    }
    let temp;
    let dir = match &args.keep {
        Some(d) => d.clone(),
        None => {
            temp = crate::fsutil::TempDir::in_system_temp()?;
            temp.path().to_path_buf()
        }
    };
    let options = SynthOptions {
        flow,
        place_and_route,
        limit: Duration::from_secs(args.tool_limit),
        pnr_seeds: args.pnr.pnr_seeds,
    };
    let r = synth::synthesize(&design, &dir, &options).map_err(Failure::Other)?;
    let ceiling = if args.ceiling && place_and_route && !target.is_gates() {
        Some(crate::eda::ceiling::measure(&dp, &dir, &options).map_err(Failure::Other)?)
    } else {
        None
    };
    let latency = match kind {
        None => dp.latency(),
        Some(kind) => crate::sweep::design_latency(&dp, kind),
    };
    let unit = crate::sweep::UnitChoice {
        reciprocal: dp.config.reciprocal,
        output: dp.config.output,
    };
    let (reciprocal, output) = match kind {
        // y is UQ1.W whatever the unit's output format.
        None => (
            Some(dp.config.reciprocal),
            crate::datapath::output::OutputFormat::Fixed,
        ),
        Some(kind) => crate::sweep::design_choice(unit, kind),
    };
    let fpga = !target.is_gates();
    let fmax = r.timing.as_ref().and_then(|t| t.fmax_mhz);
    // The misfit, unless the timing note already says it (a design that does not fit is
    // not placed, and that note names why).
    let mut note = Vec::new();
    let timing_note = r.timing.as_ref().map_or("", |t| t.note.as_str());
    if let Some(why) = &r.misfit
        && !timing_note.contains(why.as_str())
    {
        note.push(why.clone());
    }
    if !timing_note.is_empty() {
        note.push(timing_note.to_string());
    }
    let report = Report {
        design: design_name.to_string(),
        design_digest: design.digest(),
        target: target.name().into(),
        flow: flow.name(),
        bits: dp.config.bits,
        form: dp.config.form.name().into(),
        reciprocal: reciprocal.map(|r| r.name()),
        output: output.name(),
        luts: fpga.then_some(r.unit.luts),
        lut4: fpga.then_some(r.unit.lut4),
        ffs: r.unit.ffs,
        carries: fpga.then_some(r.unit.carries),
        dsps: fpga.then_some(r.unit.dsps),
        brams: fpga.then_some(r.unit.ram_blocks),
        ram_bits: fpga.then_some(r.unit.ram_bits),
        fits: r.fits(),
        fmax_mhz: fmax,
        fmax_min_mhz: r.timing.as_ref().and_then(|t| t.fmax_min_mhz),
        fmax_max_mhz: r.timing.as_ref().and_then(|t| t.fmax_max_mhz),
        seeds: match r.timing {
            Some(_) => synth::pnr_seeds(options.pnr_seeds),
            None => Vec::new(),
        },
        seed_timings: r.timing.as_ref().map_or(Vec::new(), |t| t.seeds.clone()),
        latency_cycles: latency,
        latency_ns: fmax.map(|f| f64::from(latency) * 1000.0 / f),
        nand2_eq: r.unit.nand2_eq,
        depth: r.unit.depth,
        gates: r.unit.gates,
        logic_cells: r.timing.as_ref().and_then(|t| t.logic_cells),
        critical_path: r.timing.as_ref().and_then(|t| t.critical_path.clone()),
        yosys_s: r.yosys_seconds,
        pnr_s: r.timing.as_ref().map(|t| t.seconds),
        note: note.join("; "),
        tools: r.tools.clone(),
        fmax_to_ceiling: fmax
            .zip(ceiling.as_ref().and_then(|c| c.fmax_mhz))
            .map(|(f, c)| f / c),
        ceiling,
    };
    if print.json {
        print_json(&report)?;
        return Ok(0);
    }
    let opt = |v: Option<u64>| v.map_or("–".to_string(), |x| x.to_string());
    outln!(
        "{} at W = {} ({}{}) on {}: {}",
        report.design,
        report.bits,
        report.form,
        match report.reciprocal {
            Some(r) => format!(", {r} reciprocal, {} output", report.output),
            None => String::new(),
        },
        target.device(),
        match (report.fits, fpga && r.timing.is_none()) {
            (true, true) => "fits by resource count (not placed: --no-pnr)",
            (true, false) => "fits",
            (false, _) => "does not fit",
        }
    )?;
    if fpga {
        outln!(
            "  LUT4 sites {}  (LUT4 {}, carries {})  FFs {}  DSPs {}  BRAMs {} ({} bits)",
            opt(report.luts),
            opt(report.lut4),
            opt(report.carries),
            report.ffs,
            opt(report.dsps),
            opt(report.brams),
            opt(report.ram_bits)
        )?;
    } else {
        outln!(
            "  gates {}  flip-flops {}  NAND2 equivalents {:.0}  depth {} gate levels",
            opt(report.gates),
            report.ffs,
            report.nand2_eq.unwrap_or(0.0),
            report.depth.map_or("–".into(), |d| d.to_string())
        )?;
    }
    match fmax {
        Some(f) => outln!(
            "  Fmax {f:.1} MHz (median of {} seeds, {:.1}–{:.1}: {}), latency {latency} cycles = {:.1} ns",
            report.seeds.len(),
            report.fmax_min_mhz.unwrap_or(f),
            report.fmax_max_mhz.unwrap_or(f),
            synth::seed_fmax_list(&report.seed_timings),
            f64::from(latency) * 1000.0 / f
        )?,
        None => outln!("  latency {latency} cycles (no Fmax)")?,
    }
    if let Some(cp) = &report.critical_path {
        outln!("  critical path: {cp}")?;
    }
    if let Some(c) = &report.ceiling {
        match (&c.primitive, c.fmax_mhz) {
            (Some(p), Some(f)) => outln!(
                "  ceiling {f:.1} MHz ({p}, the slowest of {}){}",
                c.measured
                    .iter()
                    .map(|m| format!(
                        "{} {}",
                        m.primitive,
                        m.fmax_mhz.map_or("untimed".into(), |f| format!("{f:.1}"))
                    ))
                    .collect::<Vec<_>>()
                    .join(", "),
                report
                    .fmax_to_ceiling
                    .map_or(String::new(), |r| format!("; the design at {r:.2}×"))
            )?,
            _ => outln!("  ceiling: no primitive could be timed")?,
        }
    }
    if !report.note.is_empty() {
        outln!("  note: {}", report.note)?;
    }
    outln!("  tools: {}", report.tools.join("; "))?;
    Ok(0)
}
