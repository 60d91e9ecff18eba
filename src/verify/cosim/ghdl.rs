//! The GHDL half of the co-simulation: the VHDL-2008 testbench of the probed design (every
//! stage register read through probe ports, as the Icarus testbench reads them by name) and
//! its analysis, elaboration and run.

use super::{
    CosimError, CosimOptions, CosimReport, Simulator, register_of, report_from, run_streaming,
    write_files,
};
use crate::datapath::Datapath;
use crate::eda::interrupt::InGroup;
use crate::eda::simulator::{is_fst, log_of};
use crate::error::InputError;
use crate::fsutil;
use crate::rtl::{self, RtlOptions};
use crate::verify::vectors::{self, Column};
use askama::Template;
use std::path::Path;
use std::process::Command;
use std::time::Instant;

struct GhdlStage {
    index: usize,
    name: String,
    valid_probe: String,
    /// (probe port, register, column index, width, format)
    regs: Vec<(String, String, usize, u32, String)>,
}

#[derive(Template)]
#[template(path = "ghdl_tb.vhd", escape = "none")]
struct GhdlTemplate<'a> {
    hash: &'a str,
    options: &'a str,
    top: &'a str,
    count: usize,
    latency: u32,
    columns: &'a [Column],
    max_width: u32,
    bubble_thr: u32,
    stall_thr: u32,
    seed: u32,
    keep_going: bool,
    /// (port, width, column index)
    drives: &'a [(String, u32, usize)],
    out_width: u32,
    /// (probe port, VHDL type)
    probes: &'a [(String, String)],
    stages: &'a [GhdlStage],
    vectors: String,
    outputs: String,
}

/// The GHDL testbench (VHDL-2008) of the probed design: as [`icarus_tb`], on the probe ports.
fn ghdl_tb(
    dp: &Datapath,
    rtl_options: &RtlOptions,
    vectors_path: &Path,
    count: usize,
    options: &CosimOptions,
    outputs: Option<&Path>,
) -> String {
    use crate::rtl::vhdl::{probe_port, ty};
    let dp = &rtl_options.datapath(dp);
    let cols: Vec<Column> = vectors::columns(dp);
    let col = |name: &str| cols.iter().position(|c| c.name == name).expect("column");
    let stages: Vec<GhdlStage> = (0..dp.latency() as usize)
        .map(|i| GhdlStage {
            index: i + 1,
            name: format!("p{}", i + 1),
            valid_probe: probe_port(&format!("p{}_valid", i + 1)),
            regs: cols
                .iter()
                .enumerate()
                .filter(|(_, c)| c.stage == Some(i))
                .map(|(k, c)| {
                    (
                        probe_port(&register_of(c)),
                        register_of(c),
                        k,
                        c.format.width(),
                        c.format.notation(),
                    )
                })
                .collect(),
        })
        .collect();
    let mut probes = Vec::new();
    for st in &stages {
        probes.push((st.valid_probe.clone(), "std_logic".to_string()));
        probes.extend(st.regs.iter().map(|r| (r.0.clone(), ty(r.3))));
    }
    let drives: Vec<(String, u32, usize)> = rtl::input_ports(rtl_options)
        .iter()
        .map(|(port, column)| {
            let k = col(column);
            (port.to_string(), cols[k].format.width(), k)
        })
        .collect();
    let describe = rtl_options.describe();
    let thr = |p: f64| (p * 4294967295.0) as u32;
    GhdlTemplate {
        hash: &dp.hash,
        options: &describe,
        top: &rtl_options.top,
        count,
        latency: dp.latency(),
        columns: &cols,
        max_width: cols
            .iter()
            .map(|c| c.format.width())
            .max()
            .unwrap_or(1)
            .max(4),
        bubble_thr: thr(options.bubbles),
        stall_thr: thr(options.stalls),
        seed: (options.seed as u32).max(1),
        keep_going: options.keep_going,
        drives: &drives,
        out_width: dp.out.width(),
        probes: &probes,
        stages: &stages,
        vectors: vectors_path.display().to_string(),
        outputs: outputs.map(|p| p.display().to_string()).unwrap_or_default(),
    }
    .render()
    .expect("ghdl testbench renders")
        + "\n"
}

/// Analyses the probed VHDL design and the testbench with GHDL in a fresh directory under
/// `build_dir`, then runs it; returns the report.
pub(super) fn cosim_ghdl(
    dp: &Datapath,
    rtl_options: &RtlOptions,
    vectors_path: &Path,
    count: u64,
    options: &CosimOptions,
    echo: bool,
    outputs: Option<&Path>,
) -> Result<CosimReport, CosimError> {
    rtl_options.validate(dp)?;
    if rtl_options.interface != rtl::Interface::Pipeline {
        return Err(InputError::new(
            "--interface",
            "axis",
            "pipeline with --sim ghdl (the AXI4-Stream wrapper is Verilog only)",
        )
        .into());
    }
    let design = rtl::vhdl::generate_probed(dp, rtl_options, true);
    let dir = fsutil::TempDir::new_in(&options.build_dir, &format!(".ghdl-{}-", dp.hash))?;
    write_files(dir.path(), &design.files)?;
    let tb = ghdl_tb(
        dp,
        rtl_options,
        vectors_path,
        count as usize,
        options,
        outputs,
    );
    std::fs::write(dir.path().join("cosim_tb.vhd"), tb)?;
    let start = Instant::now();
    let out = Command::new("ghdl")
        // -O2 matters to the LLVM and GCC backends (GHDL_BACKEND=llvm), mcode ignores it.
        .args(["-a", "--std=08", "-O2"])
        .args(design.files.iter().map(|(n, _)| n.as_str()))
        .arg("cosim_tb.vhd")
        .current_dir(dir.path())
        .output_in_group()?;
    if !out.status.success() {
        return Err(CosimError::Build(log_of(&out)));
    }
    let out = Command::new("ghdl")
        .args(["-e", "--std=08", "cosim_tb"])
        .current_dir(dir.path())
        .output_in_group()?;
    if !out.status.success() {
        return Err(CosimError::Build(log_of(&out)));
    }
    let build_seconds = start.elapsed().as_secs_f64();
    let mut cmd = Command::new("ghdl");
    // Registers hold 'U' until their first load: numeric_std's metavalue warnings are noise.
    cmd.args(["-r", "--std=08", "cosim_tb", "--ieee-asserts=disable"])
        .current_dir(dir.path());
    if let Some(t) = &options.trace {
        let path = std::path::absolute(t)?;
        let flag = if is_fst(t) { "--fst" } else { "--vcd" };
        cmd.arg(format!("{flag}={}", path.display()));
    }
    let (mut lines, elapsed, code) = run_streaming(cmd, echo, "loaded", "stats")?;
    // GHDL's own note after std.env.stop, not the testbench's: the summary stays last.
    lines.retain(|l| !l.starts_with("simulation stopped @"));
    report_from(
        Simulator::Ghdl,
        lines,
        code,
        elapsed.unwrap_or(0.0),
        count,
        build_seconds,
        false,
        dir.path().to_path_buf(),
    )
}
