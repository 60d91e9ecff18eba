//! `schlick-rtl cosim`: generate, build, run the RTL against the model's vectors — the
//! generated design, its AXI4-Stream wrapper, or a user's own copy (`--rtl DIR`).

use super::common::{DatapathArgs, YosysArgs, print_json};
use super::rtlargs::{CoefArgs, SelectionArgs};
use super::values::{int_in, probability};
use super::{Failure, Output};
use crate::datapath::Datapath;
use crate::error::InputError;
use crate::rtl::{Hdl, Interface, RtlOptions};
use crate::verify::contract::Input;
use crate::verify::cosim::{self, CosimError, CosimOptions, CosimReport, Simulator};
use crate::verify::netlist::{self, Netlist, NetlistError};
use crate::verify::vectors::{self, Header};
use crate::verify::{kit, kit_vhdl};
use crate::{fsutil, rtl};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Yosys' time limit when `--netlist` maps the unit (the largest units take minutes).
const NETLIST_TOOL_LIMIT: std::time::Duration = std::time::Duration::from_secs(3600);

/// Arguments of `cosim`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    datapath: DatapathArgs,
    #[command(flatten)]
    coef: CoefArgs,
    #[command(flatten)]
    selection: SelectionArgs,
    /// verilator (default), icarus, or ghdl (the VHDL design, --hdl vhdl).
    #[arg(long, value_name = "SIM", default_value = "verilator")]
    sim: Simulator,
    /// Run this vectors file instead of generating vectors (e.g. a hand-edited one). It is
    /// checked completely first, and its header gives the configuration (--bits, --form, …
    /// may be left out; given, they must agree with it).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["exhaustive", "random", "hard"])]
    vectors: Option<PathBuf>,
    /// Co-simulate your own copy of the RTL (every *.v/*.sv in DIR but tb_*.v; with --sim ghdl
    /// every *.vhd/*.vhdl but tb_*; top module --top, ports as generated, any latency) against
    /// the model, with the kit's testbench.
    #[arg(long, value_name = "DIR")]
    rtl: Option<PathBuf>,
    /// Co-simulate the netlist Yosys maps for --target instead of the RTL: the unit module of
    /// `synth`'s own script (DSP blocks, block RAMs and the registers Yosys absorbed into them
    /// included), simulated with the models Yosys ships for the family's cells. A netlist
    /// holding a cell Yosys ships only as a black box is refused, naming it.
    #[arg(long, conflicts_with = "rtl")]
    netlist: bool,
    #[command(flatten)]
    yosys: YosysArgs,
    /// Probability of a bubble (in_valid low; AXI4-Stream: s_axis_tvalid low) per cycle.
    #[arg(long, default_value_t = 0.05, value_parser = probability())]
    bubbles: f64,
    /// Probability of a stall (ce low; AXI4-Stream: m_axis_tready low) per cycle.
    #[arg(long, default_value_t = 0.05, value_parser = probability())]
    stalls: f64,
    /// Write a waveform to FILE (.vcd or .fst): the cycles before the first mismatch
    /// (Verilator), or the whole run with --trace-all.
    #[arg(long, value_name = "FILE")]
    trace: Option<PathBuf>,
    /// With --trace: the whole run (Verilator on one thread; always so on Icarus, --rtl and
    /// --interface axis).
    #[arg(long, requires = "trace")]
    trace_all: bool,
    /// Write a JUnit XML report to FILE (for CI dashboards).
    #[arg(long, value_name = "FILE")]
    junit: Option<PathBuf>,
    /// Verilator: independent simulation threads, each on a contiguous share of the vectors
    /// (default 0: automatic, one per million vectors up to the number of cores).
    #[arg(long, value_parser = int_in(0usize, 64))]
    jobs: Option<usize>,
    /// Do not stop at the first mismatch.
    #[arg(long)]
    keep_going: bool,
    /// Root of the cached builds (default: $SCHLICK_BUILD_DIR/cosim, else
    /// ~/.cache/schlick-rtl/cosim).
    #[arg(long, value_name = "DIR")]
    build_dir: Option<PathBuf>,
    /// C++ optimization flag of the Verilator build.
    #[arg(long, default_value = "-O3", allow_hyphen_values = true)]
    cxx_opt: String,
}

