//! Every target's flow end to end at a small width, the fit verdict against a device, the
//! `synth` subcommand's JSON, and the pipelined-divide baseline: its accuracy (exhaustive at
//! small widths, equal to the naive divide everywhere) and its co-simulation. Flows whose
//! tools are missing are skipped with a message (`make test` installs them).

use crate::common;

use common::dp;

use schlick_rtl::datapath::Signal;
use schlick_rtl::eda::synth::{self, Design, Flow, SynthOptions};
use schlick_rtl::eda::target::Target;
use schlick_rtl::math::reference::{self, Form};
use schlick_rtl::sweep::baseline_sim::{self, Simulator};
use schlick_rtl::sweep::baselines::{self, Baseline};
use schlick_rtl::verify::contract::{self, check_codes};
use schlick_rtl::verify::energy;
use std::process::Command;

fn flow_or_skip(target: Target) -> Option<SynthOptions> {
    let flow = Flow::new(target);
    match synth::check_flow_tools(&flow, true) {
        // One placement seed: these tests need a placement, not its spread over seeds.
        Ok(()) => Some(SynthOptions {
            flow,
            pnr_seeds: 1,
            ..SynthOptions::default()
        }),
        Err(e) => {
            eprintln!("{e}: {target} flow test skipped (run `make tools`)");
            None
        }
    }
}

/// The unit at W = 6 with its pipeline cut for `target`.
fn unit_w6(target: Target) -> Design {
    let d = schlick_rtl::sweep::for_target(&dp(6, Form::Integral), target);
    schlick_rtl::sweep::unit_design(&d)
}

#[test]
fn every_target_measures_the_unit_at_w6() {
    for target in Target::ALL {
        let Some(options) = flow_or_skip(target) else {
            continue;
        };
        let dir = tempfile::tempdir().unwrap();
        let r = synth::synthesize(&unit_w6(target), dir.path(), &options).unwrap();
        assert_eq!(r.target, target);
        assert!(r.unit.ffs > 50, "{target}: {r:?}");
        assert!(r.misfit.is_none(), "{target}: {r:?}");
        assert!(!r.tools.is_empty() && r.tools.iter().all(|t| t != "missing"));
        if target.is_gates() {
            assert!(r.unit.gates.unwrap() > 500, "{r:?}");
            let area = r.unit.nand2_eq.unwrap();
            // Every gate weighs at least ⅔ NAND2 and every flip-flop 4.5.
            assert!(area >= r.unit.gates.unwrap() as f64 * 2.0 / 3.0 + 4.5 * r.unit.ffs as f64);
            assert!(r.unit.depth.unwrap() > 5, "{r:?}");
            assert!(r.timing.is_none());
            continue;
        }
        let record = target.record();
        assert!(r.unit.luts > 50, "{target}: {r:?}");
        if target.has_dsp() {
            assert!(r.unit.dsps > 0, "{target} maps products to DSPs: {r:?}");
        } else {
            assert_eq!(r.unit.dsps, 0);
        }
        assert_eq!(
            r.unit.luts,
            r.unit.lut4 + record.lut_sites_per_carry * r.unit.carries
        );
        let t = r.timing.as_ref().unwrap();
        if !t.fits && !record.limits.is_empty() {
            // A flow the record says may fail: the placer's own error is reported.
            assert!(t.note.contains("ERROR"), "{target}: {t:?}");
            assert!(t.fmax_mhz.is_none(), "{target}: {t:?}");
            continue;
        }
        assert!(t.fits, "{target}: {t:?}");
        assert!(t.fmax_mhz.unwrap() > 5.0, "{target}: {t:?}");
        assert!(t.critical_path.as_deref().unwrap().contains(" -> "));
        assert!(t.logic_cells.unwrap() > 0);
        if r.unit.dsps > 0 && !record.limits.is_empty() {
            assert!(t.note.contains(record.limits), "{target}: {t:?}");
        }
    }
}

#[test]
fn more_dsps_than_the_up5k_has_is_reported_as_not_fitting() {
    let Some(options) = flow_or_skip(Target::Up5k) else {
        return;
    };
    // Nine independent registered 8×8 products: nine SB_MAC16, the UP5K has eight.
    let mut text = String::from(
        "module nine (input wire clk, input wire [71:0] a, input wire [71:0] b, output wire [143:0] p);\n",
    );
    for i in 0..9 {
        text += &format!(
            "    reg [15:0] p{i};\n    always @(posedge clk) p{i} <= a[{ahi}:{alo}] * b[{ahi}:{alo}];\n    assign p[{hi}:{lo}] = p{i};\n",
            hi = 16 * i + 15,
            lo = 16 * i,
            ahi = 8 * i + 7,
            alo = 8 * i
        );
    }
    text += "endmodule\n";
    let design = Design {
        top: "nine".into(),
        files: vec![("nine.v".into(), text)],
    };
    let dir = tempfile::tempdir().unwrap();
    let r = synth::synthesize(&design, dir.path(), &options).unwrap();
    assert_eq!(r.unit.dsps, 9, "{r:?}");
    let why = r.misfit.clone().unwrap();
    assert!(why.contains("needs 9 DSP blocks (has 8)"), "{why}");
    let t = r.timing.unwrap();
    assert!(!t.fits && t.fmax_mhz.is_none(), "{t:?}");
    assert!(t.note.contains("place and route skipped"), "{}", t.note);
    // The same design fits an ECP5 by count.
    assert!(synth::fits_device(&r.unit, Target::Ecp5).is_ok());
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_schlick-rtl"))
}

