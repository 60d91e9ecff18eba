//! The VHDL-2008 design under GHDL (issue 22): the co-simulation passes exhaustive, random
//! (both forms), float and binary16 vectors and fails on a corrupted vector and on a flipped
//! bit of the VHDL; the VHDL analyses with every GHDL warning an error at W = 7, 16 and 32;
//! its bytes are deterministic; and the Verilog is byte for byte what it was before the VHDL
//! emitter shared its graph walk. Skipped (with a message) where GHDL is missing; `make test`
//! installs it.

use crate::common;

use common::{bin, dp, skip_without};
use schlick_rtl::datapath::output::{OutputFormat, Reciprocal};
use schlick_rtl::datapath::{Config, Datapath};
use schlick_rtl::math::reference::Form;
use schlick_rtl::rtl::{self, Hdl, RtlOptions};
use schlick_rtl::verify::contract::{self, Input};
use schlick_rtl::verify::cosim::{self, CosimOptions, Simulator};
use schlick_rtl::verify::vectors::{self, Selection};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

fn ghdl() -> CosimOptions {
    CosimOptions {
        simulator: Simulator::Ghdl,
        build_dir: PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("build/cosim"),
        ..CosimOptions::default()
    }
}

fn unit(bits: u32, reciprocal: Reciprocal, output: OutputFormat) -> Datapath {
    let config = Config::new(bits, Form::Integral)
        .unwrap()
        .with_unit(reciprocal, output);
    Datapath::new(&config).unwrap()
}

fn passes(d: &Datapath, inputs: &[Input], what: &str) {
    let report = cosim::cosim_inputs(d, &RtlOptions::default(), inputs, &ghdl(), false).unwrap();
    assert!(report.ok(), "{what}: {}", report.lines.join("\n"));
    assert_eq!(report.passed, inputs.len() as u64, "{what}");
    assert_eq!(report.lines.last().unwrap(), &report.summary());
}

#[test]
fn ghdl_passes_an_exhaustive_slice_at_w7() {
    if skip_without(&["ghdl"], "the GHDL co-simulation") {
        return;
    }
    let d = dp(7, Form::Printed);
    let inputs = vectors::inputs(
        &d,
        &Selection::Exhaustive {
            ns: vec![1, 2, 1023],
        },
    )
    .unwrap();
    assert!(inputs.len() >= 3 * 128, "every c code of each n");
    passes(&d, &inputs, "W=7 exhaustive");
}

#[test]
fn ghdl_passes_random_vectors_at_w24_in_both_forms() {
    if skip_without(&["ghdl"], "the GHDL co-simulation") {
        return;
    }
    for form in [Form::Integral, Form::Printed] {
        let d = dp(24, form);
        passes(
            &d,
            &contract::random_inputs(&d, 150, 7),
            &format!("{form:?}"),
        );
    }
}

#[test]
fn ghdl_passes_float_and_binary16_outputs() {
    if skip_without(&["ghdl"], "the GHDL co-simulation") {
        return;
    }
    for (bits, reciprocal, output) in [
        (12, Reciprocal::Newton, OutputFormat::Float),
        (10, Reciprocal::Digit, OutputFormat::Binary16),
    ] {
        let d = unit(bits, reciprocal, output);
        let mut inputs = contract::hard_cases(&d);
        inputs.truncate(100);
        inputs.extend(contract::random_inputs(&d, 100, 3));
        passes(&d, &inputs, &format!("W={bits} {output:?}"));
    }
}

/// Corrupts one stage value of one vector of a file.
fn corrupt(path: &Path, vector: usize, column: usize) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut cols: Vec<String> = lines[vector + 1].split(' ').map(String::from).collect();
    let v = u128::from_str_radix(&cols[column], 16).unwrap();
    cols[column] = format!("{:x}", v ^ 1);
    lines[vector + 1] = cols.join(" ");
    std::fs::write(path, lines.join("\n") + "\n").unwrap();
}

