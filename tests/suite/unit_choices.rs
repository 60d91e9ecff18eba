//! Every reciprocal method × output format (docs/math.md §8): the exhaustive contract at small
//! widths, the IEEE layouts read as the hardware's users read them, the checks failing on a
//! corrupted float output, and the RTL equal to the model in both simulators.

use crate::common;

use common::skip_without;
use schlick_rtl::datapath::Signal;
use schlick_rtl::datapath::output::{OutputFormat, Reciprocal};
use schlick_rtl::datapath::{Config, Datapath};
use schlick_rtl::datapath::{evaluate, model::Trace};
use schlick_rtl::math::reference::Form;
use schlick_rtl::rtl::RtlOptions;
use schlick_rtl::verify::contract::{self, Input};
use schlick_rtl::verify::cosim::{self, CosimOptions, Simulator};
use schlick_rtl::verify::energy;
use schlick_rtl::verify::vectors::{self, Selection};
use std::path::PathBuf;

fn unit(bits: u32, reciprocal: Reciprocal, output: OutputFormat) -> Result<Datapath, String> {
    let config = Config::new(bits, Form::Integral)
        .unwrap()
        .with_unit(reciprocal, output);
    Datapath::new(&config).map_err(|e| e.to_string())
}

/// Every combination that builds at `bits`; the refused ones (a table alone, a multipartite
/// table or a polynomial beyond their table limits) name `--reciprocal`.
fn built(bits: u32) -> Vec<Datapath> {
    let mut out = Vec::new();
    for r in Reciprocal::ALL {
        for o in OutputFormat::ALL {
            match unit(bits, r, o) {
                Ok(dp) => out.push(dp),
                Err(e) => {
                    assert!(
                        matches!(
                            r,
                            Reciprocal::Table | Reciprocal::Multipartite | Reciprocal::Poly
                        ),
                        "{} {}: {e}",
                        r.name(),
                        o.name()
                    );
                    assert!(e.contains("--reciprocal"), "{e}");
                }
            }
        }
    }
    out
}

#[test]
fn every_method_and_format_is_faithful_exhaustively_at_small_widths() {
    for bits in [6, 8, 10] {
        let units = built(bits);
        // Newton, digit, multipartite and poly build with every format at these widths; a
        // table alone with some float formats.
        assert!(units.len() >= 17, "W={bits}: {} built", units.len());
        for dp in units {
            let report = contract::check_exhaustive(&dp, &contract::Model);
            let cfg = &dp.config;
            assert!(
                report.passed,
                "W={bits} {} {}: {:?}",
                cfg.reciprocal.name(),
                cfg.output.name(),
                report.errors
            );
            assert!(report.errors.inputs > 0);
            assert!(
                report.errors.max_ulps <= report.bound_ulps
                    && report.bound_ulps == dp.error_bound_ulps(),
                "W={bits} {} {}: max {} > bound {}",
                cfg.reciprocal.name(),
                cfg.output.name(),
                report.errors.max_ulps,
                report.bound_ulps
            );
        }
    }
}

#[test]
fn the_bound_holds_at_the_worst_float_point_the_first_order_budget_missed() {
    // docs/math.md §8: digit/float at W = 16, c = 0x40a7, n = 874 with the unit's coefficient,
    // where x/2^E = 1.9946 doubles the relative terms (0.6856 ulp against a budget of 0.6797).
    let dp = unit(16, Reciprocal::Digit, OutputFormat::Float).unwrap();
    let n = 874u64 << dp.config.n_frac;
    let coef = energy::unit_coefficient(&dp, n).unit.raw;
    let input = Input { c: 0x40a7, n, coef };
    let x = contract::exact_output(&dp, input);
    let binade = x / x.log2().floor().exp2();
    assert!(binade > 1.99, "x/2^E = {binade}");
    let err = contract::error_ulps(&dp, input, &evaluate(&dp, input.c, n, coef));
    let bound = dp.error_bound_ulps();
    assert!(err <= bound, "error {err} > bound {bound}");
    assert!(
        dp.budget.total_ulps < err,
        "the first-order budget {} is not below the error {err}",
        dp.budget.total_ulps
    );
    assert!(bound < 1.0, "the bound still proves faithfulness: {bound}");
}

#[test]
fn the_bound_proves_faithfulness_and_is_the_first_order_budget_in_fixed_point() {
    for dp in built(12) {
        let (bound, budget) = (dp.error_bound_ulps(), dp.budget.total_ulps);
        let what = format!(
            "{} {}",
            dp.config.reciprocal.name(),
            dp.config.output.name()
        );
        assert!(bound < 1.0, "{what}: {bound}");
        if !dp.config.output.is_float() {
            // Only the second order of d's rounding (1/(1 − d_rel) on two terms) is added.
            assert!(
                bound >= budget && bound - budget < 1e-4,
                "{what}: {bound} {budget}"
            );
        } else if dp.config.reciprocal != Reciprocal::Table {
            // 2·(the relative terms) + 1/2, the relative terms composed exactly. (A table
            // alone is bounded by its own error, below the budget's m-truncation term.)
            assert!(bound >= 2.0 * budget - 0.5, "{what}: {bound} {budget}");
        }
    }
}

