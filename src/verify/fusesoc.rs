//! The FuseSoC core file `gen` writes beside the kit (`<top>.core`, CAPI2), so a package-managed
//! flow runs the kit's testbench with no schlick-rtl: `fusesoc --cores-root DIR run --target sim
//! <vlnv>`. Its VLNV is `schlick-rtl:generated:<top>:<version>` ([`vlnv`]). Every file list
//! comes from the design's and the kit's file names, and each file's type and the tools of the
//! `sim` and `lint` targets from the files' language, so a VHDL design drops in: its files
//! select GHDL ([`ghdl_sim_tool`], the hook a VHDL design uses; until a VHDL emitter writes
//! `.vhd` files, only this module's unit test renders that branch).

use askama::Template;

use crate::eda::simulator::{Icarus, Verilator};

/// The vendor and library of every generated core's VLNV.
pub const VENDOR_LIBRARY: &str = "schlick-rtl:generated";

#[derive(Template)]
#[template(path = "kit.core", escape = "none")]
struct CoreTemplate<'a> {
    top: &'a str,
    tb: &'a str,
    hash: &'a str,
    options: &'a str,
    vlnv: &'a str,
    rtl: &'a [(String, &'static str)],
    vectors: &'a [String],
    tb_files: &'a [(String, &'static str)],
    default_sim: &'a str,
    sim_tools: &'a [(&'static str, Vec<String>)],
    lint_tool: &'a (&'static str, Vec<String>),
    lint_what: &'a str,
}

/// The core's VLNV: vendor `schlick-rtl`, library `generated`, name the top module, version the
/// generating schlick-rtl's (two configurations in one cores root take two tops, as they do in
/// one design).
pub fn vlnv(top: &str) -> String {
    format!("{VENDOR_LIBRARY}:{top}:{}", env!("CARGO_PKG_VERSION"))
}

/// The core file's name for a top module.
pub fn file_name(top: &str) -> String {
    format!("{top}.core")
}

/// The FuseSoC file type of an HDL file, from its extension (None: not an HDL source).
pub fn file_type(name: &str) -> Option<&'static str> {
    let ext = name.rsplit_once('.').map(|(_, e)| e.to_ascii_lowercase())?;
    match ext.as_str() {
        "v" => Some("verilogSource"),
        "sv" => Some("systemVerilogSource"),
        "vhd" | "vhdl" => Some("vhdlSource-2008"),
        _ => None,
    }
}

fn is_vhdl(kind: &str) -> bool {
    kind.starts_with("vhdlSource")
}

/// The `sim` target's tool for a VHDL design and testbench: GHDL in VHDL-2008 mode.
pub fn ghdl_sim_tool() -> (&'static str, Vec<String>) {
    // Registers hold 'U' until their first load: numeric_std's metavalue warnings are noise.
    (
        "ghdl",
        vec![
            "analyze_options: [--std=08]".into(),
            "run_options: [--ieee-asserts=disable]".into(),
        ],
    )
}

/// The `sim` target's tools for a Verilog design and testbench: Icarus (the default) and a
/// `verilator --binary` executable (the testbench's delays need `--timing`).
fn verilog_sim_tools() -> Vec<(&'static str, Vec<String>)> {
    // The kit runner's builds, less what FuseSoC adds itself (mode, top, files).
    let verilator = Verilator::testbench("", "").options().join(", ");
    let icarus = Icarus::testbench("", "").generation;
    vec![
        ("icarus", vec![format!("iverilog_options: [{icarus}]")]),
        (
            "verilator",
            vec![
                "mode: binary".into(),
                format!("verilator_options: [{verilator}]"),
            ],
        ),
    ]
}

/// The core file of a design: `sources` the design's files (as the manifest lists them),
/// `vectors` the testbench's data files, `testbench` its files, top and testbench modules
/// `top`/`tb`. Returns (file name, text).
pub fn core(
    top: &str,
    tb: &str,
    hash: &str,
    options: &str,
    sources: &[String],
    vectors: &[String],
    testbench: &[String],
) -> (String, String) {
    let typed = |files: &[String]| -> Vec<(String, &'static str)> {
        files
            .iter()
            .filter_map(|f| Some((f.clone(), file_type(f)?)))
            .collect()
    };
    let rtl = typed(sources);
    let tb_files = typed(testbench);
    let vhdl = rtl.iter().chain(&tb_files).any(|f| is_vhdl(f.1));
    let sim_tools = if vhdl {
        vec![ghdl_sim_tool()]
    } else {
        verilog_sim_tools()
    };
    let (lint_tool, lint_what) = if vhdl {
        (
            ("ghdl", vec!["analyze_options: [--std=08]".into()]),
            "ghdl -a --std=08 of the design",
        )
    } else {
        (
            (
                "verilator",
                vec![
                    "mode: lint-only".into(),
                    "verilator_options: [-Wall]".into(),
                ],
            ),
            "verilator --lint-only -Wall of the design",
        )
    };
    let vlnv = vlnv(top);
    let text = CoreTemplate {
        top,
        tb,
        hash,
        options,
        vlnv: &vlnv,
        rtl: &rtl,
        vectors,
        tb_files: &tb_files,
        default_sim: sim_tools[0].0,
        sim_tools: &sim_tools,
        lint_tool: &lint_tool,
        lint_what,
    }
    .render()
    .expect("core file renders")
        + "\n";
    (file_name(top), text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_types_and_tools_follow_the_language() {
        let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let memh = names(&["vectors_c.memh"]);
        let (name, text) = core(
            "lobe",
            "tb_lobe",
            "abc",
            "x",
            &names(&["lobe_lzc.v", "lobe.v"]),
            &memh,
            &names(&["tb_lobe.v"]),
        );
        assert_eq!(name, "lobe.core");
        assert!(text.starts_with("CAPI=2:\n"));
        assert!(text.contains("- lobe_lzc.v: {file_type: verilogSource}"));
        assert!(text.contains("- vectors_c.memh: {file_type: user, copyto: vectors_c.memh}"));
        assert!(text.contains("default_tool: icarus") && !text.contains("ghdl"));
        let (_, text) = core(
            "lobe",
            "tb_lobe",
            "abc",
            "x",
            &names(&["lobe.vhd"]),
            &memh,
            &names(&["tb_lobe.vhd"]),
        );
        assert!(text.contains("- lobe.vhd: {file_type: vhdlSource-2008}"));
        assert!(text.contains("default_tool: ghdl") && !text.contains("icarus"));
    }
}