#[test]
fn a_corrupted_vector_fails_and_names_its_stage_register() {
    if skip_without(&["ghdl"], "the GHDL co-simulation") {
        return;
    }
    let d = dp(11, Form::Integral);
    let mut inputs = contract::hard_cases(&d);
    inputs.truncate(200);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("v.txt");
    vectors::write_file(&d, &inputs, &path).unwrap();
    let cols = vectors::columns(&d);
    let regs = rtl::registers(&d.graph);
    let index = 121;
    // An early register and the output, the stage checks and the last one.
    for reg in [&regs[1].0, &regs[regs.len() - 1].0] {
        let p = dir.path().join(format!("bad-{reg}.txt"));
        std::fs::copy(&path, &p).unwrap();
        corrupt(
            &p,
            index,
            cols.iter()
                .position(|c| c.register.as_ref() == Some(reg))
                .unwrap(),
        );
        // The testbench's own comparison (the file check, on by default, would refuse it).
        let unchecked = CosimOptions {
            check_expected: false,
            ..ghdl()
        };
        let report = cosim::cosim_file(&d, &RtlOptions::default(), &p, &unchecked, false).unwrap();
        let text = report.lines.join("\n");
        assert!(!report.ok() && report.failed == 1, "{reg}: {text}");
        assert!(
            text.contains(&format!("MISMATCH at vector {index}")),
            "{text}"
        );
        assert!(text.contains(&format!("  {reg} (")), "{text}");
        assert!(report.lines.last().unwrap().ends_with("passed, 1 failed"));
    }
    let report = cosim::cosim_file(&d, &RtlOptions::default(), &path, &ghdl(), false).unwrap();
    assert!(report.ok(), "{}", report.lines.join("\n"));
}

#[test]
fn a_flipped_bit_in_the_vhdl_fails_cosim_and_the_kits_make() {
    if skip_without(&["ghdl", "make"], "the flipped-bit run") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("kit");
    let args = ["--bits", "6", "--exhaustive", "--n", "1,1023"];
    let written = bin()
        .args(["gen", "--hdl", "vhdl", "--out", out.to_str().unwrap()])
        .args(args)
        .output()
        .unwrap();
    assert!(
        written.status.success(),
        "{}",
        String::from_utf8_lossy(&written.stderr)
    );
    let cosim = |rtl: &Path| {
        bin()
            .args(["cosim", "--sim", "ghdl", "--rtl", rtl.to_str().unwrap()])
            .args(args)
            .env("SCHLICK_BUILD_DIR", dir.path().join("build"))
            .output()
            .unwrap()
    };
    let good = cosim(&out);
    assert_eq!(
        good.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&good.stdout)
    );
    let make = std::process::Command::new("make")
        .arg("-C")
        .arg(&out)
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&make.stdout).to_string();
    assert!(make.status.success(), "{log}");
    assert!(log.contains(" passed, 0 failed"), "{log}");
    let fusesoc_bin = Path::new(env!("CARGO_MANIFEST_DIR")).join("build/venv/bin/fusesoc");
    assert!(
        fusesoc_bin.is_file(),
        "scripts/install-tools.sh installs fusesoc into build/venv"
    );
    // FuseSoC runs the kit's VHDL testbench on GHDL, in a copy (it builds inside the folder).
    let fusesoc = |kit: &Path| {
        let copy = dir.path().join("fusesoc");
        std::fs::create_dir_all(&copy).unwrap();
        for entry in std::fs::read_dir(kit).unwrap() {
            let entry = entry.unwrap();
            if entry.file_type().unwrap().is_file() {
                std::fs::copy(entry.path(), copy.join(entry.file_name())).unwrap();
            }
        }
        let vlnv = format!(
            "schlick-rtl:generated:schlick_unit:{}",
            env!("CARGO_PKG_VERSION")
        );
        let out = std::process::Command::new(&fusesoc_bin)
            .args(["--cores-root", ".", "run", "--target", "sim", &vlnv])
            .current_dir(&copy)
            .output()
            .unwrap();
        std::fs::remove_dir_all(&copy).unwrap();
        out
    };
    // The same cocotb test as the Verilog kit's, on GHDL (cocotb in build/venv).
    let cocotb = |kit: &Path| {
        let venv = Path::new(env!("CARGO_MANIFEST_DIR")).join("build/venv/bin");
        let path = format!(
            "{}:{}",
            venv.display(),
            std::env::var("PATH").unwrap_or_default()
        );
        std::process::Command::new("make")
            .arg("-C")
            .arg(kit)
            .arg("cocotb")
            .env("PATH", path)
            .output()
            .unwrap()
    };
    let run = cocotb(&out);
    let log = String::from_utf8_lossy(&run.stdout).to_string();
    assert!(
        run.status.success(),
        "cocotb on GHDL: {log}{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(log.contains(" passed, 0 failed"), "{log}");
    let run = fusesoc(&out);
    let log = String::from_utf8_lossy(&run.stdout).to_string();
    assert!(
        run.status.success(),
        "fusesoc on GHDL: {log}{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(log.contains(" passed, 0 failed"), "{log}");

    // The top bit of the constant 1.0 in u = 1 - s: every result changes.
    let top = out.join("schlick_unit.vhd");
    let text = std::fs::read_to_string(&top).unwrap();
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("constant ONE : "))
        .expect("the constant ONE");
    let flipped = line.replacen("x\"1", "x\"0", 1);
    assert_ne!(line, flipped);
    std::fs::write(&top, text.replacen(line, &flipped, 1)).unwrap();
    let bad = cosim(&out);
    let stdout = String::from_utf8_lossy(&bad.stdout);
    assert_eq!(bad.status.code(), Some(1), "{stdout}");
    assert!(stdout.contains("MISMATCH at vector"), "{stdout}");
    let make = std::process::Command::new("make")
        .arg("-C")
        .arg(&out)
        .output()
        .unwrap();
    let run = fusesoc(&out);
    assert!(
        !run.status.success(),
        "GHDL's exit status must fail fusesoc: {}",
        String::from_utf8_lossy(&run.stdout)
    );
    let run = cocotb(&out);
    assert!(
        !run.status.success(),
        "a mismatch must fail the cocotb test: {}",
        String::from_utf8_lossy(&run.stdout)
    );
    let log = String::from_utf8_lossy(&make.stdout);
    assert!(
        !make.status.success(),
        "GHDL's exit status must fail make: {log}"
    );
    assert!(log.contains("MISMATCH at vector"), "{log}");
}

