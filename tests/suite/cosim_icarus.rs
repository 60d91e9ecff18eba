//! Icarus Verilog, the second and independent simulator, on a small set of the same vectors.

use crate::common;

use common::dp;

use schlick_rtl::math::reference::Form;
use schlick_rtl::rtl::RtlOptions;
use schlick_rtl::verify::contract;
use schlick_rtl::verify::cosim::{self, CosimOptions, Simulator};
use schlick_rtl::verify::vectors::{self, Selection};
use std::path::PathBuf;

fn icarus() -> CosimOptions {
    CosimOptions {
        simulator: Simulator::Icarus,
        build_dir: PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("build/cosim"),
        ..CosimOptions::default()
    }
}

#[test]
fn icarus_passes_hard_cases_and_an_exhaustive_slice() {
    for (w, form) in [
        (6, Form::Printed),
        (8, Form::Integral),
        (16, Form::Printed),
        (32, Form::Integral),
    ] {
        let d = dp(w, form);
        let mut inputs = contract::hard_cases(&d);
        inputs.truncate(4000);
        if w <= 8 {
            inputs
                .extend(vectors::inputs(&d, &Selection::Exhaustive { ns: vec![1, 1023] }).unwrap());
        }
        let report =
            cosim::cosim_inputs(&d, &RtlOptions::default(), &inputs, &icarus(), false).unwrap();
        assert!(report.ok(), "W={w} {form:?}: {}", report.lines.join("\n"));
        assert_eq!(report.lines.last().unwrap(), &report.summary());
    }
}

#[test]
fn icarus_and_verilator_agree_on_outputs() {
    let d = dp(12, Form::Integral);
    let inputs = contract::random_inputs(&d, 2000, 9);
    let a =
        cosim::simulate_outputs(&d, &RtlOptions::default(), &inputs, Simulator::Icarus).unwrap();
    let b =
        cosim::simulate_outputs(&d, &RtlOptions::default(), &inputs, Simulator::Verilator).unwrap();
    assert_eq!(a, b);
}
