//! The VHDL half of the verification kit (`gen --hdl vhdl`, `cosim --sim ghdl --rtl DIR`): the
//! same `$readmemh` vectors files as the Verilog kit, read with textio by a self-checking
//! VHDL-2008 testbench `tb_<top>.vhd` that compares every result in order with the model's
//! output (any latency) and ends with `N passed, M failed` and, on any mismatch or missing
//! result, `std.env.stop(1)`; the same cocotb test on GHDL; and a `Makefile` running both.

use crate::datapath::Datapath;
use crate::eda::interrupt::InGroup;
use crate::rtl::{self, RtlOptions};
use crate::verify::contract::Input;
use crate::verify::cosim::{CosimError, CosimReport, Simulator};
use crate::verify::kit::{self, KitRun, MEMH_PREFIX};
use askama::Template;
use std::path::{Path, PathBuf};
use std::process::Command;

#[derive(Template)]
#[template(path = "kit_tb.vhd", escape = "none")]
struct TbTemplate<'a> {
    top: &'a str,
    tb: &'a str,
    hash: &'a str,
    options: &'a str,
    prefix: &'a str,
    count: usize,
    latency: u32,
    columns: &'a [(&'static str, u32)],
    drives: &'a [(&'static str, u32, &'static str)],
    out_width: u32,
    sources: &'a [String],
}

#[derive(Template)]
#[template(path = "kit_vhdl_Makefile", escape = "none")]
struct MakefileTemplate<'a> {
    top: &'a str,
    tb: &'a str,
    test: &'a str,
    hash: &'a str,
    sources: &'a [String],
}

#[derive(Template)]
#[template(path = "kit_vhdl_cocotb.mk", escape = "none")]
struct CocotbMkTemplate<'a> {
    top: &'a str,
    test: &'a str,
    sources: &'a [String],
}

/// The self-checking VHDL testbench of the design under `options`, reading
/// `prefix`<column>.memh; `sources` (the design's files) appear in its usage comment.
pub fn testbench(
    dp: &Datapath,
    options: &RtlOptions,
    count: usize,
    prefix: &str,
    sources: &[String],
) -> String {
    let columns = [
        ("c", dp.c.width()),
        ("n", dp.n.width()),
        ("coef", dp.coef.width()),
        ("out", dp.out.width()),
    ];
    let width = |column: &str| columns.iter().find(|c| c.0 == column).map_or(0, |c| c.1);
    let drives: Vec<(&'static str, u32, &'static str)> = rtl::input_ports(options)
        .into_iter()
        .map(|(port, column)| (port, width(column), column))
        .collect();
    let describe = options.describe();
    TbTemplate {
        top: &options.top,
        tb: &kit::tb_name(&options.top),
        hash: &dp.hash,
        options: &describe,
        prefix,
        count: count.max(1),
        latency: dp.latency(),
        columns: &columns,
        drives: &drives,
        out_width: dp.out.width(),
        sources,
    }
    .render()
    .expect("VHDL kit testbench renders")
        + "\n"
}

/// Every kit file `gen --hdl vhdl` writes beside the design's `sources` for `count` vectors
/// but the `$readmemh` vectors themselves ([`kit::write_memh`], streamed): the VHDL
/// testbench, the cocotb test and the Makefiles. (name, text).
pub fn files(
    dp: &Datapath,
    options: &RtlOptions,
    count: usize,
    sources: &[String],
) -> Vec<(String, String)> {
    let tb = kit::tb_name(&options.top);
    let mut out = Vec::new();
    out.push((
        format!("{tb}.vhd"),
        testbench(dp, options, count, MEMH_PREFIX, sources),
    ));
    let test = format!("test_{}", options.top);
    out.push((format!("{test}.py"), kit::COCOTB_TEST.to_string()));
    let makefile = MakefileTemplate {
        top: &options.top,
        tb: &tb,
        test: &test,
        hash: &dp.hash,
        sources,
    }
    .render()
    .expect("VHDL kit makefile renders")
        + "\n";
    out.push(("Makefile".into(), makefile));
    let mk = CocotbMkTemplate {
        top: &options.top,
        test: &test,
        sources,
    }
    .render()
    .expect("cocotb makefile renders")
        + "\n";
    out.push(("cocotb.mk".into(), mk));
    out
}

