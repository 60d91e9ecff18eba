//! Bit-exact, cycle-accurate co-simulation of the generated RTL against the model on
//! Verilator: exhaustive over c at W = 8, 12, 16 (both forms, several n), random at W = 24 and
//! 32, the hard cases at every width 6..=32, bubbles and stalls, constant-coefficient and
//! constant-n designs, and checks that the comparison can fail.

use crate::common;

use common::dp;
use rayon::prelude::*;
use schlick_rtl::datapath::Signal;
use schlick_rtl::datapath::{Datapath, MAX_BITS, MIN_BITS};
use schlick_rtl::math::reference::Form;
use schlick_rtl::rtl::{self, CoefMode, RtlOptions};
use schlick_rtl::verify::contract::{self, Input};
use schlick_rtl::verify::cosim::{self, CosimOptions, CosimReport, Simulator};
use schlick_rtl::verify::vectors::{self, Selection};
use std::path::PathBuf;

/// Tests build with -O1 (the CLI default is -O2): a few seconds less per build.
fn opts() -> CosimOptions {
    CosimOptions {
        cxx_opt: "-O1".into(),
        build_dir: PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("build/cosim"),
        ..CosimOptions::default()
    }
}

fn run(d: &Datapath, rtl: &RtlOptions, inputs: &[Input], o: &CosimOptions) -> CosimReport {
    let report = cosim::cosim_inputs(d, rtl, inputs, o, false)
        .unwrap_or_else(|e| panic!("W={} {:?}: {e}", d.config.bits, d.config.form));
    assert_eq!(
        report.lines.last().unwrap(),
        &report.summary(),
        "the last line is `N passed, M failed`"
    );
    report
}

fn assert_all_pass(d: &Datapath, report: &CosimReport, what: &str) {
    assert!(
        report.ok(),
        "W={} {:?} {what}: {}\n{}",
        d.config.bits,
        d.config.form,
        report.summary(),
        report.lines.join("\n")
    );
    assert_eq!(report.passed, report.vectors);
}

const NS: [u64; 8] = [1, 2, 3, 100, 500, 1000, 1022, 1023];

#[test]
fn exhaustive_over_c_at_8_12_16_both_forms() {
    let configs: Vec<(u32, Form)> = [8, 12, 16]
        .iter()
        .flat_map(|&w| [(w, Form::Integral), (w, Form::Printed)])
        .collect();
    configs.par_iter().for_each(|&(w, form)| {
        let d = dp(w, form);
        let inputs = vectors::inputs(&d, &Selection::Exhaustive { ns: NS.to_vec() }).unwrap();
        assert_eq!(inputs.len() as u64, NS.len() as u64 * ((1u64 << w) + 1));
        let report = run(&d, &RtlOptions::default(), &inputs, &opts());
        assert_all_pass(&d, &report, "exhaustive");
    });
}

#[test]
fn random_at_24_and_32_both_forms() {
    let configs = [
        (24, Form::Integral),
        (24, Form::Printed),
        (32, Form::Integral),
        (32, Form::Printed),
    ];
    configs.par_iter().for_each(|&(w, form)| {
        let d = dp(w, form);
        let inputs = vectors::inputs(
            &d,
            &Selection::Random {
                count: 200_000,
                seed: 7 + w as u64,
            },
        )
        .unwrap();
        let report = run(&d, &RtlOptions::default(), &inputs, &opts());
        assert_all_pass(&d, &report, "random");
    });
}

