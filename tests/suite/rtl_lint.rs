//! The generated Verilog: deterministic, free of unsynthesizable constructs, lint clean under
//! `verilator --lint-only -Wall` at every width and form (no waiver pragmas), synthesizable
//! by Yosys.

use crate::common;

use common::dp;
use rayon::prelude::*;
use schlick_rtl::datapath::{Datapath, MAX_BITS, MIN_BITS};
use schlick_rtl::math::reference::Form;
use schlick_rtl::rtl::{self, CoefMode, RtlOptions};
use std::process::Command;

fn all_configs() -> Vec<(u32, Form)> {
    (MIN_BITS..=MAX_BITS)
        .flat_map(|w| [(w, Form::Integral), (w, Form::Printed)])
        .collect()
}

fn variants(d: &Datapath) -> Vec<RtlOptions> {
    vec![
        RtlOptions::default(),
        RtlOptions {
            coef: CoefMode::Constant(schlick_rtl::verify::energy::coef_code(d, 3.0)),
            ..RtlOptions::default()
        },
        RtlOptions {
            constant_n: Some(100),
            normalize: false,
            ..RtlOptions::default()
        },
    ]
}

#[test]
fn generation_is_deterministic_and_synthesizable_text_has_no_forbidden_constructs() {
    for (w, form) in all_configs() {
        let d = dp(w, form);
        for options in variants(&d) {
            let a = rtl::generate(&d, &options);
            let b = rtl::generate(&d, &options);
            assert_eq!(a, b, "W={w} {form:?}: generation must be deterministic");
            assert_eq!(a.top, "schlick_unit");
            for (name, text) in &a.files {
                assert!(text.contains(&d.hash), "{name}: header names the hash");
                let code = rtl::strip_comments(text);
                for bad in ["/", "%", "real", "initial", "$"] {
                    let hit = if bad == "$" {
                        code.contains('$')
                    } else {
                        code.contains(bad)
                    };
                    // `default_nettype is a directive, not code.
                    assert!(!hit, "W={w} {form:?} {name}: contains {bad:?}");
                }
                assert!(!code.contains("lint_off"), "{name}: no waiver pragmas");
            }
            let top = &a.files.last().unwrap().1;
            // The variant's own graph: its schedule can differ from the default's.
            let dv = options.datapath(&d);
            for level in 1..=dv.latency() {
                assert!(top.contains(&format!("reg p{level}_valid;")));
            }
            // Every register the graph derives is declared, named as in the model.
            for (register, _, _, _) in rtl::registers(&dv.graph) {
                assert!(top.contains(&format!("{register};")), "{register}");
            }
        }
    }
}

fn lint(d: &Datapath, options: &RtlOptions) -> (bool, String) {
    let design = rtl::generate(d, options);
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in &design.files {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    let out = Command::new("verilator")
        .args(["--lint-only", "-Wall", "--top-module", &design.top])
        .args(design.files.iter().map(|(n, _)| n.as_str()))
        .current_dir(dir.path())
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.success() && text.trim().is_empty(), text)
}

#[test]
fn every_width_and_form_lints_clean_under_verilator_wall() {
    if common::skip_without(&["verilator"], "Verilator lint") {
        return;
    }
    let failures: Vec<String> = all_configs()
        .par_iter()
        .flat_map(|&(w, form)| {
            let d = dp(w, form);
            variants(&d)
                .into_iter()
                .filter_map(|o| {
                    let (ok, text) = lint(&d, &o);
                    (!ok).then(|| format!("W={w} {form:?} {}:\n{text}", o.describe()))
                })
                .collect::<Vec<_>>()
        })
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn yosys_synthesizes_small_designs_of_both_forms() {
    if common::skip_without(&["yosys"], "Yosys synthesis test") {
        return;
    }
    let configs = [(6, Form::Integral), (12, Form::Printed)];
    configs.par_iter().for_each(|&(w, form)| {
        let d = dp(w, form);
        let design = rtl::generate(&d, &RtlOptions::default());
        let dir = tempfile::tempdir().unwrap();
        for (name, text) in &design.files {
            std::fs::write(dir.path().join(name), text).unwrap();
        }
        let files: Vec<&str> = design.files.iter().map(|(n, _)| n.as_str()).collect();
        let script = format!(
            "read_verilog {}; synth -top {}; stat",
            files.join(" "),
            design.top
        );
        let out = Command::new("yosys")
            .args(["-q", "-p", &script])
            .current_dir(dir.path())
            .output()
            .unwrap();
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(out.status.success(), "W={w} {form:?}: {text}");
        assert!(!text.contains("ERROR"), "W={w} {form:?}: {text}");
    });
}

#[test]
fn manifest_reports_widths_latency_table_and_hash() {
    let d = dp(12, Form::Integral);
    let manifest = rtl::generate(&d, &RtlOptions::default()).manifest;
    let m: serde_json::Value = serde_json::from_str(&manifest.text()).unwrap();
    assert_eq!(m["format"], "schlick-rtl-manifest");
    assert_eq!(m["config_hash"], d.hash);
    assert_eq!(m["latency_cycles"], d.latency());
    assert_eq!(m["table"]["entries"], d.table.len());
    assert_eq!(m["stages"].as_array().unwrap().len() as u32, d.latency());
    assert_eq!(m["nodes"].as_array().unwrap().len(), d.graph.nodes.len());
    assert_eq!(m["formats"]["out"]["width"], d.out.width());
}
