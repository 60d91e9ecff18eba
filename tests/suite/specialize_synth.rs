//! The single-exponent design (issue 5) has no general n multiplier and is smaller in Yosys
//! than the general unit at the same width.

use crate::common;

use schlick_rtl::datapath::{Config, Datapath};

use schlick_rtl::eda::synth::{self, Design, SynthOptions};
use schlick_rtl::math::reference::Form;
use schlick_rtl::rtl::{CoefMode, RtlOptions, generate};

fn luts(dp: &Datapath, options: &RtlOptions, dir: &std::path::Path) -> u64 {
    let rtl = generate(dp, options);
    let design = Design {
        top: rtl.top,
        files: rtl.files,
    };
    let report = synth::synthesize(
        &design,
        dir,
        &SynthOptions {
            place_and_route: false,
            ..SynthOptions::default()
        },
    )
    .expect("yosys runs");
    report.unit.luts
}

#[test]
fn single_exponent_design_is_smaller_than_the_general_unit() {
    if common::skip_without(&["yosys"], "specialization synthesis test") {
        return;
    }
    let dp = Datapath::new(&Config::new(8, Form::Integral).unwrap()).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let general = luts(&dp, &RtlOptions::default(), &tmp.path().join("general"));
    let single = RtlOptions {
        coef: CoefMode::Input,
        constant_n: Some(200),
        normalize: true,
        ..RtlOptions::default()
    };
    let verilog = generate(&dp, &single)
        .files
        .into_iter()
        .find(|(name, _)| name == "schlick_unit.v")
        .expect("top module file")
        .1;
    let has_input = |name: &str| {
        verilog
            .lines()
            .any(|l| l.trim_start().starts_with("input") && l.contains(name))
    };
    assert!(has_input("c_in") && has_input("coef_in"));
    assert!(
        !has_input("n_in"),
        "no n port: the multiplier is shift-and-add terms"
    );
    let specialized = luts(&dp, &single, &tmp.path().join("single"));
    eprintln!("W=8 LUTs: general {general}, n = 200 constant {specialized}");
    assert!(specialized < general, "{specialized} ≥ {general}");
}
