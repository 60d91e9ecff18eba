//! The multipartite and polynomial reciprocals (docs/math.md §8): faithful over every input at
//! W = 12 with every output format where they build (one line naming `--reciprocal` where they
//! do not), equal to the RTL in co-simulation, and the reciprocal alone (`synth --design
//! reciprocal`) faithful over every m at 16 bits for every method that builds there.

use crate::common;

use common::skip_without;
use schlick_rtl::datapath::output::{OutputFormat, Reciprocal};
use schlick_rtl::datapath::{Config, Datapath, Signal, evaluate};
use schlick_rtl::math::reference::Form;
use schlick_rtl::rtl::RtlOptions;
use schlick_rtl::verify::contract;
use schlick_rtl::verify::cosim::{self, CosimOptions, Simulator};
use schlick_rtl::verify::vectors::{self, Selection};
use std::path::PathBuf;

const METHODS: [Reciprocal; 2] = [Reciprocal::Multipartite, Reciprocal::Poly];

fn config(bits: u32, reciprocal: Reciprocal, output: OutputFormat) -> Config {
    Config::new(bits, Form::Integral)
        .unwrap()
        .with_unit(reciprocal, output)
}

/// Degree 1 and 2 for `poly`, the one multipartite table.
fn configs(bits: u32) -> Vec<(String, Config)> {
    let mut out = Vec::new();
    for output in OutputFormat::ALL {
        for method in METHODS {
            let mut c = config(bits, method, output);
            if method == Reciprocal::Poly {
                let mut linear = c.clone();
                linear.overrides.set("poly_degree=1").unwrap();
                out.push((format!("poly1 {}", output.name()), linear));
                c.overrides.set("poly_degree=2").unwrap();
            }
            out.push((format!("{} {}", method.name(), output.name()), c));
        }
    }
    out
}

/// Exhaustive contract at W = 12 for every method × format (degree 1 and 2), the bound the
/// check prints being the one it enforces. W = 16 takes 10 s to a minute per configuration:
/// `schlick-rtl check --bits 16 --exhaustive --reciprocal poly --output float` (docs/sweep.md).
#[test]
fn faithful_exhaustively_at_12_bits_with_every_format() {
    let mut refused = Vec::new();
    for (what, cfg) in configs(12) {
        let dp = match Datapath::new(&cfg) {
            Ok(dp) => dp,
            Err(e) => {
                assert_eq!(e.field, "--reciprocal", "{what}: {e}");
                refused.push(what);
                continue;
            }
        };
        let report = contract::check_exhaustive(&dp, &contract::Model);
        assert!(report.passed, "{what}: {:?}", report.errors);
        assert!(report.errors.inputs > 4_000_000, "{what}");
        assert!(
            report.errors.max_ulps <= report.bound_ulps
                && report.bound_ulps == dp.error_bound_ulps(),
            "{what}: max {} bound {}",
            report.errors.max_ulps,
            report.bound_ulps
        );
    }
    // binary32's 2^-28 asks more than 2^16 TIV entries or 2^12 segments of a line.
    assert_eq!(refused, ["multipartite binary32", "poly1 binary32"]);
}

/// Where a method does not build, one line names `--reciprocal` and what is legal.
#[test]
fn refusals_name_the_flag_and_why() {
    let bin = env!("CARGO_BIN_EXE_schlick-rtl");
    let out = std::process::Command::new(bin)
        .args([
            "check",
            "--bits",
            "16",
            "--reciprocal",
            "multipartite",
            "--output",
            "fixed",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("invalid --reciprocal: multipartite (legal: ")
            && err.contains("needs an index of more than 16 bits"),
        "{err}"
    );
}

/// The RTL equals the model at every register, every c code for two exponents at W = 10 and
/// the hard cases, for every method × float and fixed format (the W = 12 exhaustive runs are
/// `schlick-rtl cosim --bits 12 --exhaustive --reciprocal poly --output float`, docs/sweep.md).
#[test]
fn rtl_equals_the_model() {
    if skip_without(&["verilator"], "multipartite/poly co-simulation") {
        return;
    }
    let options = CosimOptions {
        simulator: Simulator::Verilator,
        build_dir: PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("build/cosim"),
        ..CosimOptions::default()
    };
    for (what, cfg) in configs(10) {
        if cfg.output == OutputFormat::Binary32 {
            continue;
        }
        let dp = Datapath::new(&cfg).unwrap();
        let mut inputs = contract::hard_cases(&dp);
        inputs.extend(vectors::inputs(&dp, &Selection::Exhaustive { ns: vec![3, 1000] }).unwrap());
        let report =
            cosim::cosim_inputs(&dp, &RtlOptions::default(), &inputs, &options, false).unwrap();
        assert!(report.ok(), "{what}: {}", report.lines.join("\n"));
    }
}

/// The reciprocal alone at 16 bits: y (UQ1.16) within one ulp of 1/m for every m code, for
/// every method that builds there (a table alone does not: one line says so).
#[test]
fn the_reciprocal_alone_is_faithful_for_every_m() {
    for method in Reciprocal::ALL {
        let cfg = config(16, method, OutputFormat::Fixed).scheduled(
            schlick_rtl::datapath::target::Target::Ecp5,
            schlick_rtl::datapath::Pipeline::Auto,
        );
        let dp = match Datapath::reciprocal_for_target(&cfg) {
            Ok(dp) => dp,
            Err(e) => {
                assert_eq!(method, Reciprocal::Table, "{}: {e}", method.name());
                continue;
            }
        };
        let mut worst: f64 = 0.0;
        for x in 0..1u64 << 16 {
            let m = (1 << 16) | x;
            let y = evaluate(&dp, m, 0, 0)[Signal::Out] as f64 / 65536.0;
            let exact = 65536.0 / m as f64;
            worst = worst.max((y - exact).abs() * 65536.0);
        }
        assert!(worst < 1.0, "{}: {worst} ulp", method.name());
        // The measure is real: the rounding's half ulp shows.
        assert!(worst > 0.45, "{}: {worst} ulp", method.name());
    }
}
