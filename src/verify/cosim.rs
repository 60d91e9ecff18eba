//! Co-simulation (docs/math.md §7, issue 3): the generated RTL against the model's vectors, cycle by
//! cycle, on Verilator (the C++ testbench of `testbenches/`, built with
//! `--cc --exe --build -O3` and cached per configuration) and on Icarus Verilog (a generated
//! Verilog testbench, the second, independent simulator).
//!
//! Both testbenches stream one vector per clock with random bubbles and clock-enable stalls,
//! compare every stage register at its cycle and the output at the latency, and end with the
//! line `N passed, M failed`. GHDL runs the VHDL design through its own testbench ([`ghdl`]).

use crate::datapath::{Datapath, hex_prefix};
use crate::eda::interrupt::InGroup;
use crate::eda::simulator::{
    self, IVERILOG, Icarus, VERILATOR, VVP, Verilator, VerilatorMode, Warnings, Waveform,
};
use crate::eda::tools::{find_on_path, tool_version};
use crate::error::InputError;
use crate::fsutil;
use crate::rtl::{self, Hdl, RtlDesign, RtlOptions};
use crate::verify::contract::Input;
use crate::verify::vectors::{self, Column, VectorsError};
use askama::Template;
use sha2::{Digest, Sha256};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

mod ghdl;
use ghdl::cosim_ghdl;

/// The C++ testbench main program (static).
const COSIM_MAIN: &str = include_str!("../../testbenches/cosim_main.cpp");
/// Helpers of the C++ testbench (static).
const TB_UTIL: &str = include_str!("../../testbenches/tb_util.h");

/// Which simulator runs the vectors.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Simulator {
    /// Verilator: compiled C++ model, the fast path.
    Verilator,
    /// Icarus Verilog: event-driven interpreter, the independent cross-check.
    Icarus,
    /// GHDL: the VHDL-2008 design (`--hdl vhdl`) under a generated VHDL testbench.
    Ghdl,
}

impl Simulator {
    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Simulator::Verilator => "verilator",
            Simulator::Icarus => "icarus",
            Simulator::Ghdl => "ghdl",
        }
    }

    /// The language of the design the simulator runs.
    pub fn hdl(self) -> Hdl {
        match self {
            Simulator::Verilator | Simulator::Icarus => Hdl::Verilog,
            Simulator::Ghdl => Hdl::Vhdl,
        }
    }

    /// The programs the simulator needs on PATH.
    pub fn programs(self) -> &'static [&'static str] {
        match self {
            Simulator::Verilator => &[VERILATOR],
            Simulator::Icarus => &[IVERILOG, VVP],
            Simulator::Ghdl => &["ghdl"],
        }
    }
}

impl std::str::FromStr for Simulator {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "verilator" => Ok(Simulator::Verilator),
            "icarus" | "iverilog" => Ok(Simulator::Icarus),
            "ghdl" => Ok(Simulator::Ghdl),
            _ => Err("simulator must be one of: verilator, icarus, ghdl".into()),
        }
    }
}

/// A co-simulation failure (not a mismatch: those are in [`CosimReport`]).
#[derive(Debug)]
pub enum CosimError {
    /// The simulator is not installed: reported as one line, exit 2.
    MissingSimulator(InputError),
    /// Bad options.
    Input(InputError),
    /// Building the simulation failed (the tool's log).
    Build(String),
    /// The testbench could not run (malformed vectors, crash): its output.
    Run(String),
    /// Writing vectors failed.
    Vectors(VectorsError),
    /// I/O.
    Io(std::io::Error),
}