#[test]
fn hard_cases_at_every_width_both_forms() {
    let configs: Vec<(u32, Form)> = (MIN_BITS..=MAX_BITS)
        .flat_map(|w| [(w, Form::Integral), (w, Form::Printed)])
        .collect();
    let o = CosimOptions {
        cxx_opt: "-O0".into(),
        ..opts()
    };
    let failures: Vec<String> = configs
        .par_iter()
        .filter_map(|&(w, form)| {
            let d = dp(w, form);
            let report = run(&d, &RtlOptions::default(), &contract::hard_cases(&d), &o);
            (!report.ok()).then(|| {
                format!(
                    "W={w} {form:?}: {}\n{}",
                    report.summary(),
                    report.lines.join("\n")
                )
            })
        })
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn heavy_bubbles_and_stalls_keep_every_stage_exact() {
    let d = dp(10, Form::Integral);
    let inputs = vectors::inputs(
        &d,
        &Selection::Random {
            count: 50_000,
            seed: 3,
        },
    )
    .unwrap();
    for (bubbles, stalls, seed) in [(0.5, 0.5, 11), (0.9, 0.0, 12), (0.0, 0.9, 13)] {
        let o = CosimOptions {
            bubbles,
            stalls,
            seed,
            ..opts()
        };
        let report = run(&d, &RtlOptions::default(), &inputs, &o);
        assert_all_pass(&d, &report, "bubbles/stalls");
        assert!(
            report.cycles > inputs.len() as u64,
            "bubbles and stalls add cycles"
        );
    }
}

#[test]
fn two_threads_give_the_same_verdict() {
    let d = dp(14, Form::Printed);
    let inputs = vectors::inputs(&d, &Selection::Exhaustive { ns: vec![1, 1023] }).unwrap();
    let o = CosimOptions { jobs: 2, ..opts() };
    let report = run(&d, &RtlOptions::default(), &inputs, &o);
    assert_all_pass(&d, &report, "jobs=2");
}

#[test]
fn constant_coefficient_design_matches_the_model() {
    for form in [Form::Integral, Form::Printed] {
        let d = dp(12, form);
        let n = 200;
        let raw = schlick_rtl::verify::energy::unit_coefficient(&d, n)
            .unit
            .raw;
        let rtl = RtlOptions {
            coef: CoefMode::Constant(raw),
            ..RtlOptions::default()
        };
        let inputs = vectors::inputs(
            &d,
            &Selection::Exhaustive {
                ns: vec![1, n, 1023],
            },
        )
        .unwrap();
        let report = run(&d, &rtl, &inputs, &opts());
        assert_all_pass(&d, &report, "constant coef");
    }
}

#[test]
fn constant_n_and_unnormalized_designs_match_the_model() {
    for form in [Form::Integral, Form::Printed] {
        let d = dp(12, form);
        for (n, normalize) in [(1u64, true), (37, true), (1023, false)] {
            let rtl = RtlOptions {
                constant_n: Some(n),
                normalize,
                ..RtlOptions::default()
            };
            let design = schlick_rtl::rtl::generate(&d, &rtl);
            let top = schlick_rtl::rtl::strip_comments(&design.files.last().unwrap().1);
            assert!(!top.contains("n_in"), "the n port is removed");
            assert!(!top.contains("square_n"), "n is not carried");
            if !normalize {
                assert!(!top.contains("coef"), "no coefficient at all");
            }
            let inputs = vectors::inputs(&d, &Selection::Exhaustive { ns: vec![n] }).unwrap();
            let report = run(&d, &rtl, &inputs, &opts());
            assert_all_pass(
                &d,
                &report,
                &format!("constant n={n} normalize={normalize}"),
            );
        }
    }
}

#[test]
fn simulate_outputs_returns_the_rtl_output_per_input() {
    let d = dp(9, Form::Integral);
    let inputs = contract::random_inputs(&d, 3000, 5);
    let outs =
        cosim::simulate_outputs(&d, &RtlOptions::default(), &inputs, Simulator::Verilator).unwrap();
    assert_eq!(outs.len(), inputs.len());
    for (i, o) in inputs.iter().zip(&outs) {
        assert_eq!(
            *o,
            schlick_rtl::datapath::evaluate(&d, i.c, i.n, i.coef)[Signal::Out]
        );
    }
}

/// Corrupts one stage value of one vector of a file.
fn corrupt(path: &std::path::Path, vector: usize, column: usize) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut cols: Vec<String> = lines[vector + 1].split(' ').map(String::from).collect();
    let v = u128::from_str_radix(&cols[column], 16).unwrap();
    cols[column] = format!("{:x}", v ^ 1);
    lines[vector + 1] = cols.join(" ");
    std::fs::write(path, lines.join("\n") + "\n").unwrap();
}