fn failure(e: CosimError) -> Failure {
    match e {
        CosimError::MissingSimulator(e) | CosimError::Input(e) => Failure::Input(e),
        CosimError::Io(e) => Failure::Io(e.to_string()),
        other => Failure::Other(other.to_string()),
    }
}

/// The datapath of a vectors file's header; a flag given on the command line must agree.
fn from_header(args: &DatapathArgs, header: &Header, path: &Path) -> Result<(), InputError> {
    let h = &header.config;
    let c = &args.config;
    let flags = [
        (
            "--bits",
            args.bits.map(|v| v.to_string()),
            h.bits.to_string(),
        ),
        (
            "--form",
            c.lobe.form.map(|f| f.name().into()),
            h.form.name().into(),
        ),
        (
            "--n-max",
            c.lobe.n_max.map(|v| v.to_string()),
            h.n_max.to_string(),
        ),
        (
            "--n-frac-bits",
            c.n_frac_bits.map(|v| v.to_string()),
            h.n_frac.to_string(),
        ),
    ];
    let conflict = |flag: &str, ours: String, theirs: String| {
        InputError::new(
            flag,
            ours,
            format!(
                "{theirs}, the value in the header of {} (or leave {flag} out)",
                path.display()
            ),
        )
    };
    for (flag, ours, theirs) in flags {
        if let Some(ours) = ours
            && ours != theirs
        {
            return Err(conflict(flag, ours, theirs));
        }
    }
    if !c.overrides.is_empty() {
        let ours = c.parsed_overrides()?;
        if ours != h.overrides {
            let json = |o| serde_json::to_string(o).expect("overrides serialize");
            return Err(conflict("--override", json(&ours), json(&h.overrides)));
        }
    }
    Ok(())
}

/// The inputs of a vectors file (its c, n and coef columns).
fn file_inputs(path: &Path) -> Result<Vec<Input>, Failure> {
    let (_, rows) = vectors::read(path).map_err(|e| fsutil::path_error(e, "read", path))?;
    Ok(rows
        .iter()
        .map(|r| Input {
            c: r[0] as u64,
            n: r[1] as u64,
            coef: r[2] as u64,
        })
        .collect())
}

/// The design files of `--rtl DIR`; an empty or unreadable directory, or one that does not
/// define the module `top`, is an error.
fn user_sources(dir: &Path, hdl: Hdl, top: &str) -> Result<Vec<PathBuf>, Failure> {
    let found = match hdl {
        Hdl::Verilog => kit::design_sources(dir)?,
        Hdl::Vhdl => kit_vhdl::design_sources(dir)?,
    };
    if found.is_empty() {
        let files = match hdl {
            Hdl::Verilog => ".v or .sv",
            Hdl::Vhdl => ".vhd or .vhdl",
        };
        return Err(InputError::new(
            "--rtl",
            dir.display(),
            format!("a directory holding the design's {files} files"),
        )
        .into());
    }
    kit::require_top(&found, top, dir)?;
    Ok(found)
}

/// Runs the kit's testbench: on `--rtl DIR`'s files, or on the generated design (AXI4-Stream).
fn run_kit(
    dp: &Datapath,
    options: &RtlOptions,
    inputs: &mut [Input],
    user_sources: Option<Vec<PathBuf>>,
    copts: &CosimOptions,
) -> Result<CosimReport, Failure> {
    vectors::apply_options(dp, options, inputs);
    let generated = fsutil::TempDir::new_in(&copts.build_dir, ".design-")?;
    let sources = match user_sources {
        Some(found) => found,
        None => {
            let design = rtl::generate(dp, options);
            let mut paths = Vec::new();
            for (name, text) in &design.files {
                let path = generated.path().join(name);
                fsutil::write_atomic(&path, text.as_bytes())?;
                paths.push(path);
            }
            paths
        }
    };
    let percent = |p: f64| (p * 100.0).round() as u32;
    let how = kit::KitRun {
        simulator: copts.simulator,
        seed: copts.seed,
        gaps: percent(copts.bubbles),
        stalls: percent(copts.stalls),
        build_dir: copts.build_dir.clone(),
        trace: copts.trace.clone(),
    };
    match how.simulator {
        Simulator::Ghdl => kit_vhdl::run(dp, options, inputs, &sources, &how),
        _ => kit::run(dp, options, inputs, &sources, &how),
    }
    .map_err(failure)
}

