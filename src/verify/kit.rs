//! The verification kit `gen` writes beside the Verilog, for a user's own flow with no Rust:
//! the vectors as `$readmemh` files (`vectors_<column>.memh`), a self-checking Verilog
//! testbench `tb_<top>.v` that prints `N passed, M failed` and exits non-zero (`$fatal`) when
//! M > 0, a cocotb test `test_<top>.py` driving the same vectors, and a `Makefile` running
//! them, which relies on their exit status. [`run`] runs the same testbench on
//! a design (the generated one, an AXI4-Stream wrapper, or a user's edited copy) against the
//! model.

use crate::datapath::Datapath;
use crate::eda::interrupt::InGroup;
use crate::eda::simulator::{self, Icarus, Verilator, Waveform};
use crate::error::InputError;
use crate::rtl::{self, Interface, RtlOptions};
use crate::verify::contract::Input;
use crate::verify::cosim::{CosimError, CosimReport, Simulator};
use askama::Template;
use std::path::{Path, PathBuf};

/// The cocotb test (static).
pub(crate) const COCOTB_TEST: &str = include_str!("../../testbenches/kit_test.py");
/// Prefix of the `$readmemh` files.
pub const MEMH_PREFIX: &str = "vectors_";

#[derive(Template)]
#[template(path = "kit_tb.v", escape = "none")]
struct TbTemplate<'a> {
    top: &'a str,
    tb: &'a str,
    hash: &'a str,
    options: &'a str,
    prefix: &'a str,
    count: usize,
    latency: u32,
    axis: bool,
    columns: &'a [(&'static str, u32)],
    drives: &'a [(&'static str, u32, &'static str)],
    fields: &'a [(&'static str, u32, u32, &'static str)],
    s_width: u32,
    m_width: u32,
    out_width: u32,
    sources: &'a [String],
    trace: &'a str,
}

#[derive(Template)]
#[template(path = "kit_Makefile", escape = "none")]
struct MakefileTemplate<'a> {
    top: &'a str,
    tb: &'a str,
    test: &'a str,
    hash: &'a str,
    sources: &'a [String],
    icarus_args: &'a str,
    verilator_args: &'a str,
}

#[derive(Template)]
#[template(path = "kit_cocotb.mk", escape = "none")]
struct CocotbMkTemplate<'a> {
    top: &'a str,
    test: &'a str,
    sources: &'a [String],
}

/// The name of the kit's testbench module (and file stem) for a top module.
pub fn tb_name(top: &str) -> String {
    format!("tb_{top}")
}