/// An input where the model's output is within `slack` ulp of exact, with the code one step
/// to the other side of exact (same binade): that code is faithful but `1 − error` ulp off.
fn near_exact_input(dp: &Datapath, slack: f64) -> (Input, u64) {
    let nf = dp.config.n_frac;
    for n_int in dp.config.n_min..=dp.config.n_max {
        let n = (n_int as u64) << nf;
        let coef = energy::unit_coefficient(dp, n).unit.raw;
        for c in 1..=(1u64 << dp.config.bits) {
            let input = Input { c, n, coef };
            let out = evaluate(dp, c, n, coef)[Signal::Out] as u64;
            let x = contract::exact_output(dp, input);
            let err = dp.encoding.error_units(out as u128, x);
            if err == 0.0 || err >= slack {
                continue;
            }
            let other = if dp.encoding.decode(out as u128) < x {
                out + 1
            } else {
                out - 1
            };
            let moved = dp.encoding.error_units(other as u128, x);
            if dp.encoding.faithful(moved) && moved > 1.0 - slack {
                return (input, other);
            }
        }
    }
    panic!("no output within {slack} ulp of exact");
}

#[test]
fn check_fails_on_a_faithful_output_beyond_the_printed_bound() {
    for output in [
        OutputFormat::Fixed,
        OutputFormat::Float,
        OutputFormat::Binary16,
    ] {
        let dp = unit(8, Reciprocal::Newton, output).unwrap();
        let bound = dp.error_bound_ulps();
        let (bad, code) = near_exact_input(&dp, (1.0 - bound) / 2.0);
        let corrupted = |dp: &Datapath, input: Input| -> Trace {
            let mut t = evaluate(dp, input.c, input.n, input.coef);
            if input == bad {
                t[Signal::Out] = code as u128;
            }
            t
        };
        let honest = contract::check_exhaustive(&dp, &contract::Model);
        assert!(honest.passed, "{}: {:?}", output.name(), honest.errors);
        let report = contract::check_exhaustive(&dp, &corrupted);
        let e = &report.errors;
        assert_eq!(e.failures, 0, "{}: still faithful", output.name());
        assert!(
            e.max_ulps > bound && e.max_ulps <= 1.0,
            "{}: {e:?}",
            output.name()
        );
        assert_eq!(e.worst.unwrap().input, bad);
        assert!(
            !report.passed,
            "{}: beyond the bound {bound}",
            output.name()
        );
    }
}

#[test]
fn every_method_and_format_is_faithful_on_hard_cases_and_random_inputs_above_16_bits() {
    for bits in [20, 24, 32] {
        for dp in built(bits) {
            let report = contract::check_random(&dp, 100_000, 7, &contract::model_eval);
            let cfg = &dp.config;
            assert!(
                report.passed && report.errors.inputs > 100_000,
                "W={bits} {} {}: {:?}",
                cfg.reciprocal.name(),
                cfg.output.name(),
                report.errors
            );
        }
    }
}

#[test]
fn ieee_outputs_decode_as_the_standard_types() {
    let dp = unit(12, Reciprocal::Newton, OutputFormat::Binary32).unwrap();
    let coef = 1u64 << dp.coef.frac_bits;
    for c in (0..=(1u64 << 12)).step_by(37) {
        for n in [1u64, 7, 300, 1023] {
            let raw = evaluate(&dp, c, n, coef * 3)[Signal::Out];
            assert!(raw < 1 << 31, "sign bit clear");
            assert_eq!(
                f64::from(f32::from_bits(raw as u32)),
                dp.encoding.decode(raw)
            );
        }
    }
    // binary16 below its smallest normal 2^-14: subnormal codes, and zero only for c = 0.
    let dp = unit(12, Reciprocal::Digit, OutputFormat::Binary16).unwrap();
    let small = evaluate(&dp, 3, 1023, 1u64 << dp.coef.frac_bits)[Signal::Out];
    assert!(small < 0x0400, "subnormal: {small:#x}");
    assert_eq!(
        evaluate(&dp, 0, 5, 1u64 << dp.coef.frac_bits)[Signal::Out],
        0
    );
}

#[test]
fn contract_fails_on_a_float_two_ulps_off() {
    let dp = unit(8, Reciprocal::Newton, OutputFormat::Float).unwrap();
    let corrupted = |dp: &Datapath, input: Input| -> Trace {
        let mut t = evaluate(dp, input.c, input.n, input.coef);
        if input.c == 200 && t[Signal::Out] != 0 {
            t[Signal::Out] += 2;
        }
        t
    };
    let report = contract::check_exhaustive(&dp, &corrupted);
    assert!(!report.passed);
    assert!(report.errors.failures > 0);
}