impl std::fmt::Display for CosimError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CosimError::MissingSimulator(e) | CosimError::Input(e) => write!(f, "{e}"),
            CosimError::Build(log) => write!(f, "simulation build failed:\n{log}"),
            CosimError::Run(log) => write!(f, "testbench failed to run:\n{log}"),
            CosimError::Vectors(e) => write!(f, "{e}"),
            CosimError::Io(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for CosimError {}

impl From<std::io::Error> for CosimError {
    fn from(e: std::io::Error) -> Self {
        CosimError::Io(e)
    }
}

impl From<VectorsError> for CosimError {
    fn from(e: VectorsError) -> Self {
        CosimError::Vectors(e)
    }
}

impl From<InputError> for CosimError {
    fn from(e: InputError) -> Self {
        CosimError::Input(e)
    }
}

/// How to run a co-simulation.
#[derive(Clone, Debug)]
pub struct CosimOptions {
    /// Which simulator.
    pub simulator: Simulator,
    /// Seed of the bubble/stall pattern.
    pub seed: u64,
    /// Probability that a cycle offers no vector (in_valid low).
    pub bubbles: f64,
    /// Probability that a cycle has the clock enable low.
    pub stalls: f64,
    /// A waveform, VCD or (by the extension `.fst`) FST: on Verilator of the cycles before the
    /// first mismatch (a trace-enabled build), or of the whole run with `trace_all`.
    pub trace: Option<PathBuf>,
    /// Trace the whole run (Verilator on one thread; the only mode on Icarus).
    pub trace_all: bool,
    /// Verilator: independent models on this many threads, each on a contiguous share
    /// (0: automatic, one per million vectors up to the number of cores).
    pub jobs: usize,
    /// Do not stop at the first mismatch.
    pub keep_going: bool,
    /// Root of the cached builds (`build/cosim` by default).
    pub build_dir: PathBuf,
    /// C++ optimization of the Verilator build (`-O3` by default; tests use `-O1`/`-O0` to
    /// build faster).
    pub cxx_opt: String,
    /// Check every expected value of a vectors file against the model before simulating (the
    /// default), so a wrong file is an input error and a mismatch always the RTL's. Off for
    /// files the model has just written, and for tests of the testbench's own comparison.
    pub check_expected: bool,
}

impl Default for CosimOptions {
    fn default() -> Self {
        CosimOptions {
            simulator: Simulator::Verilator,
            seed: 1,
            bubbles: 0.05,
            stalls: 0.05,
            trace: None,
            trace_all: false,
            jobs: 1,
            keep_going: false,
            build_dir: default_build_dir(),
            cxx_opt: "-O3".into(),
            check_expected: true,
        }
    }
}

/// Kept here too: the co-simulation's callers ask it of a `--trace` path.
pub use crate::eda::simulator::is_fst;

/// The project's cache of simulation builds: `$SCHLICK_BUILD_DIR/cosim`, else
/// `$XDG_CACHE_HOME/schlick-rtl/cosim`, else `$HOME/.cache/schlick-rtl/cosim` — never a
/// directory made wherever the command happens to run (`--build-dir` overrides it).
pub fn default_build_dir() -> PathBuf {
    let var = |name: &str| std::env::var_os(name).filter(|v| !v.is_empty());
    if let Some(dir) = var("SCHLICK_BUILD_DIR") {
        return PathBuf::from(dir).join("cosim");
    }
    let cache = var("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .or_else(|| var("HOME").map(|h| PathBuf::from(h).join(".cache")))
        .unwrap_or_else(std::env::temp_dir);
    cache.join("schlick-rtl").join("cosim")
}

/// What a co-simulation run found.
#[derive(Clone, Debug, PartialEq)]
pub struct CosimReport {
    /// Which simulator.
    pub simulator: Simulator,
    /// Vectors in the file.
    pub vectors: u64,
    /// Vectors that passed every stage.
    pub passed: u64,
    /// Vectors that failed (at most 1 unless `keep_going`).
    pub failed: u64,
    /// Clock cycles simulated.
    pub cycles: u64,
    /// Seconds of the simulation loop only (vectors already in memory).
    pub sim_seconds: f64,
    /// Vectors per second of the simulation loop.
    pub vectors_per_second: f64,
    /// Seconds spent building (0 when cached).
    pub build_seconds: f64,
    /// Whether the build came from the cache.
    pub cached: bool,
    /// Build directory.
    pub build_dir: PathBuf,
    /// The testbench's output, line by line (the last is `N passed, M failed`).
    pub lines: Vec<String>,
}

impl CosimReport {
    /// Whether every vector passed.
    pub fn ok(&self) -> bool {
        self.failed == 0 && self.passed == self.vectors
    }

    /// The testbench's last line.
    pub fn summary(&self) -> String {
        format!("{} passed, {} failed", self.passed, self.failed)
    }
}

/// Checks that a simulator's programs are installed.
pub fn require(sim: Simulator) -> Result<(), CosimError> {
    for program in sim.programs() {
        if find_on_path(program).is_none() {
            let package = match sim {
                Simulator::Verilator => "verilator",
                Simulator::Icarus => "iverilog",
                Simulator::Ghdl => "ghdl",
            };
            return Err(CosimError::MissingSimulator(InputError::new(
                "--sim",
                sim.name(),
                format!(
                    "an installed simulator: `{program}` is not on PATH (install the Debian package `{package}`, e.g. `make tools`)"
                ),
            )));
        }
    }
    Ok(())
}

/// Keeps the Verilator runtime objects of a build for later builds (atomically renamed).
fn save_runtime(obj: &Path, runtime: &Path, root: &Path) -> std::io::Result<()> {
    let tmp = fsutil::TempDir::new_in(root, ".runtime-")?;
    for entry in std::fs::read_dir(obj)?.flatten() {
        let name = entry.file_name().to_string_lossy().to_string();
        if name.starts_with("verilated") && (name.ends_with(".o") || name.ends_with(".d")) {
            std::fs::copy(entry.path(), tmp.path().join(&name))?;
        }
    }
    let path = tmp.keep();
    if std::fs::rename(&path, runtime).is_err() {
        let _ = std::fs::remove_dir_all(&path);
    }
    Ok(())
}

/// Words (32-bit) a signal of `width` bits takes in the testbench's vector layout.
fn words(width: u32) -> u32 {
    if width <= 32 {
        1
    } else if width <= 64 {
        2
    } else {
        width.div_ceil(32)
    }
}

struct TbColumn {
    name: String,
    format: String,
    stage: i64,
    width: u32,
    offset: u32,
    words: u32,
}

struct TbStage {
    name: String,
    /// (register, word offset, column index)
    regs: Vec<(String, u32, usize)>,
}

#[derive(Template)]
#[template(path = "tb_config.h", escape = "none")]
struct TbConfigTemplate<'a> {
    hash: &'a str,
    options: &'a str,
    top: &'a str,
    latency: u32,
    words: u32,
    out_column: usize,
    columns: &'a [TbColumn],
    stages: &'a [TbStage],
    drives: &'a [(String, u32)],
    prefix: String,
}

#[derive(Template)]
#[template(path = "cosim.vlt", escape = "none")]
struct VltTemplate<'a> {
    top: &'a str,
    public: &'a [String],
}

