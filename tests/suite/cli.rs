//! The command line: bad input gets one line naming the field and its range, exit status 2;
//! the documented JSON keys are there; the same configuration gives the same bytes.

use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_schlick-rtl"))
        .args(args)
        .output()
        .expect("binary runs")
}

/// Asserts exit status 2 with exactly one stderr line mentioning `field` and `legal`.
fn refused(args: &[&str], field: &str, legal: &str) {
    let out = run(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
    assert!(stderr.contains(field), "{args:?}: {stderr}");
    assert!(stderr.contains(legal), "{args:?}: {stderr}");
    assert!(out.stdout.is_empty(), "no half-written output: {args:?}");
}

#[test]
fn c_outside_zero_one() {
    refused(&["eval", "--c", "1.5", "--n", "10"], "--c", "[0, 1]");
    refused(&["eval", "--c", "-0.25", "--n", "10"], "--c", "[0, 1]");
}

#[test]
fn c_nan() {
    refused(&["eval", "--c", "NaN", "--n", "10"], "--c", "[0, 1]");
    refused(&["eval", "--c", "inf", "--n", "10"], "--c", "[0, 1]");
}

#[test]
fn n_not_positive_or_above_n_max() {
    refused(&["eval", "--c", "0.5", "--n", "0"], "--n", "1..=1023");
    refused(&["eval", "--c", "0.5", "--n", "-3"], "--n", "1..=1023");
    refused(&["eval", "--c", "0.5", "--n", "1024"], "--n", "1..=1023");
    refused(&["eval", "--c", "0.5", "--n", "nan"], "--n", "1..=1023");
    refused(&["coef", "--n", "2,5000"], "--n", "1..=1023");
}

#[test]
fn unsupported_width() {
    refused(&["check", "--bits", "5"], "--bits", "6..=32");
    refused(
        &["check", "--bits", "33", "--random", "10"],
        "--bits",
        "6..=32",
    );
    refused(
        &["eval", "--c", "0.5", "--n", "3", "--bits", "40"],
        "--bits",
        "6..=32",
    );
    refused(&["coef", "--bits", "4"], "--bits", "6..=32");
    refused(
        &["check", "--bits", "20", "--exhaustive"],
        "--bits",
        "6..=16",
    );
}

#[test]
fn bad_form_and_override() {
    refused(
        &["eval", "--c", "0.5", "--n", "3", "--form", "odd"],
        "--form",
        "integral, printed",
    );
    refused(
        &["eval", "--c", "0.5", "--n", "3", "--override", "nope=3"],
        "--override",
        "scale_frac",
    );
    refused(
        &["eval", "--c", "0.5", "--n", "3", "--n-max", "0"],
        "--n-max",
        "1..=4095",
    );
    // A table entry too coarse to hold y0 < 1.
    refused(
        &[
            "eval",
            "--c",
            "0.5",
            "--n",
            "3",
            "--override",
            "table_bits=1",
            "--override",
            "table_entry_frac=1",
        ],
        "--override table_entry_frac",
        "2..=62",
    );
}

#[test]
fn eval_reports_every_stage_and_a_faithful_output() {
    let out = run(&[
        "eval", "--c", "0.95", "--n", "100", "--bits", "12", "--json",
    ]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["error_ulps"].as_f64().unwrap() <= 1.0);
    let signals: Vec<&str> = v["stages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["signal"].as_str().unwrap())
        .collect();
    // Every named quantity of the datapath, in pipeline order; the output is registered last.
    for name in ["s", "u", "a", "b", "d", "m", "y0", "r", "f", "out"] {
        assert!(signals.contains(&name), "{name} missing from {signals:?}");
    }
    let latency = v["latency"].as_u64().unwrap();
    let last = v["stages"].as_array().unwrap().last().unwrap();
    assert_eq!(last["register"], format!("p{latency}_out"));
    assert_eq!(v["coef_kind"], "unit");
}

#[test]
fn coef_json_has_the_documented_keys_and_closed_form_matches_quadrature() {
    let out = run(&["coef", "--n", "2,10,100,1000", "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 4);
    for row in rows {
        for key in [
            "n",
            "int_closed",
            "int_quadrature",
            "int_rel_diff",
            "coef",
            "coef_quadrature",
            "coef_fit",
            "rho",
            "rho_fit",
            "albedo_theta_deg",
            "albedo",
            "albedo_max",
        ] {
            assert!(row.get(key).is_some(), "{key} missing");
        }
        let a = row["coef"].as_f64().unwrap();
        let b = row["coef_quadrature"].as_f64().unwrap();
        assert!(((a - b) / a).abs() <= 1e-12);
    }
    for key in [
        "max_int_rel_diff",
        "fit_max_abs_error",
        "fit_max_abs_error_at_n",
        "fit_rho_max",
        "fit_gains_energy_count",
        "albedo_max",
    ] {
        assert!(v["summary"].get(key).is_some(), "{key} missing");
    }
}

#[test]
fn coef_with_bits_reports_the_units_coefficient() {
    let out = run(&["coef", "--n", "1..4,1023", "--bits", "12", "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for row in v["rows"].as_array().unwrap() {
        let q = &row["quantized"];
        assert!(q["unit"]["rho_q"].as_f64().unwrap() <= 1.0);
        assert!(q["unit"]["value"].as_f64().unwrap() > 0.0);
        assert!(q.get("continuous").is_some() && q.get("fit").is_some());
    }
}

#[test]
fn same_configuration_same_bytes() {
    let args = ["check", "--bits", "10", "--random", "2000", "--json"];
    let strip = |o: Output| {
        // Timing fields differ between runs; everything else must not.
        let mut v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let r = v["report"].as_object_mut().unwrap();
        r.remove("seconds");
        r.remove("evaluations_per_second");
        v
    };
    assert_eq!(strip(run(&args)), strip(run(&args)));
    let e = ["eval", "--c", "0.3", "--n", "7", "--bits", "20", "--json"];
    assert_eq!(run(&e).stdout, run(&e).stdout);
}

#[test]
fn check_passes_and_reports_rate() {
    let out = run(&["check", "--bits", "10", "--exhaustive"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("PASS"));
    assert!(text.contains("evaluations/s"));
    assert!(text.contains("1048575 inputs") || text.contains("inputs"));
}

#[test]
fn top_names_that_break_a_flow_are_refused() {
    let out = std::env::temp_dir().join(format!("schlick-names-{}", std::process::id()));
    let dir = out.to_str().unwrap();
    // Reserved in Verilog (module, wire), in VHDL (entity), in SystemVerilog (logic), VHDL
    // ignoring case (ENTITY).
    for (name, why) in [
        ("module", "Verilog-2005"),
        ("entity", "VHDL-2008"),
        ("ENTITY", "VHDL-2008"),
        ("wire", "Verilog-2005"),
        ("logic", "SystemVerilog-2017"),
    ] {
        refused(&["gen", "--top", name, "--out", dir], "--top", why);
    }
    refused(
        &["cosim", "--top", "wire", "--bits", "8"],
        "--top",
        "reserved in Verilog-2005",
    );
    // Not an identifier of both languages.
    for name in ["_lobe", "lobe_", "a__b", "9lobe", "a$b"] {
        refused(&["gen", "--top", name, "--out", dir], "--top", "no __");
    }
    // The shape of a name the generator gives another configuration's modules.
    for (name, why) in [
        ("tb_lobe", "testbench"),
        ("lobe_core", "AXI4-Stream"),
        ("lobe_recip_rom", "seed table"),
        ("lobe_lzc", "leading-zero"),
        ("cosim_tb", "co-simulation"),
    ] {
        refused(&["gen", "--top", name, "--out", dir], "--top", why);
    }
    assert!(!out.exists(), "nothing written for a refused name");
}