#[test]
fn synth_json_has_the_documented_keys() {
    if flow_or_skip(Target::Gates).is_none() {
        return;
    }
    let out = bin()
        .args([
            "synth",
            "--design",
            "multiplier",
            "--target",
            "gates",
            "--bits",
            "6",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "design",
        "target",
        "reciprocal",
        "output",
        "bits",
        "form",
        "luts",
        "ffs",
        "carries",
        "dsps",
        "brams",
        "ram_bits",
        "fits",
        "fmax_mhz",
        "latency_cycles",
        "latency_ns",
        "nand2_eq",
        "depth",
        "tools",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    assert_eq!(v["design"], "multiplier");
    assert_eq!(v["target"], "gates");
    assert_eq!(
        v["ffs"], 24,
        "6-bit inputs and the 12-bit product registered"
    );
    assert!(v["fmax_mhz"].is_null());
    assert!(v["depth"].as_u64().unwrap() > 5);
    assert!(v["nand2_eq"].as_f64().unwrap() > 100.0);
}

#[test]
fn synth_rejects_bad_input_with_one_line() {
    for (args, field) in [
        (vec!["--target", "xc7"], "--target"),
        (vec!["--design", "divider"], "--design"),
        (vec!["--bits", "40"], "--bits"),
        (vec!["--booth"], "--booth"),
        (vec!["--tool-limit", "5"], "--tool-limit"),
    ] {
        let out = bin().arg("synth").args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(field), "{args:?}: {err}");
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn pipelined_divide_is_the_naive_divide_and_faithful() {
    // Exhaustive at W = 8 (every c code × every n, the unit's coefficient), both forms.
    for form in [Form::Integral, Form::Printed] {
        let d = dp(8, form);
        let long = baselines::evaluator(&d, Baseline::PipelinedDivide);
        let naive = baselines::evaluator(&d, Baseline::NaiveDivide);
        for n in 1..=1023u64 {
            let coef = energy::unit_coefficient(&d, n).unit.raw;
            let s = check_codes(&d, n, coef, &long);
            assert_eq!(s.failures, 0, "{form:?} n={n}");
            assert!(s.max_ulps <= 0.5 + 1e-9, "{form:?} n={n}: {s:?}");
            for c in 0..=(1u64 << 8) {
                let i = contract::Input { c, n, coef };
                assert_eq!(
                    long(&d, i)[Signal::Out],
                    naive(&d, i)[Signal::Out],
                    "{form:?} {i:?}"
                );
            }
        }
    }
    // Equal to the naive divide at wide widths too, including saturating coefficients.
    for w in [16, 24, 32] {
        let d = dp(w, Form::Integral);
        let long = baselines::evaluator(&d, Baseline::PipelinedDivide);
        let naive = baselines::evaluator(&d, Baseline::NaiveDivide);
        let mut inputs = contract::hard_cases(&d);
        inputs.extend(contract::random_inputs(&d, 20_000, 5));
        for i in inputs {
            let (a, b) = (long(&d, i), naive(&d, i));
            assert_eq!(
                (a[Signal::Out], a.saturated),
                (b[Signal::Out], b.saturated),
                "W={w} {i:?}"
            );
        }
    }
}

#[test]
fn pipelined_divide_cosimulates_bit_exactly() {
    for (sim, tool) in [
        (Simulator::Verilator, "verilator"),
        (Simulator::Icarus, "iverilog"),
    ] {
        if common::skip_without(&[tool], "pipelined-divide co-simulation") {
            continue;
        }
        let widths: &[u32] = if sim == Simulator::Verilator {
            &[6, 12, 16]
        } else {
            &[8]
        };
        for &w in widths {
            let d = dp(w, Form::Integral);
            let mut inputs = contract::hard_cases(&d);
            inputs.extend(contract::random_inputs(&d, 3000, u64::from(w)));
            // Coefficients that saturate the output as well as ordinary ones.
            let coef = energy::coef_code(&d, reference::coef_exact(Form::Integral, 1023.0));
            inputs.push(contract::Input {
                c: 1 << w,
                n: 1,
                coef,
            });
            let dir = tempfile::tempdir().unwrap();
            let r =
                baseline_sim::run(&d, Baseline::PipelinedDivide, &inputs, sim, dir.path()).unwrap();
            assert_eq!(
                (r.passed, r.failed),
                (inputs.len() as u64, 0),
                "{sim:?} W={w}: {}",
                r.log
            );
        }
    }
}

#[test]
fn baseline_cosimulation_catches_a_wrong_output() {
    if common::skip_without(&["verilator"], "baseline co-simulation") {
        return;
    }
    let d = dp(8, Form::Integral);
    let inputs = contract::random_inputs(&d, 500, 3);
    let eval = baselines::evaluator(&d, Baseline::PipelinedDivide);
    let mut expected: Vec<u128> = inputs.iter().map(|&i| eval(&d, i)[Signal::Out]).collect();
    expected[137] ^= 1;
    let dir = tempfile::tempdir().unwrap();
    let r = baseline_sim::run_with_outputs(
        &d,
        Baseline::PipelinedDivide,
        &inputs,
        &expected,
        Simulator::Verilator,
        dir.path(),
    )
    .unwrap();
    assert_eq!((r.passed, r.failed), (499, 1), "{}", r.log);
    assert!(r.log.contains("MISMATCH at vector 137"), "{}", r.log);
}

#[test]
fn two_designs_of_one_configuration_have_two_design_hashes() {
    use schlick_rtl::rtl::{self, CoefMode, RtlOptions};
    let d = dp(10, Form::Integral);
    let port = rtl::generate(&d, &RtlOptions::default());
    let constant = rtl::generate(
        &d,
        &RtlOptions {
            coef: CoefMode::Constant(1000),
            ..RtlOptions::default()
        },
    );
    let hash = |o: &RtlOptions| o.design_hash(&d);
    let (a, b) = (
        hash(&RtlOptions::default()),
        hash(&RtlOptions {
            coef: CoefMode::Constant(1000),
            ..RtlOptions::default()
        }),
    );
    assert_ne!(a, b);
    let text = |r: &rtl::RtlDesign| {
        let top = format!("{}.v", r.top);
        r.files.iter().find(|f| f.0 == top).unwrap().1.clone()
    };
    assert!(text(&port).contains(&format!("design hash: {a}")));
    assert!(text(&constant).contains(&format!("design hash: {b}")));
    // The configuration hash (the vectors' and the model's) is the same for both.
    assert!(text(&port).contains(&format!("configuration hash: {}", d.hash)));
    assert!(text(&constant).contains(&format!("configuration hash: {}", d.hash)));
}

#[test]
fn the_docs_table_of_targets_is_generated_from_the_records() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/usage.md");
    let text = std::fs::read_to_string(path).unwrap();
    let (open, close) = (
        "<!-- targets: generated from the device records -->\n",
        "<!-- end targets -->",
    );
    let start = text.find(open).expect("the table's opening marker") + open.len();
    let end = start + text[start..].find(close).expect("the closing marker");
    let table = schlick_rtl::eda::target::markdown_table();
    if std::env::var_os("BLESS").is_some() {
        let new = format!("{}{table}{}", &text[..start], &text[end..]);
        std::fs::write(path, new).unwrap();
    } else {
        assert_eq!(
            &text[start..end],
            table,
            "docs/usage.md's targets table differs from the records: rerun this test with BLESS=1"
        );
    }
}

#[test]
fn synth_measures_the_ceiling_from_the_units_own_primitives() {
    if flow_or_skip(Target::Hx8k).is_none() {
        return;
    }
    let out = bin()
        .args([
            "synth",
            "--bits",
            "6",
            "--target",
            "hx8k",
            "--pnr-seeds",
            "2",
            "--ceiling",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["seeds"], serde_json::json!([1, 2]));
    let c = &v["ceiling"];
    let measured = c["measured"].as_array().unwrap();
    // The W = 6 unit has a product, adders and (on iCE40) its seed table in block RAM.
    let names: Vec<&str> = measured
        .iter()
        .map(|m| m["primitive"].as_str().unwrap())
        .collect();
    assert!(names.iter().any(|n| n.ends_with("product")), "{names:?}");
    assert!(names.iter().any(|n| n.ends_with("adder")), "{names:?}");
    // Each primitive is placed with every seed, and the ceiling is the slowest of them.
    let fmax: Vec<f64> = measured
        .iter()
        .map(|m| {
            assert_eq!(m["seed_timings"].as_array().unwrap().len(), 2, "{m}");
            m["fmax_mhz"].as_f64().unwrap()
        })
        .collect();
    let slowest = fmax.iter().cloned().fold(f64::INFINITY, f64::min);
    assert_eq!(c["fmax_mhz"].as_f64().unwrap(), slowest);
    let ratio = v["fmax_to_ceiling"].as_f64().unwrap();
    assert!(
        (ratio - v["fmax_mhz"].as_f64().unwrap() / slowest).abs() < 1e-9,
        "{v}"
    );
}