struct IcarusColumn {
    name: String,
    width: u32,
}

struct IcarusStage {
    index: usize,
    name: String,
    /// (register, format, vectors column)
    regs: Vec<(String, String, String)>,
}

#[derive(Template)]
#[template(path = "icarus_tb.v", escape = "none")]
struct IcarusTemplate<'a> {
    hash: &'a str,
    options: &'a str,
    top: &'a str,
    count: usize,
    latency: u32,
    bubble_thr: u32,
    stall_thr: u32,
    seed: u32,
    drives: &'a [(String, u32, String)],
    out_width: u32,
    out_name: String,
    columns: &'a [IcarusColumn],
    stages: &'a [IcarusStage],
    vectors: String,
    scan_format: String,
    outputs: String,
    keep_going: bool,
    trace: String,
}

/// The RTL register a stage column holds.
fn register_of(column: &Column) -> String {
    column
        .register
        .clone()
        .expect("stage columns hold registers")
}

/// The generated testbench files for Verilator: (name, text).
fn verilator_tb_files(dp: &Datapath, options: &RtlOptions) -> Vec<(String, String)> {
    let dp = &options.datapath(dp);
    let cols = vectors::columns(dp);
    let mut offset = 0;
    let tb_cols: Vec<TbColumn> = cols
        .iter()
        .map(|c| {
            let col = TbColumn {
                // Reports name a stage column by the RTL register it checks.
                name: c.register.clone().unwrap_or_else(|| c.name.clone()),
                format: c.format.notation(),
                stage: c.stage.map_or(-1, |s| s as i64),
                width: c.format.width(),
                offset,
                words: words(c.format.width()),
            };
            offset += col.words;
            col
        })
        .collect();
    let total_words = offset;
    let stages: Vec<TbStage> = (0..dp.latency() as usize)
        .map(|i| TbStage {
            name: format!("p{}", i + 1),
            regs: tb_cols
                .iter()
                .enumerate()
                .filter(|(_, c)| c.stage == i as i64)
                .map(|(ci, c)| (register_of(&cols[ci]), c.offset, ci))
                .collect(),
        })
        .collect();
    let drives: Vec<(String, u32)> = rtl::input_ports(options)
        .iter()
        .map(|(port, col)| {
            let c = tb_cols
                .iter()
                .find(|c| c.name == *col)
                .expect("input column");
            (port.to_string(), c.offset)
        })
        .collect();
    let out_column = tb_cols.len() - 1;
    let describe = options.describe();
    let config = TbConfigTemplate {
        hash: &dp.hash,
        options: &describe,
        top: &options.top,
        latency: dp.latency(),
        words: total_words,
        out_column,
        columns: &tb_cols,
        stages: &stages,
        drives: &drives,
        prefix: format!("{}__DOT__", options.top),
    }
    .render()
    .expect("tb_config renders")
        + "\n";
    let mut public: Vec<String> = cols
        .iter()
        .filter(|c| c.stage.is_some())
        .map(register_of)
        .collect();
    public.extend((1..=dp.latency()).map(|s| format!("p{s}_valid")));
    let vlt = VltTemplate {
        top: &options.top,
        public: &public,
    }
    .render()
    .expect("vlt renders")
        + "\n";
    vec![
        ("tb_config.h".into(), config),
        ("tb_util.h".into(), TB_UTIL.into()),
        ("cosim_main.cpp".into(), COSIM_MAIN.into()),
        ("cosim.vlt".into(), vlt),
    ]
}