#[test]
fn a_corrupted_vector_makes_the_run_fail_and_names_the_stage() {
    let d = dp(11, Form::Integral);
    let inputs = contract::hard_cases(&d);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("v.txt");
    vectors::write_file(&d, &inputs, &path).unwrap();
    let cols = vectors::columns(&d);
    let index = 321;
    // Three registers of the schedule: an early one, one in the middle, the output.
    let regs = rtl::registers(&d.graph);
    let picks = [
        (regs[1].0.clone(), Simulator::Verilator),
        (regs[regs.len() - 1].0.clone(), Simulator::Verilator),
        (regs[regs.len() / 2].0.clone(), Simulator::Icarus),
    ];
    for (col_name, sim) in &picks {
        let (col_name, sim) = (col_name.as_str(), *sim);
        let p = dir.path().join(format!("bad-{col_name}.txt"));
        std::fs::copy(&path, &p).unwrap();
        let column = cols
            .iter()
            .position(|c| c.register.as_deref() == Some(col_name))
            .unwrap();
        corrupt(&p, index, column);
        // By default the file check refuses the corrupted value before any simulator runs
        // (a wrong file is not a hardware fault) ...
        let e = cosim::cosim_file(&d, &RtlOptions::default(), &p, &opts(), false).unwrap_err();
        let line = index + 2;
        assert!(
            e.to_string()
                .contains(&format!("bad-{col_name}.txt:{line}: expected")),
            "{e}"
        );
        // ... and with it off, the testbench's own comparison finds and names it.
        let o = CosimOptions {
            simulator: sim,
            check_expected: false,
            ..opts()
        };
        let report = cosim::cosim_file(&d, &RtlOptions::default(), &p, &o, false).unwrap();
        assert!(!report.ok(), "{col_name}: the corrupted vector must fail");
        assert_eq!(report.failed, 1);
        let text = report.lines.join("\n");
        assert!(
            text.contains(&format!("MISMATCH at vector {index}")),
            "{text}"
        );
        assert!(text.contains(col_name), "{text}");
        assert!(report.lines.last().unwrap().ends_with("passed, 1 failed"));
    }
    // The uncorrupted file passes.
    let report = cosim::cosim_file(&d, &RtlOptions::default(), &path, &opts(), false).unwrap();
    assert!(report.ok(), "{}", report.lines.join("\n"));
}

#[test]
fn trace_dumps_the_failing_window() {
    let d = dp(7, Form::Printed);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("v.txt");
    vectors::write_file(&d, &contract::hard_cases(&d), &path).unwrap();
    corrupt(&path, 40, 7);
    let vcd = dir.path().join("fail.vcd");
    let o = CosimOptions {
        trace: Some(vcd.clone()),
        check_expected: false,
        ..opts()
    };
    let report = cosim::cosim_file(&d, &RtlOptions::default(), &path, &o, false).unwrap();
    assert!(!report.ok());
    let text = std::fs::read_to_string(&vcd).unwrap();
    assert!(
        text.contains("$enddefinitions")
            && rtl::registers(&d.graph)
                .iter()
                .any(|r| d.graph.nodes[r.1].name == "d" && text.contains(&r.0)),
        "a VCD of the design"
    );
}

#[test]
fn every_targets_schedule_and_the_fewest_stages_match_the_model() {
    use schlick_rtl::datapath::graph::Pipeline;
    use schlick_rtl::eda::target::Target;
    let mut schedules: Vec<(Target, Pipeline)> =
        Target::ALL.iter().map(|&t| (t, Pipeline::Auto)).collect();
    schedules.push((Target::Hx8k, Pipeline::Min));
    schedules.push((Target::Ecp5, Pipeline::Clock { khz: 50_000 }));
    for (bits, form) in [(8, Form::Printed), (16, Form::Integral)] {
        let base = dp(bits, form);
        for &(target, pipeline) in &schedules {
            let d = Datapath::new(&base.config.clone().scheduled(target, pipeline)).unwrap();
            let mut inputs = contract::hard_cases(&d);
            inputs.extend(contract::random_inputs(&d, 2000, 7));
            let sim = if target == Target::Gates {
                Simulator::Icarus
            } else {
                Simulator::Verilator
            };
            let o = CosimOptions {
                simulator: sim,
                ..opts()
            };
            let report = run(&d, &RtlOptions::default(), &inputs, &o);
            assert_all_pass(
                &d,
                &report,
                &format!(
                    "W={bits} {form:?} {} {}",
                    target.name(),
                    pipeline.describe()
                ),
            );
            // Every register of the schedule has its column: the checks cover them all.
            assert_eq!(
                vectors::columns(&d).len(),
                3 + rtl::registers(&d.graph).len()
            );
        }
    }
}