/// Every warning GHDL 2.0 has (it has no -Wall), each an error.
const WARNINGS: [&str; 26] = [
    "-Wbinding",
    "-Wreserved",
    "-Wlibrary",
    "-Wvital-generic",
    "-Wdelayed-checks",
    "-Wbody",
    "-Wspecs",
    "-Wunused",
    "-Wnested-comment",
    "-Wdirective",
    "-Wparenthesis",
    "-Wport",
    "-Wstatic",
    "-Wothers",
    "-Wpure",
    "-Wanalyze-assert",
    "-Wattribute",
    "-Wuseless",
    "-Wruntime-error",
    "-Wshared",
    "-Whide",
    "-Wpragma",
    "-Wuniversal",
    "-Wport-bounds",
    "-Wdefault-binding",
    "-Werror",
];

#[test]
fn the_vhdl_analyses_without_a_warning_at_w7_w16_w32() {
    if skip_without(&["ghdl"], "the VHDL analysis") {
        return;
    }
    let designs = [
        (dp(7, Form::Integral), "W=7"),
        (dp(16, Form::Printed), "W=16"),
        (dp(32, Form::Integral), "W=32"),
        (
            unit(16, Reciprocal::Digit, OutputFormat::Binary32),
            "W=16 digit binary32",
        ),
    ];
    for (d, what) in designs {
        let design = rtl::generate_in(&d, &RtlOptions::default(), Hdl::Vhdl);
        let dir = tempfile::tempdir().unwrap();
        for (name, text) in &design.files {
            std::fs::write(dir.path().join(name), text).unwrap();
        }
        let out = std::process::Command::new("ghdl")
            .args(["-a", "--std=08"])
            .args(WARNINGS)
            .args(design.files.iter().map(|(n, _)| n))
            .current_dir(dir.path())
            .output()
            .unwrap();
        let log = format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            out.status.success() && log.trim().is_empty(),
            "{what}: {log}"
        );
    }
}