/// A built Verilator simulation.
#[derive(Clone, Debug)]
pub struct VerilatorBuild {
    /// Its directory (`<build_dir>/<config hash>-<key>`).
    pub dir: PathBuf,
    /// The testbench executable.
    pub binary: PathBuf,
    /// Seconds the build took (0 when cached).
    pub seconds: f64,
    /// Whether it came from the cache.
    pub cached: bool,
}

fn write_files(dir: &Path, files: &[(String, String)]) -> std::io::Result<()> {
    for (name, text) in files {
        std::fs::write(dir.join(name), text)?;
    }
    Ok(())
}

/// Builds (or finds in the cache) the Verilator simulation of a design. The cache key is the
/// configuration hash plus a digest of every source and flag; builds happen in a temporary
/// directory renamed into place, so concurrent builds of the same key are safe.
pub fn build_verilator(
    dp: &Datapath,
    rtl_options: &RtlOptions,
    options: &CosimOptions,
) -> Result<VerilatorBuild, CosimError> {
    require(Simulator::Verilator)?;
    rtl_options.validate(dp)?;
    let design = rtl::generate(dp, rtl_options);
    let tb = verilator_tb_files(dp, rtl_options);
    let trace = options.trace.is_some();
    let fst = options.trace.as_deref().is_some_and(is_fst);
    let trace_level = u8::from(trace) + u8::from(fst);
    let mut build = Verilator::new(VerilatorMode::Model, Warnings::All, &design.top, "cosim_tb");
    build.opt = Some("-O3".into());
    build.mdir = Some("obj".into());
    build.jobs = Some(2);
    build.make_flags = Some(format!(
        "OPT_FAST={} OPT_SLOW=-O0 OPT_GLOBAL={}",
        options.cxx_opt, options.cxx_opt
    ));
    build.cflags = Some(format!("-std=c++17 -DTB_TRACE={trace_level}"));
    build.ldflags = Some("-pthread".into());
    build.waveform = options.trace.as_deref().map(Waveform::of);
    build.files.push("cosim.vlt".into());
    build
        .files
        .extend(design.files.iter().map(|(n, _)| n.clone()));
    build.files.push("cosim_main.cpp".into());
    let args = build.args();

    let mut hasher = Sha256::new();
    hasher.update(b"schlick-rtl verilator build v1\n");
    for (name, text) in design.files.iter().chain(tb.iter()) {
        hasher.update(name.as_bytes());
        hasher.update([0]);
        hasher.update(text.as_bytes());
        hasher.update([0]);
    }
    hasher.update(args.join(" ").as_bytes());
    let key = hex_prefix(&hasher.finalize(), 6);
    let dir = options.build_dir.join(format!("{}-{key}", dp.hash));
    let binary = build.executable(&dir);
    if binary.is_file() {
        return Ok(VerilatorBuild {
            dir,
            binary,
            seconds: 0.0,
            cached: true,
        });
    }
    let tmp = fsutil::TempDir::new_in(&options.build_dir, &format!(".tmp-{}-", dp.hash))?;
    write_files(tmp.path(), &design.files)?;
    write_files(tmp.path(), &tb)?;
    std::fs::write(tmp.path().join("manifest.json"), design.manifest.text())?;
    // Verilator's runtime objects (verilated.o, ...) depend only on the tool and the flags:
    // reuse them from an earlier build so `make` compiles only this design and the testbench.
    let runtime_key = {
        let mut h = Sha256::new();
        h.update(tool_version(VERILATOR).as_bytes());
        h.update(options.cxx_opt.as_bytes());
        h.update([trace_level]);
        hex_prefix(&h.finalize(), 6)
    };
    let runtime = options.build_dir.join(format!("runtime-{runtime_key}"));
    let obj = tmp.path().join("obj");
    std::fs::create_dir_all(&obj)?;
    if let Ok(entries) = std::fs::read_dir(&runtime) {
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().to_string();
            if std::fs::copy(entry.path(), obj.join(&name)).is_ok() && name.ends_with(".o") {
                // `make --old-file`: keep it although the generated makefile is newer.
                build.old_files.push(name);
            }
        }
    }
    let start = Instant::now();
    let output = build.build(tmp.path())?;
    let seconds = start.elapsed().as_secs_f64();
    if output.status.success() && !runtime.is_dir() {
        let _ = save_runtime(&obj, &runtime, &options.build_dir);
    }
    if !output.status.success() {
        let log = simulator::log_of(&output);
        let tail: Vec<&str> = log.lines().rev().take(40).collect();
        return Err(CosimError::Build(
            tail.into_iter().rev().collect::<Vec<_>>().join("\n"),
        ));
    }
    std::fs::write(
        tmp.path().join("build.txt"),
        format!(
            "{VERILATOR} {}\nbuild seconds {seconds:.2}\n",
            args.join(" ")
        ),
    )?;
    let tmp_path = tmp.keep();
    if std::fs::rename(&tmp_path, &dir).is_err() {
        // Another build of the same key won the race: use it.
        let _ = std::fs::remove_dir_all(&tmp_path);
        if !binary.is_file() {
            return Err(CosimError::Build(format!(
                "could not place the build at {}",
                dir.display()
            )));
        }
    }
    Ok(VerilatorBuild {
        dir,
        binary,
        seconds,
        cached: false,
    })
}

