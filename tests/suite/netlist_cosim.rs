//! `cosim --netlist`: the unit as Yosys maps it for a target, simulated with the models Yosys
//! ships for the family's cells. It passes where every cell has a model (iCE40 with its
//! SB_MAC16 and SB_RAM40_4K blocks, a Nexus unit with its MULT18X18 blocks, the gate-level
//! proxy), fails on a corrupted netlist, and is refused in one line where a cell is a black box.

use crate::common::{bin, skip_without};
use schlick_rtl::datapath::{Config, Datapath};
use schlick_rtl::eda::run::Design;
use schlick_rtl::eda::synth::Flow;
use schlick_rtl::eda::target::Target;
use schlick_rtl::math::reference::Form;
use schlick_rtl::verify::netlist::{self, NETLIST_FILE};
use std::time::Duration;

/// Runs `cosim ARGS --json` and returns its exit code and report.
fn cosim_json(args: &[&str], build: &std::path::Path) -> (i32, serde_json::Value) {
    let out = bin()
        .arg("cosim")
        .args(args)
        .args(["--json", "--build-dir", build.to_str().unwrap()])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let report = serde_json::from_str(&stdout).unwrap_or_else(|e| {
        panic!(
            "{args:?}: {e}\n{stdout}\n{}",
            String::from_utf8_lossy(&out.stderr)
        )
    });
    (out.status.code().unwrap(), report)
}

/// How many cells of `cell` the report's netlist holds.
fn cells(report: &serde_json::Value, cell: &str) -> u64 {
    report["netlist"]["cells"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["cell"] == cell)
        .map(|c| c["count"].as_u64().unwrap())
        .sum()
}

#[test]
fn an_up5k_netlist_with_its_dsp_blocks_and_block_ram_passes_exhaustively() {
    if skip_without(&["yosys", "verilator"], "the UP5K netlist co-simulation") {
        return;
    }
    let build = tempfile::tempdir().unwrap();
    let (code, report) = cosim_json(
        &[
            "--bits",
            "8",
            "--target",
            "up5k",
            "--netlist",
            "--exhaustive",
        ],
        build.path(),
    );
    assert_eq!(code, 0, "{report}");
    assert_eq!(report["format_version"], 2);
    assert_eq!(report["failed"], 0);
    assert!(report["passed"].as_u64().unwrap() > 200_000, "{report}");
    assert_eq!(report["netlist"]["target"], "up5k");
    assert_eq!(report["netlist"]["models"][0], "ice40/cells_sim.v");
    assert!(cells(&report, "SB_MAC16") > 0, "{report}");
    assert!(cells(&report, "SB_RAM40_4K") > 0, "{report}");
    assert!(cells(&report, "SB_LUT4") > 0, "{report}");
}

#[test]
fn a_nexus_netlist_with_its_mult18x18_blocks_passes_and_the_gate_netlist_too() {
    if skip_without(
        &["yosys", "verilator"],
        "the Nexus and gate netlist co-simulation",
    ) {
        return;
    }
    let build = tempfile::tempdir().unwrap();
    // The digit recurrence keeps no table, so no block RAM (a black box in Yosys' Nexus
    // library) enters the netlist; its products are MULT18X18 blocks.
    let (code, report) = cosim_json(
        &[
            "--bits",
            "6",
            "--target",
            "nexus40",
            "--reciprocal",
            "digit",
            "--netlist",
            "--exhaustive",
        ],
        build.path(),
    );
    assert_eq!(code, 0, "{report}");
    assert_eq!(report["failed"], 0);
    assert!(cells(&report, "MULT18X18") > 0, "{report}");
    let (code, report) = cosim_json(
        &[
            "--bits",
            "6",
            "--target",
            "gates",
            "--netlist",
            "--exhaustive",
        ],
        build.path(),
    );
    assert_eq!(code, 0, "{report}");
    assert_eq!(report["failed"], 0);
    assert!(cells(&report, "$_XOR_") > 0, "{report}");
    assert_eq!(report["netlist"]["models"].as_array().unwrap().len(), 0);
}

#[test]
fn a_corrupted_netlist_is_caught() {
    if skip_without(&["yosys", "verilator"], "the corrupted-netlist check") {
        return;
    }
    let config = Config::new(6, Form::Integral).unwrap();
    let dp = Datapath::new(&config).unwrap();
    let design: Design = schlick_rtl::rtl::generate(&dp, &Default::default()).into();
    let dir = tempfile::tempdir().unwrap();
    let made = netlist::synthesize(
        &design,
        dir.path(),
        Flow::new(Target::Hx8k),
        Duration::from_secs(600),
    )
    .unwrap_or_else(|e| panic!("{e:?}"));
    // The netlist and its models alone, as `cosim --rtl` takes them.
    let sim = dir.path().join("sim");
    std::fs::create_dir(&sim).unwrap();
    for source in &made.sources {
        std::fs::copy(source, sim.join(source.file_name().unwrap())).unwrap();
    }
    let build = tempfile::tempdir().unwrap();
    // Icarus, which builds in a second (a gate-level netlist simulates slowly on it, so two
    // exponents only), with the models' Verilog-2005 defines.
    let args = [
        "--bits",
        "6",
        "--exhaustive",
        "--n",
        "1,1023",
        "--sim",
        "icarus",
        "--rtl",
        sim.to_str().unwrap(),
    ];
    let (code, report) = cosim_json(&args, build.path());
    assert_eq!(code, 0, "the netlist as Yosys wrote it passes: {report}");
    // Invert the first LUT's truth table: its function becomes its complement.
    let path = sim.join(NETLIST_FILE);
    let text = std::fs::read_to_string(&path).unwrap();
    let at = text.find(".LUT_INIT(16'").expect("a LUT in the netlist") + ".LUT_INIT(16'".len();
    let (radix, rest) = text[at..].split_at(1);
    let digits: String = rest.chars().take_while(|c| c.is_ascii_hexdigit()).collect();
    let value = u16::from_str_radix(&digits, if radix == "b" { 2 } else { 16 }).unwrap();
    let corrupted = format!("{}h{:04x}{}", &text[..at], !value, &rest[digits.len()..]);
    std::fs::write(&path, corrupted).unwrap();
    let (code, report) = cosim_json(&args, build.path());
    assert_eq!(code, 1, "{report}");
    assert!(report["failed"].as_u64().unwrap() > 0, "{report}");
}

#[test]
fn black_boxes_and_a_stray_yosys_choice_are_refused_in_one_line() {
    if skip_without(&["yosys"], "the black-box refusal") {
        return;
    }
    let build = tempfile::tempdir().unwrap();
    let run = |args: &[&str]| {
        bin()
            .arg("cosim")
            .args(args)
            .args(["--build-dir", build.path().to_str().unwrap()])
            .output()
            .unwrap()
    };
    let out = run(&["--bits", "6", "--target", "ecp5", "--netlist"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("--netlist") && err.contains("MULT18X18D (a black box in ecp5/cells_bb.v)"),
        "{err}"
    );
    assert!(out.stdout.is_empty());
    let out = run(&["--bits", "6", "--yosys", "current"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("--yosys") && err.contains("--netlist"),
        "{err}"
    );
    // Nothing is left behind in the build folder but the cached builds' own folders.
    let left: Vec<_> = std::fs::read_dir(build.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| n.starts_with(".netlist-"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}