/// The four `$readmemh` columns and their widths: the inputs (as the design sees them) and the
/// model's output.
fn columns(dp: &Datapath) -> [(&'static str, u32); 4] {
    [
        ("c", dp.c.width()),
        ("n", dp.n.width()),
        ("coef", dp.coef.width()),
        ("out", dp.out.width()),
    ]
}

/// The `$readmemh` files of `inputs` (already passed through [`crate::verify::vectors::apply_options`]):
/// (file name, text), each a comment line then one hex value per line.
pub fn memh_files(dp: &Datapath, inputs: &[Input]) -> Vec<(String, String)> {
    memh_names(dp)
        .into_iter()
        .map(|(name, column)| {
            let mut text = Vec::new();
            write_memh(
                dp,
                column,
                inputs.len() as u64,
                inputs.iter().copied(),
                &mut text,
            )
            .expect("writing to memory");
            (name, String::from_utf8(text).expect("hex is UTF-8"))
        })
        .collect()
}

/// The `$readmemh` files' names and the column each holds.
pub fn memh_names(dp: &Datapath) -> Vec<(String, &'static str)> {
    columns(dp)
        .iter()
        .map(|&(name, _)| (format!("{MEMH_PREFIX}{name}.memh"), name))
        .collect()
}

/// Bytes the `$readmemh` files take per vector.
pub fn memh_bytes_per_vector(dp: &Datapath) -> u64 {
    columns(dp)
        .iter()
        .map(|&(_, width)| width.div_ceil(4) as u64 + 1)
        .sum()
}

/// Writes the `$readmemh` file of `column` for a stream of `count` inputs (already through
/// `apply_options`), in constant memory: a comment line, then one hex value per line.
pub fn write_memh(
    dp: &Datapath,
    column: &str,
    count: u64,
    inputs: impl Iterator<Item = Input>,
    w: &mut impl std::io::Write,
) -> std::io::Result<()> {
    let width = columns(dp)
        .iter()
        .find(|c| c.0 == column)
        .map_or(1, |c| c.1);
    let digits = width.div_ceil(4) as usize;
    writeln!(
        w,
        "// schlick-rtl vectors, column {column} ({width} bits), {count} values, configuration {}",
        dp.hash
    )?;
    for input in inputs {
        let v = match column {
            "c" => input.c as u128,
            "n" => input.n as u128,
            "coef" => input.coef as u128,
            _ => crate::datapath::evaluate(dp, input.c, input.n, input.coef)
                .get(crate::datapath::Signal::Out),
        };
        writeln!(w, "{v:0digits$x}")?;
    }
    Ok(())
}

/// The self-checking testbench of the design under `options`, reading `prefix`<column>.memh;
/// `sources` are the design's files, named in its usage comment; `trace` (a `.vcd` or `.fst`
/// path, empty for none) dumps the whole run.
pub fn testbench(
    dp: &Datapath,
    options: &RtlOptions,
    count: usize,
    prefix: &str,
    sources: &[String],
    trace: &str,
) -> String {
    let cols = columns(dp);
    let width = |column: &str| cols.iter().find(|c| c.0 == column).map_or(0, |c| c.1);
    let drives: Vec<(&'static str, u32, &'static str)> = rtl::input_ports(options)
        .into_iter()
        .map(|(port, column)| (port, width(column), column))
        .collect();
    let fields: Vec<(&'static str, u32, u32, &'static str)> = rtl::axis_fields(dp, options)
        .into_iter()
        .zip(&drives)
        .map(|((port, w, lsb), d)| (port, w, lsb, d.2))
        .collect();
    let (s_width, m_width) = rtl::axis_width(dp, options);
    let describe = options.describe();
    TbTemplate {
        top: &options.top,
        tb: &tb_name(&options.top),
        hash: &dp.hash,
        options: &describe,
        prefix,
        count: count.max(1),
        latency: dp.latency(),
        axis: options.interface == Interface::Axis,
        columns: &cols,
        drives: &drives,
        fields: &fields,
        s_width,
        m_width,
        out_width: dp.out.width(),
        sources,
        trace,
    }
    .render()
    .expect("kit testbench renders")
        + "\n"
}

/// Every kit file `gen` writes beside the design's `sources` for `count` vectors but the
/// `$readmemh` vectors themselves ([`write_memh`], streamed): the testbench, the cocotb
/// test, the Makefile and cocotb's makefile. (name, text).
pub fn files(
    dp: &Datapath,
    options: &RtlOptions,
    count: usize,
    sources: &[String],
) -> Vec<(String, String)> {
    let top = options.top.as_str();
    let tb = tb_name(top);
    let test = format!("test_{top}");
    let mut out = Vec::new();
    out.push((
        format!("{tb}.v"),
        testbench(dp, options, count, MEMH_PREFIX, sources, ""),
    ));
    out.push((format!("{test}.py"), COCOTB_TEST.to_string()));
    // The Makefile's two simulator lines are the runner's builds, on the same files.
    let files = vec![format!("{tb}.v"), "$(SOURCES)".to_string()];
    let mut icarus = Icarus::testbench(&tb, format!("{tb}.vvp"));
    icarus.files = files.clone();
    let mut verilator = Verilator::testbench(&tb, &tb);
    verilator.files = files;
    let makefile = MakefileTemplate {
        top,
        tb: &tb,
        test: &test,
        hash: &dp.hash,
        sources,
        icarus_args: &icarus.args().join(" "),
        verilator_args: &verilator.args().join(" "),
    }
    .render()
    .expect("kit makefile renders")
        + "\n";
    out.push(("Makefile".into(), makefile));
    let mk = CocotbMkTemplate {
        top,
        test: &test,
        sources,
    }
    .render()
    .expect("cocotb makefile renders")
        + "\n";
    out.push(("cocotb.mk".into(), mk));
    out
}

/// The Verilog files of a user's design directory: every `*.v` and `*.sv` but the kit's own
/// testbenches (`tb_*.v`), sorted.
pub fn design_sources(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    sources_ending(dir, &[".v", ".sv"])
}

/// The files of a user's design directory whose names end in one of `endings`, but the kit's
/// own testbenches (`tb_*`), sorted.
pub fn sources_ending(dir: &Path, endings: &[&str]) -> std::io::Result<Vec<PathBuf>> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| crate::fsutil::path_error(e, "read", dir))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let name = p.file_name().unwrap_or_default().to_string_lossy();
            endings.iter().any(|e| name.ends_with(e)) && !name.starts_with("tb_")
        })
        .collect();
    out.sort();
    Ok(out)
}