/// Parses a testbench's last line `N passed, M failed`.
pub fn parse_summary(line: &str) -> Option<(u64, u64)> {
    let (p, rest) = line.split_once(" passed, ")?;
    let f = rest.strip_suffix(" failed")?;
    Some((p.trim().parse().ok()?, f.trim().parse().ok()?))
}

/// The value of `key` on a testbench's `stats key=value …` line.
pub(crate) fn stat(lines: &[String], key: &str) -> Option<f64> {
    let line = lines.iter().find(|l| l.starts_with("stats "))?;
    line.split_whitespace()
        .find_map(|kv| kv.strip_prefix(key)?.strip_prefix('='))
        .and_then(|v| v.parse().ok())
}

/// Runs a process, collecting stdout lines, and noting when the line starting with `start`
/// and the line starting with `stop` arrived.
fn run_streaming(
    mut cmd: Command,
    echo: bool,
    start: &str,
    stop: &str,
) -> Result<(Vec<String>, Option<f64>, i32), CosimError> {
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn_in_group()?;
    let stdout = child.child().stdout.take().expect("piped stdout");
    let mut lines = Vec::new();
    let mut t0 = None;
    let mut elapsed = None;
    for line in BufReader::new(stdout).lines() {
        let line = line?;
        if line.starts_with(start) && t0.is_none() {
            t0 = Some(Instant::now());
        }
        if let (true, Some(t)) = (line.starts_with(stop), t0) {
            elapsed = Some(t.elapsed().as_secs_f64());
        }
        if echo && parse_summary(&line).is_none() {
            println!("{line}");
        }
        lines.push(line);
    }
    let mut err = String::new();
    if let Some(mut e) = child.child().stderr.take() {
        use std::io::Read;
        let _ = e.read_to_string(&mut err);
    }
    let status = child.wait()?;
    if !err.trim().is_empty() {
        lines.extend(err.lines().map(|l| format!("stderr: {l}")));
    }
    Ok((lines, elapsed, status.code().unwrap_or(-1)))
}