#[test]
fn the_vhdl_is_deterministic_and_mirrors_the_verilog() {
    for d in [
        dp(9, Form::Printed),
        unit(12, Reciprocal::Newton, OutputFormat::Float),
    ] {
        let options = RtlOptions::default();
        let a = rtl::generate_in(&d, &options, Hdl::Vhdl);
        let b = rtl::generate_in(&d, &options, Hdl::Vhdl);
        assert_eq!(a, b);
        let v = rtl::generate(&d, &options);
        // One file per Verilog module, the same names; the same header and hashes.
        let stems = |files: &[(String, String)], ext: &str| -> Vec<String> {
            files
                .iter()
                .map(|(n, _)| n.strip_suffix(ext).unwrap().to_string())
                .collect()
        };
        assert_eq!(stems(&a.files, ".vhd"), stems(&v.files, ".v"));
        let header = |text: &str, lead: &str| -> Vec<String> {
            text.lines()
                .take_while(|l| l.starts_with(lead))
                .map(|l| l[lead.len()..].to_string())
                .collect()
        };
        let (top_v, top_h) = (&v.files.last().unwrap().1, &a.files.last().unwrap().1);
        assert_eq!(header(top_h, "-- "), header(top_v, "// "));
        // Every register of the Verilog is a signal of the VHDL.
        for (reg, ..) in rtl::registers(&d.graph) {
            assert!(top_v.contains(&format!(" {reg};")), "{reg} in the Verilog");
            assert!(
                top_h.contains(&format!("signal {reg} : ")),
                "{reg} in the VHDL"
            );
        }
        assert_eq!(a.manifest.hdl.as_deref(), Some("vhdl"));
        assert_eq!(a.manifest.design_hash, v.manifest.design_hash);
        assert!(
            v.manifest.hdl.is_none(),
            "the Verilog manifest is unchanged"
        );
    }
}

/// SHA-256 of a design's files, concatenated in order.
fn digest(files: &[(String, String)]) -> String {
    let mut h = Sha256::new();
    for (_, text) in files {
        h.update(text.as_bytes());
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

#[test]
fn the_verilog_is_byte_for_byte_the_one_before_the_vhdl() {
    // `gen` of commit f4d5875 (before the emitters shared the Expr tree): the design files of
    // its manifest, concatenated, through sha256sum. Re-pinned when `--pipeline auto` moved
    // to the modeled ceiling (the designs' stages changed, the emitter did not; until then
    // these were f4d5875's digests).
    let golden = [
        (
            dp(7, Form::Integral),
            "df4df601c34af199cdd53a009ac2cabfdfe8aa52e2ad10a0e9adc416ab78900f",
        ),
        (
            dp(12, Form::Integral),
            "8bb3b9bd082370e28df7a4454c732eaf3f9e364f7d3c94491565d839e922b00e",
        ),
        (
            dp(32, Form::Integral),
            "11c98e707687dfb9c42bee7563c17f7bd59ad5d3f809dbf091669fe13e3671ba",
        ),
        (
            unit(12, Reciprocal::Newton, OutputFormat::Float),
            "3abe29d72df1f6f90c19db251dd73c39a56d80b6a12389433ebcfd7ec44ee2a0",
        ),
        (
            unit(10, Reciprocal::Newton, OutputFormat::Binary16),
            "e89714e6af0ee3dc413888927d1d1f913cf06c1ee8d0226c537ef7e60a9704f4",
        ),
        (
            unit(12, Reciprocal::Digit, OutputFormat::Fixed),
            "4215fcd15d10ce67e90a3066c2818bcedfb0b8aba24e497ccce5b262b5368b67",
        ),
    ];
    for (d, want) in golden {
        let design = rtl::generate_in(&d, &RtlOptions::default(), Hdl::Verilog);
        assert_eq!(design, rtl::generate(&d, &RtlOptions::default()));
        assert_eq!(
            digest(&design.files),
            want,
            "W={} {:?}",
            d.config.bits,
            d.config.output
        );
    }
}

#[test]
fn bad_hdl_choices_exit_2_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let runs: [(&[&str], &str); 3] = [
        (
            &["cosim", "--bits", "8", "--sim", "ghdl", "--hdl", "verilog"],
            "--hdl",
        ),
        (
            &["cosim", "--bits", "8", "--sim", "icarus", "--hdl", "vhdl"],
            "--hdl",
        ),
        (
            &[
                "gen",
                "--bits",
                "8",
                "--hdl",
                "vhdl",
                "--interface",
                "axis",
                "--out",
            ],
            "--interface",
        ),
    ];
    for (args, field) in runs {
        let mut cmd = bin();
        cmd.args(args);
        if args[0] == "gen" {
            cmd.arg(dir.path().join("out"));
        }
        let out = cmd.output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(field), "{err}");
    }
    assert!(!dir.path().join("out").exists(), "no half-written output");
    // Without GHDL on the PATH the co-simulation names it.
    let out = bin()
        .args(["cosim", "--bits", "8", "--sim", "ghdl"])
        .env("PATH", dir.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("ghdl") && err.trim().lines().count() == 1,
        "{err}"
    );
}