#[test]
fn rtl_equals_the_model_for_every_method_and_format() {
    if skip_without(&["verilator", "iverilog"], "unit-choice co-simulation") {
        return;
    }
    let options = |simulator| CosimOptions {
        simulator,
        build_dir: PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("build/cosim"),
        ..CosimOptions::default()
    };
    for dp in built(8) {
        let mut inputs = contract::hard_cases(&dp);
        inputs.extend(vectors::inputs(&dp, &Selection::Exhaustive { ns: vec![2, 1023] }).unwrap());
        let what = format!(
            "{} {}",
            dp.config.reciprocal.name(),
            dp.config.output.name()
        );
        for sim in [Simulator::Verilator, Simulator::Icarus] {
            let report =
                cosim::cosim_inputs(&dp, &RtlOptions::default(), &inputs, &options(sim), false)
                    .unwrap();
            assert!(report.ok(), "{what} {sim:?}: {}", report.lines.join("\n"));
        }
    }
}

#[test]
fn thin_tiles_in_luts_keep_the_model_on_a_dsp_target() {
    if skip_without(&["verilator"], "thin-tile co-simulation") {
        return;
    }
    let options = CosimOptions {
        simulator: Simulator::Verilator,
        build_dir: PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("build/cosim"),
        ..CosimOptions::default()
    };
    for reciprocal in [Reciprocal::Newton, Reciprocal::Digit] {
        let config = Config::new(16, Form::Integral)
            .unwrap()
            .scheduled(schlick_rtl::eda::target::Target::Ecp5, Default::default())
            .with_unit(reciprocal, OutputFormat::Float);
        let dp = Datapath::new(&config).unwrap();
        // Some tile is built from LUTs (no product node), and the design still equals the
        // model at every register.
        assert!(dp.graph.nodes.iter().any(|n| n.name.contains("_row1")));
        let mut inputs = contract::hard_cases(&dp);
        inputs.extend(contract::random_inputs(&dp, 3000, 5));
        let report =
            cosim::cosim_inputs(&dp, &RtlOptions::default(), &inputs, &options, false).unwrap();
        assert!(report.ok(), "{reciprocal:?}: {}", report.lines.join("\n"));
    }
}

#[test]
fn vectors_of_a_float_unit_name_their_choices_and_check_back() {
    let dp = unit(8, Reciprocal::Digit, OutputFormat::Binary16).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("v.txt");
    let inputs = contract::hard_cases(&dp);
    vectors::write_file(&dp, &inputs, &path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("# schlick-rtl-vectors v3"));
    assert!(
        text.lines()
            .next()
            .unwrap()
            .contains("reciprocal=digit output=binary16")
    );
    let (_, back) = vectors::check_file(&path).unwrap();
    assert_eq!(back.hash, dp.hash);
    // The default unit's hash leaves the choices out.
    let default = unit(8, Reciprocal::Newton, OutputFormat::Fixed).unwrap();
    let plain = Datapath::new(&Config::new(8, Form::Integral).unwrap()).unwrap();
    assert_eq!(default.hash, plain.hash);
    assert_ne!(dp.hash, default.hash);
}

#[test]
fn bad_choices_get_one_line_naming_the_flag_and_exit_2() {
    for (args, flag) in [
        (vec!["--output", "fp8"], "--output"),
        (vec!["--reciprocal", "srt"], "--reciprocal"),
        // A table alone cannot be faithful in fixed point: refused, not built wrong.
        (vec!["--reciprocal", "table"], "--reciprocal"),
    ] {
        let out = common::bin()
            .args(["eval", "--bits", "12", "--c", "0.5", "--n", "3"])
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(flag), "{err}");
    }
}

#[test]
fn scene_rtl_images_equal_the_model_images_in_float_formats() {
    if skip_without(&["verilator"], "float scene renders") {
        return;
    }
    let single = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/single.toml"),
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    // The scene as it is, with the choices in its [unit] table, and with normalization off
    // (no coefficient multiplier in the hardware).
    let scenes = [
        single.replace(
            "form = \"integral\"",
            "form = \"integral\"\nreciprocal = \"digit\"\noutput = \"float\"",
        ),
        single
            .replace(
                "form = \"integral\"",
                "form = \"integral\"\nreciprocal = \"table\"\noutput = \"binary16\"",
            )
            .replace("normalization = true", "normalization = false"),
    ];
    for (i, text) in scenes.iter().enumerate() {
        let scene = dir.path().join(format!("s{i}.toml"));
        std::fs::write(&scene, text).unwrap();
        let out = dir.path().join(format!("out{i}"));
        let status = common::bin()
            .args(["render", "--bits", "8", "--size", "48x36", "--out"])
            .arg(&out)
            .arg(&scene)
            .output()
            .unwrap();
        assert!(
            status.status.success(),
            "{}",
            String::from_utf8_lossy(&status.stderr)
        );
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        let width = &summary["widths"][0];
        assert_eq!(width["rtl"]["vector_mismatches"], 0, "{width}");
        assert_eq!(width["rtl"]["png_identical"], true, "{width}");
        assert!(
            width["vector_max_error_ulps"].as_f64().unwrap() < 1.0,
            "{width}"
        );
    }
}