#[allow(clippy::too_many_arguments)]
fn report_from(
    sim: Simulator,
    mut lines: Vec<String>,
    code: i32,
    sim_seconds: f64,
    vectors: u64,
    build_seconds: f64,
    cached: bool,
    build_dir: PathBuf,
) -> Result<CosimReport, CosimError> {
    let at = lines
        .iter()
        .rposition(|l| parse_summary(l).is_some())
        .ok_or_else(|| CosimError::Run(lines.join("\n")))?;
    let summary = parse_summary(&lines[at]).expect("a summary line");
    // What the simulator prints after the summary ($fatal's own report) is not the testbench's.
    lines.truncate(at + 1);
    if code == 2 {
        // The testbench refused its input (malformed vectors, another configuration's file).
        if let Some(msg) = lines.iter().find_map(|l| l.strip_prefix("error: ")) {
            return Err(CosimError::Input(InputError::new(
                "--vectors",
                msg,
                "a schlick-rtl vectors file of this configuration",
            )));
        }
    }
    if code != 0 && code != 1 {
        return Err(CosimError::Run(lines.join("\n")));
    }
    let cycles = stat(&lines, "cycles").unwrap_or(0.0) as u64;
    Ok(CosimReport {
        simulator: sim,
        vectors,
        passed: summary.0,
        failed: summary.1,
        cycles,
        sim_seconds,
        vectors_per_second: (summary.0 + summary.1) as f64 / sim_seconds.max(1e-9),
        build_seconds,
        cached,
        build_dir,
        lines,
    })
}

/// Checks a vectors file completely (see [`vectors::check_file`]; without the model's values
/// unless `model`) and that it was written for `dp`; returns its vector count.
fn checked_count(dp: &Datapath, path: &Path, model: bool) -> Result<u64, CosimError> {
    let (header, _) = if model {
        vectors::check_file(path)?
    } else {
        vectors::check_structure(path)?
    };
    if header.hash != dp.hash {
        return Err(CosimError::Input(InputError::new(
            format!("--vectors {}", path.display()),
            format!(
                "written for configuration {} (bits={} form={}), the design is {}",
                header.hash,
                header.config.bits,
                header.config.form.name(),
                dp.hash
            ),
            "a vectors file of the design's configuration",
        )));
    }
    let expected = vectors::column_list(dp, header.version);
    if header.columns != expected {
        return Err(CosimError::Input(InputError::new(
            format!("--vectors {}", path.display()),
            "columns of another schedule or design variant",
            format!(
                "vectors of this design (target {}, pipeline {}, latency {}): write them with the same --target, --pipeline and design options",
                dp.config.target.name(),
                dp.config.pipeline.describe(),
                dp.latency()
            ),
        )));
    }
    Ok(header.count as u64)
}

/// Co-simulates a vectors file (as written by [`vectors::write_file`] for this datapath).
/// `echo` prints the testbench's output as it arrives.
pub fn cosim_file(
    dp: &Datapath,
    rtl_options: &RtlOptions,
    path: &Path,
    options: &CosimOptions,
    echo: bool,
) -> Result<CosimReport, CosimError> {
    cosim_file_with_outputs(dp, rtl_options, path, options, echo, None)
}