/// Refuses, up front, a user's design whose files define no module (Verilog) or entity (VHDL)
/// named `top`: one line naming the missing module and the ones found.
pub fn require_top(sources: &[PathBuf], top: &str, dir: &Path) -> Result<(), InputError> {
    let mut found = Vec::new();
    for path in sources {
        let text = std::fs::read(path)
            .map(|b| String::from_utf8_lossy(&b).into_owned())
            .unwrap_or_default();
        let mut words = text
            .split(|ch: char| !(ch.is_ascii_alphanumeric() || ch == '_' || ch == '$'))
            .filter(|w| !w.is_empty());
        while let Some(word) = words.next() {
            let vhdl = word.eq_ignore_ascii_case("entity");
            if (word == "module" || word == "macromodule" || vhdl)
                && let Some(name) = words.next()
            {
                if name == top || (vhdl && name.eq_ignore_ascii_case(top)) {
                    return Ok(());
                }
                if !found.contains(&name.to_string()) {
                    found.push(name.to_string());
                }
            }
        }
    }
    let listed = if found.is_empty() {
        "none".to_string()
    } else {
        found.join(", ")
    };
    Err(InputError::new(
        "--top",
        top,
        format!(
            "a module (entity) that the files of --rtl {} define; they define: {listed}",
            dir.display()
        ),
    ))
}

/// How a kit run simulates.
#[derive(Clone, Debug)]
pub struct KitRun {
    /// Icarus, or Verilator (`--binary --timing`).
    pub simulator: Simulator,
    /// Seed of the random gaps, stalls and backpressure.
    pub seed: u64,
    /// Percent of cycles with a bubble (pipeline) or a gap (AXI4-Stream).
    pub gaps: u32,
    /// Percent of cycles with `ce` low (pipeline) or `m_axis_tready` low (AXI4-Stream).
    pub stalls: u32,
    /// Where the temporary simulation directory goes.
    pub build_dir: PathBuf,
    /// A waveform of the whole run (`.vcd`, or `.fst` with Icarus/Verilator's FST writer).
    pub trace: Option<PathBuf>,
}

fn tool_failure(what: &str, out: &std::process::Output) -> CosimError {
    CosimError::Build(format!("{what}:\n{}", simulator::log_of(out)))
}