/// Escapes text for XML.
fn xml(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A JUnit XML report of one co-simulation: one test case, failed when any vector failed.
/// The version of the JUnit report: bumped whenever [`JUNIT_TEMPLATE`] changes.
pub const JUNIT_VERSION: u32 = 1;

/// The JUnit report, each varying value as `{name}` (`{failure}` is empty or one `<failure>`
/// line); its schema is this text.
pub const JUNIT_TEMPLATE: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<testsuites tests="1" failures="{failures}" time="{time}">
  <testsuite name="schlick-rtl cosim" tests="1" failures="{failures}" time="{time}">
    <properties>
      <property name="format" value="schlick-rtl-junit"/>
      <property name="format_version" value="{format_version}"/>
      <property name="config_hash" value="{config_hash}"/>
    </properties>
    <testcase classname="schlick-rtl.cosim.{simulator}" name="{name}" time="{time}">
{failure}      <system-out>{summary}</system-out>
    </testcase>
  </testsuite>
</testsuites>
"#;

fn junit(dp: &Datapath, report: &CosimReport, wall: f64) -> String {
    let name = format!(
        "W={} form={} hash={} ({} vectors)",
        dp.config.bits,
        dp.config.form.name(),
        dp.hash,
        report.vectors
    );
    let failure = if report.ok() {
        String::new()
    } else {
        format!(
            "      <failure message=\"{}\">{}</failure>\n",
            xml(&report.summary()),
            xml(&report.lines.join("\n"))
        )
    };
    [
        ("{failures}", u8::from(!report.ok()).to_string()),
        ("{time}", format!("{wall:.3}")),
        ("{format_version}", JUNIT_VERSION.to_string()),
        ("{config_hash}", xml(&dp.hash)),
        ("{simulator}", report.simulator.name().to_string()),
        ("{name}", xml(&name)),
        ("{summary}", xml(&report.summary())),
        ("{failure}", failure),
    ]
    .iter()
    .fold(JUNIT_TEMPLATE.to_string(), |text, (key, value)| {
        text.replace(key, value)
    })
}

/// What `cosim --json` prints.
#[derive(serde::Serialize, schemars::JsonSchema)]
pub struct Report {
    /// `verilator` or `icarus`.
    simulator: &'static str,
    /// W.
    bits: u32,
    /// The lobe's form.
    form: &'static str,
    /// The configuration hash.
    config_hash: String,
    /// Pipeline latency, cycles.
    latency: u32,
    /// The top module.
    top: String,
    /// `pipeline` or `axis`.
    interface: &'static str,
    /// The `--rtl` directory simulated, if not the generated design.
    rtl_dir: Option<String>,
    /// Vectors simulated.
    vectors: u64,
    /// Vectors that passed every stage.
    passed: u64,
    /// Vectors that failed.
    failed: u64,
    /// Whether every vector passed.
    ok: bool,
    /// Clock cycles simulated.
    cycles: u64,
    /// Whether the simulation build came from the cache.
    build_cached: bool,
    /// Seconds spent building (0 when cached).
    build_seconds: f64,
    /// Seconds of the simulation loop.
    sim_seconds: f64,
    /// Vectors per second of the simulation loop.
    vectors_per_second: f64,
    /// Seconds of the whole command.
    wall_seconds: f64,
    /// The waveform file, if one was asked for.
    trace: Option<String>,
    /// The JUnit report, if one was asked for.
    junit: Option<String>,
    /// The testbench's output, line by line.
    lines: Vec<String>,
    /// With `--netlist`: the netlist simulated (target, Yosys, its cells, the models);
    /// `null` for the RTL.
    netlist: Option<Netlist>,
}

impl crate::formats::PublicFormat for Report {
    const NAME: &'static str = "cosim";
    const VERSION: u32 = 2;
}

/// Runs `cosim`; with `--vectors` the file's header supplies the configuration flags left out.
pub fn run(args: Args, print: Output) -> Result<i32, Failure> {
    let sim = args.sim;
    // A file's header is checked against the flags first, then its lines.
    let header = match &args.vectors {
        Some(path) => Some(vectors::check_header(path)?),
        None => None,
    };
    let dp = match (&args.vectors, &header) {
        (Some(path), Some((header, dp))) => {
            from_header(&args.datapath, header, path)?;
            // The options (a constant's default among them) take the unspecialized datapath.
            dp.specialize(Default::default())
        }
        _ => args.datapath.datapath()?,
    };
    let options = args.coef.options(&dp)?;
    if let (Some(path), Some((header, _))) = (&args.vectors, &header) {
        vectors::check_variant(header, &dp, path, options.variant())?;
        // Then every line, the model's values among them, before anything is printed.
        vectors::check_file(path)?;
    }
    let hdl = args.coef.hdl(&options, Some(sim))?;
    if hdl != sim.hdl() {
        return Err(InputError::new(
            "--hdl",
            hdl.name(),
            format!("{} with --sim {}", sim.hdl().name(), sim.name()),
        )
        .into());
    }
    if !["-O0", "-O1", "-O2", "-O3", "-Os"].contains(&args.cxx_opt.as_str()) {
        return Err(
            InputError::new("--cxx-opt", &args.cxx_opt, "-O0, -O1, -O2, -O3 or -Os").into(),
        );
    }
    if let Some(t) = &args.trace {
        let ext = t.extension().map(|e| e.to_string_lossy().to_lowercase());
        if !matches!(ext.as_deref(), Some("vcd" | "fst")) {
            return Err(InputError::new("--trace", t.display(), "a FILE.vcd or FILE.fst").into());
        }
    }
    let (yosys, booth) = args.yosys.choice()?;
    if args.netlist {
        if sim == Simulator::Ghdl {
            return Err(
                InputError::new("--sim", "ghdl", "verilator or icarus with --netlist").into(),
            );
        }
        if options.interface == Interface::Axis {
            return Err(InputError::new("--interface", "axis", "pipeline with --netlist").into());
        }
    } else if yosys != crate::eda::synth::Yosys::System || booth {
        return Err(InputError::described(
            if booth { "--booth" } else { "--yosys" },
            "chooses how --netlist synthesizes; give it with --netlist",
        )
        .into());
    }
    let kit_run = args.rtl.is_some() || args.netlist || options.interface == Interface::Axis;
    // Only the Verilator testbench replays a failure window; everything else traces it all.
    let trace_all = args.trace_all || sim != Simulator::Verilator || kit_run;
    let jobs = args.jobs.unwrap_or(0);
    cosim::require(sim).map_err(failure)?;
    let build_dir = args
        .build_dir
        .clone()
        .unwrap_or_else(cosim::default_build_dir);
    fsutil::check_output_dir(&build_dir)?;
    for file in [&args.trace, &args.junit].into_iter().flatten() {
        fsutil::check_output_file(file)?;
    }
    let mut rtl_sources = args
        .rtl
        .as_deref()
        .map(|dir| user_sources(dir, hdl, &options.top))
        .transpose()?;
    // The netlist's folder lives until the simulation has run.
    let netlist_dir = match args.netlist {
        true => Some(fsutil::TempDir::new_in(&build_dir, ".netlist-")?),
        false => None,
    };
    let netlist = if let Some(netlist_dir) = &netlist_dir {
        let flow = crate::eda::synth::Flow::with(dp.config.target, yosys, booth);
        let design = rtl::generate(&dp, &options).into();
        let made = netlist::synthesize(&design, netlist_dir.path(), flow, NETLIST_TOOL_LIMIT)
            .map_err(|e| match e {
                NetlistError::Input(e) => Failure::Input(e),
                NetlistError::Tool(e) => Failure::Other(e),
            })?;
        rtl_sources = Some(made.sources.clone());
        Some(made)
    } else {
        None
    };
    let copts = CosimOptions {
        simulator: sim,
        seed: args.selection.seed,
        bubbles: args.bubbles,
        stalls: args.stalls,
        trace: args.trace.clone(),
        trace_all,
        jobs,
        keep_going: args.keep_going,
        build_dir,
        cxx_opt: args.cxx_opt.clone(),
        // A --vectors file was checked completely above; generated vectors are the model's.
        check_expected: false,
    };
    let text = !print.json;
    if text {
        outln!(
            "cosim W={} form={} hash={} latency={} sim={} {}",
            dp.config.bits,
            dp.config.form.name(),
            dp.hash,
            dp.latency(),
            sim.name(),
            options.describe()
        )?;
        if let Some(n) = &netlist {
            outln!(
                "netlist: {} by {}: {}; models {}",
                n.target.device(),
                n.yosys,
                n.describe_cells(),
                if n.models.is_empty() {
                    "none (Yosys writes its own gates as plain Verilog)".to_string()
                } else {
                    n.models.join(", ")
                }
            )?;
        }
    }
    let start = Instant::now();
    let mut inputs = match &args.vectors {
        Some(path) if kit_run => Some(file_inputs(path)?),
        Some(_) => None,
        None => {
            let selection = args.selection.selection(&dp)?;
            let inputs = vectors::inputs(&dp, &selection)?;
            if text {
                outln!(
                    "vectors: {} {} (model evaluated in {:.2} s so far)",
                    inputs.len(),
                    args.selection.label(),
                    start.elapsed().as_secs_f64()
                )?;
            }
            Some(inputs)
        }
    };
    let report = match (&args.vectors, inputs.as_mut()) {
        (_, Some(inputs)) if kit_run => run_kit(&dp, &options, inputs, rtl_sources, &copts)?,
        (_, Some(inputs)) => {
            cosim::cosim_inputs(&dp, &options, inputs, &copts, text).map_err(failure)?
        }
        (Some(path), None) => {
            cosim::cosim_file(&dp, &options, path, &copts, text).map_err(failure)?
        }
        (None, None) => unreachable!("inputs come from a file or a selection"),
    };
    cosim::check_trace_written(&copts, &report)?;
    let wall = start.elapsed().as_secs_f64();
    if let Some(path) = &args.junit {
        fsutil::write_atomic(path, junit(&dp, &report, wall).as_bytes())?;
    }
    if print.json {
        print_json(&Report {
            simulator: sim.name(),
            bits: dp.config.bits,
            form: dp.config.form.name(),
            config_hash: dp.hash.clone(),
            latency: dp.latency(),
            top: options.top.clone(),
            interface: match options.interface {
                Interface::Pipeline => "pipeline",
                Interface::Axis => "axis",
            },
            rtl_dir: args.rtl.as_ref().map(|p| p.display().to_string()),
            vectors: report.vectors,
            passed: report.passed,
            failed: report.failed,
            ok: report.ok(),
            cycles: report.cycles,
            build_cached: report.cached,
            build_seconds: report.build_seconds,
            sim_seconds: report.sim_seconds,
            vectors_per_second: report.vectors_per_second,
            wall_seconds: wall,
            trace: args.trace.as_ref().map(|p| p.display().to_string()),
            junit: args.junit.as_ref().map(|p| p.display().to_string()),
            lines: report.lines.clone(),
            netlist: netlist.clone(),
        })?;
    } else {
        if kit_run {
            for line in report
                .lines
                .iter()
                .filter(|l| cosim::parse_summary(l).is_none())
            {
                outln!("{line}")?;
            }
        }
        outln!(
            "{}: build {} ({:.2} s), {} vectors in {:.3} s of simulation: {:.3e} vectors/s, {} cycles; wall {:.2} s",
            sim.name(),
            if report.cached { "cached" } else { "fresh" },
            report.build_seconds,
            report.passed + report.failed,
            report.sim_seconds,
            report.vectors_per_second,
            report.cycles,
            wall
        )?;
        outln!("{}", report.summary())?;
    }
    Ok(if report.ok() { 0 } else { 1 })
}