fn cosim_file_with_outputs(
    dp: &Datapath,
    rtl_options: &RtlOptions,
    path: &Path,
    options: &CosimOptions,
    echo: bool,
    outputs: Option<&Path>,
) -> Result<CosimReport, CosimError> {
    require(options.simulator)?;
    if !(0.0..1.0).contains(&options.bubbles) {
        return Err(
            InputError::new("--bubbles", options.bubbles, "a probability in [0, 1)").into(),
        );
    }
    if !(0.0..1.0).contains(&options.stalls) {
        return Err(InputError::new("--stalls", options.stalls, "a probability in [0, 1)").into());
    }
    let count = checked_count(&rtl_options.datapath(dp), path, options.check_expected)?;
    let abs = std::fs::canonicalize(path)?;
    match options.simulator {
        Simulator::Verilator => {
            let build = build_verilator(dp, rtl_options, options)?;
            let mut cmd = Command::new(&build.binary);
            cmd.arg(&abs)
                .args(["--seed", &options.seed.to_string()])
                .args(["--bubbles", &options.bubbles.to_string()])
                .args(["--stalls", &options.stalls.to_string()])
                .args(["--jobs", &options.jobs.to_string()]);
            if options.keep_going {
                cmd.arg("--keep-going");
            }
            if let Some(t) = &options.trace {
                cmd.arg("--trace").arg(t);
                if options.trace_all {
                    cmd.arg("--trace-all");
                }
            }
            if let Some(o) = outputs {
                cmd.arg("--outputs").arg(o);
            }
            let (lines, _, code) = run_streaming(cmd, echo, "loaded", "stats")?;
            let seconds = stat(&lines, "seconds").unwrap_or(0.0);
            report_from(
                Simulator::Verilator,
                lines,
                code,
                seconds,
                count,
                build.seconds,
                build.cached,
                build.dir,
            )
        }
        Simulator::Ghdl => cosim_ghdl(dp, rtl_options, &abs, count, options, echo, outputs),
        Simulator::Icarus => {
            rtl_options.validate(dp)?;
            let design = rtl::generate(dp, rtl_options);
            let dir =
                fsutil::TempDir::new_in(&options.build_dir, &format!(".icarus-{}-", dp.hash))?;
            write_files(dir.path(), &design.files)?;
            let tb = icarus_tb(dp, rtl_options, &abs, count as usize, options, outputs);
            std::fs::write(dir.path().join("cosim_tb.v"), tb)?;
            let start = Instant::now();
            let mut sim = Icarus::new("-g2005", "sim.vvp");
            sim.top = Some("cosim_tb".into());
            sim.files.push("cosim_tb.v".into());
            sim.files
                .extend(design.files.iter().map(|(n, _)| n.clone()));
            let out = sim.compile(dir.path())?;
            let build_seconds = start.elapsed().as_secs_f64();
            if !out.status.success() {
                return Err(CosimError::Build(simulator::log_of(&out)));
            }
            let cmd = sim.run(dir.path(), options.trace.as_deref().map(Waveform::of));
            let (lines, elapsed, code) = run_streaming(cmd, echo, "loaded", "stats")?;
            let code = if code == 0 {
                match lines.iter().rev().find_map(|l| parse_summary(l)) {
                    Some((_, f)) if f > 0 => 1,
                    _ => 0,
                }
            } else {
                code
            };
            report_from(
                Simulator::Icarus,
                lines,
                code,
                elapsed.unwrap_or(0.0),
                count,
                build_seconds,
                false,
                dir.path().to_path_buf(),
            )
        }
    }
}

fn icarus_tb(
    dp: &Datapath,
    rtl_options: &RtlOptions,
    vectors_path: &Path,
    count: usize,
    options: &CosimOptions,
    outputs: Option<&Path>,
) -> String {
    let dp = &rtl_options.datapath(dp);
    let cols: Vec<Column> = vectors::columns(dp);
    let columns: Vec<IcarusColumn> = cols
        .iter()
        .map(|c| IcarusColumn {
            name: c.name.clone(),
            width: c.format.width(),
        })
        .collect();
    let stages: Vec<IcarusStage> = (0..dp.latency() as usize)
        .map(|i| IcarusStage {
            index: i + 1,
            name: format!("p{}", i + 1),
            regs: cols
                .iter()
                .filter(|c| c.stage == Some(i))
                .map(|c| (register_of(c), c.format.notation(), c.name.clone()))
                .collect(),
        })
        .collect();
    let drives: Vec<(String, u32, String)> = rtl::input_ports(rtl_options)
        .iter()
        .map(|(port, col)| {
            let c = cols.iter().find(|c| c.name == *col).expect("input column");
            (port.to_string(), c.format.width(), col.to_string())
        })
        .collect();
    let describe = rtl_options.describe();
    let thr = |p: f64| (p * 4294967295.0) as u32;
    IcarusTemplate {
        hash: &dp.hash,
        options: &describe,
        top: &rtl_options.top,
        count,
        latency: dp.latency(),
        bubble_thr: thr(options.bubbles),
        stall_thr: thr(options.stalls),
        seed: (options.seed as u32).max(1),
        drives: &drives,
        out_width: dp.out.width(),
        out_name: cols.last().expect("columns").name.clone(),
        columns: &columns,
        stages: &stages,
        vectors: vectors_path.display().to_string(),
        scan_format: vec!["%h"; cols.len()].join(" "),
        outputs: outputs.map(|p| p.display().to_string()).unwrap_or_default(),
        keep_going: options.keep_going,
        trace: options
            .trace
            .as_ref()
            .map(|p| {
                std::path::absolute(p)
                    .unwrap_or_else(|_| p.clone())
                    .display()
                    .to_string()
            })
            .unwrap_or_default(),
    }
    .render()
    .expect("icarus testbench renders")
        + "\n"
}