/// Runs the kit's testbench on the design `sources` (top module `options.top`, interface
/// `options.interface`) with `inputs` (already through `apply_options`): the model's outputs
/// are the reference, the latency is whatever the design has.
pub fn run(
    dp: &Datapath,
    options: &RtlOptions,
    inputs: &[Input],
    sources: &[PathBuf],
    how: &KitRun,
) -> Result<CosimReport, CosimError> {
    crate::verify::cosim::require(how.simulator)?;
    let start = std::time::Instant::now();
    let dir = crate::fsutil::TempDir::new_in(&how.build_dir, &format!(".kit-{}-", dp.hash))?;
    for (name, text) in memh_files(dp, inputs) {
        std::fs::write(dir.path().join(name), text)?;
    }
    let tb = tb_name(&options.top);
    let abs: Vec<PathBuf> = sources
        .iter()
        .map(std::fs::canonicalize)
        .collect::<Result<_, _>>()?;
    let names: Vec<String> = abs.iter().map(|p| p.display().to_string()).collect();
    let trace = match &how.trace {
        Some(t) => std::path::absolute(t)?.display().to_string(),
        None => String::new(),
    };
    let text = testbench(dp, options, inputs.len(), MEMH_PREFIX, &names, &trace);
    std::fs::write(dir.path().join(format!("{tb}.v")), text)?;
    let seed = (how.seed as u32).max(1).to_string();
    let gaps = how.gaps.min(99);
    let stalls = how.stalls.min(99);
    let (gap_name, stall_name) = match options.interface {
        Interface::Pipeline => ("BUBBLES", "STALLS"),
        Interface::Axis => ("GAPS", "BACKPRESSURE"),
    };
    let params = vec![
        ("SEED".to_string(), seed),
        (gap_name.to_string(), gaps.to_string()),
        (stall_name.to_string(), stalls.to_string()),
    ];
    let mut files = vec![format!("{tb}.v")];
    files.extend(names);
    let waveform = how.trace.as_deref().map(Waveform::of);
    let build_seconds;
    let run_out = match how.simulator {
        Simulator::Icarus => {
            let mut sim = Icarus::testbench(&tb, "tb.vvp");
            sim.params = params;
            sim.files = files;
            let out = sim.compile(dir.path())?;
            if !out.status.success() {
                return Err(tool_failure("iverilog failed", &out));
            }
            build_seconds = start.elapsed().as_secs_f64();
            sim.run(dir.path(), waveform).output_in_group()?
        }
        Simulator::Verilator => {
            let mut sim = Verilator::testbench(&tb, "tb");
            sim.jobs = Some(2);
            sim.params = params;
            sim.waveform = waveform;
            sim.files = files;
            let out = sim.build(dir.path())?;
            if !out.status.success() {
                return Err(tool_failure("verilator failed", &out));
            }
            build_seconds = start.elapsed().as_secs_f64();
            sim.run(dir.path()).output_in_group()?
        }
        // The VHDL kit has its own testbench and runner (verify::kit_vhdl).
        Simulator::Ghdl => {
            return Err(CosimError::Input(crate::error::InputError::new(
                "--sim",
                "ghdl",
                "icarus or verilator for Verilog sources (GHDL runs the VHDL kit, --hdl vhdl)",
            )));
        }
    };
    let lines: Vec<String> = String::from_utf8_lossy(&run_out.stdout)
        .lines()
        .map(str::to_string)
        .collect();
    let summary = lines
        .iter()
        .rev()
        .find_map(|l| crate::verify::cosim::parse_summary(l))
        .ok_or_else(|| {
            CosimError::Run(format!(
                "{}{}",
                lines.join("\n"),
                String::from_utf8_lossy(&run_out.stderr)
            ))
        })?;
    let sim_seconds = start.elapsed().as_secs_f64() - build_seconds;
    Ok(CosimReport {
        simulator: how.simulator,
        vectors: inputs.len() as u64,
        passed: summary.0,
        failed: summary.1,
        cycles: crate::verify::cosim::stat(&lines, "cycles").unwrap_or(0.0) as u64,
        sim_seconds,
        vectors_per_second: (summary.0 + summary.1) as f64 / sim_seconds.max(1e-9),
        build_seconds,
        cached: false,
        build_dir: how.build_dir.clone(),
        lines,
    })
}