/// The VHDL files of a user's design directory: every `*.vhd` and `*.vhdl` but the kit's own
/// testbenches (`tb_*`), sorted (the run lets GHDL find the analysis order).
pub fn design_sources(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    kit::sources_ending(dir, &[".vhd", ".vhdl"])
}

fn ghdl(dir: &Path, args: &[&str]) -> Result<std::process::Output, CosimError> {
    Ok(Command::new("ghdl")
        .args(args)
        .current_dir(dir)
        .output_in_group()?)
}

fn failed(what: &str, out: &std::process::Output) -> CosimError {
    CosimError::Build(format!("{what}:\n{}", crate::eda::simulator::log_of(out)))
}

/// Runs the kit's VHDL testbench under GHDL on the design `sources` (top entity `options.top`,
/// pipeline interface) with `inputs` (already through `apply_options`).
pub fn run(
    dp: &Datapath,
    options: &RtlOptions,
    inputs: &[Input],
    sources: &[PathBuf],
    how: &KitRun,
) -> Result<CosimReport, CosimError> {
    crate::verify::cosim::require(Simulator::Ghdl)?;
    let start = std::time::Instant::now();
    let dir = crate::fsutil::TempDir::new_in(&how.build_dir, &format!(".kit-vhdl-{}-", dp.hash))?;
    for (name, text) in kit::memh_files(dp, inputs) {
        std::fs::write(dir.path().join(name), text)?;
    }
    let tb = kit::tb_name(&options.top);
    let names: Vec<String> = sources
        .iter()
        .map(|p| std::fs::canonicalize(p).map(|p| p.display().to_string()))
        .collect::<Result<_, _>>()?;
    let text = testbench(dp, options, inputs.len(), MEMH_PREFIX, &names);
    std::fs::write(dir.path().join(format!("{tb}.vhd")), text)?;
    // `ghdl -i` then `-m`: GHDL finds the analysis order itself, whatever the file names.
    let mut import = vec!["-i", "--std=08"];
    import.extend(names.iter().map(String::as_str));
    let tb_file = format!("{tb}.vhd");
    import.push(&tb_file);
    let out = ghdl(dir.path(), &import)?;
    if !out.status.success() {
        return Err(failed("ghdl -i failed", &out));
    }
    let out = ghdl(dir.path(), &["-m", "--std=08", "-O2", &tb])?;
    if !out.status.success() {
        return Err(failed("ghdl -m failed", &out));
    }
    let build_seconds = start.elapsed().as_secs_f64();
    let generics = [
        format!("-gSEED={}", (how.seed as u32).clamp(1, i32::MAX as u32)),
        format!("-gBUBBLES={}", how.gaps.min(99)),
        format!("-gSTALLS={}", how.stalls.min(99)),
    ];
    let mut args = vec!["-r", "--std=08", &tb, "--ieee-asserts=disable"];
    args.extend(generics.iter().map(String::as_str));
    let trace;
    if let Some(t) = &how.trace {
        let flag = if crate::verify::cosim::is_fst(t) {
            "--fst"
        } else {
            "--vcd"
        };
        trace = format!("{flag}={}", std::path::absolute(t)?.display());
        args.push(&trace);
    }
    let run_out = ghdl(dir.path(), &args)?;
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
    // The testbench's verdict is its exit status as well as its summary: they must agree.
    if run_out.status.success() != (summary.1 == 0) {
        return Err(CosimError::Run(format!(
            "exit status {:?} disagrees with `{} passed, {} failed`",
            run_out.status.code(),
            summary.0,
            summary.1
        )));
    }
    let sim_seconds = start.elapsed().as_secs_f64() - build_seconds;
    Ok(CosimReport {
        simulator: Simulator::Ghdl,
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