/// Checks that a waveform asked for was written: the simulators report success when they
/// could not open it (issue 23: "written to …", exit 0, no file). Verilator without
/// `trace_all` writes one only on a mismatch.
pub fn check_trace_written(options: &CosimOptions, report: &CosimReport) -> std::io::Result<()> {
    match &options.trace {
        Some(t) if (options.trace_all || !report.ok()) && !t.is_file() => {
            Err(std::io::Error::other(format!(
                "cannot write {}: the simulator wrote no waveform there",
                t.display()
            )))
        }
        _ => Ok(()),
    }
}

/// Writes the model's vectors for `inputs` into the build directory and co-simulates them.
pub fn cosim_inputs(
    dp: &Datapath,
    rtl_options: &RtlOptions,
    inputs: &[Input],
    options: &CosimOptions,
    echo: bool,
) -> Result<CosimReport, CosimError> {
    require(options.simulator)?;
    rtl_options.validate(dp)?;
    let mut inputs = inputs.to_vec();
    vectors::apply_options(dp, rtl_options, &mut inputs);
    let tmp = fsutil::TempDir::new_in(&options.build_dir, ".vectors-")?;
    let path = tmp.path().join("vectors.txt");
    vectors::write_file(&rtl_options.datapath(dp), &inputs, &path)?;
    // The model has just written them.
    let options = CosimOptions {
        check_expected: false,
        ..options.clone()
    };
    cosim_file(dp, rtl_options, &path, &options, echo)
}

/// The RTL's `out` for each input, in order, as simulated (the model's vectors are the
/// reference, but mismatches do not stop the run: the caller compares). Inputs' `coef`/`n`
/// are replaced by the design's constants where it has them.
pub fn simulate_outputs(
    dp: &Datapath,
    options: &RtlOptions,
    inputs: &[Input],
    sim: Simulator,
) -> Result<Vec<u128>, CosimError> {
    require(sim)?;
    options.validate(dp)?;
    if inputs.is_empty() {
        return Ok(Vec::new());
    }
    let cosim = CosimOptions {
        simulator: sim,
        keep_going: true,
        check_expected: false,
        ..CosimOptions::default()
    };
    let mut inputs = inputs.to_vec();
    vectors::apply_options(dp, options, &mut inputs);
    let tmp = fsutil::TempDir::new_in(&cosim.build_dir, ".outputs-")?;
    let path = tmp.path().join("vectors.txt");
    vectors::write_file(&options.datapath(dp), &inputs, &path)?;
    let out_path = tmp.path().join("outputs.txt");
    let report = cosim_file_with_outputs(dp, options, &path, &cosim, false, Some(&out_path))?;
    let text = std::fs::read_to_string(&out_path)?;
    let outs: Vec<u128> = text
        .lines()
        .map(|l| u128::from_str_radix(l.trim(), 16))
        .collect::<Result<_, _>>()
        .map_err(|e| CosimError::Run(format!("bad outputs file: {e}")))?;
    if outs.len() != inputs.len() {
        return Err(CosimError::Run(format!(
            "{} outputs for {} inputs ({})",
            outs.len(),
            inputs.len(),
            report.summary()
        )));
    }
    Ok(outs)
}

/// The design a co-simulation uses, for callers that also want its files.
pub fn design(dp: &Datapath, options: &RtlOptions) -> RtlDesign {
    rtl::generate(dp, options)
}
