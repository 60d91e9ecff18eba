//! The pipelined and the naive divide in each float output format (issue 24): their Verilog
//! co-simulated bit for bit against the model in both simulators, the co-simulation failing
//! on a corrupted output, lint clean under `verilator -Wall`, and the sweep's choice of the
//! divides a unit is compared with.

use crate::common;

use schlick_rtl::datapath::output::{OutputFormat, Reciprocal};
use schlick_rtl::datapath::{Config, Datapath, Signal};
use schlick_rtl::math::reference::Form;
use schlick_rtl::sweep::baseline_sim::{self, Simulator};
use schlick_rtl::sweep::baselines::{self, Baseline};
use schlick_rtl::sweep::{self, DesignKind, UnitChoice};

const PIPELINED: DesignKind = DesignKind::Baseline(Baseline::PipelinedDivide);
const NAIVE: DesignKind = DesignKind::Baseline(Baseline::NaiveDivide);
use schlick_rtl::verify::contract::{self, Input};

const DIVIDES: [Baseline; 2] = [Baseline::PipelinedDivide, Baseline::NaiveDivide];

const FLOATS: [OutputFormat; 3] = [
    OutputFormat::Float,
    OutputFormat::Binary16,
    OutputFormat::Binary32,
];

fn float_dp(bits: u32, form: Form, output: OutputFormat) -> Datapath {
    let config = Config::new(bits, form)
        .unwrap()
        .with_unit(Reciprocal::Newton, output);
    Datapath::new(&config).unwrap()
}

/// Hard cases, random inputs and the smallest outputs (binary16's subnormals).
fn inputs(d: &Datapath, seed: u64) -> Vec<Input> {
    let w = d.config.bits;
    let mut inputs = contract::hard_cases(d);
    inputs.extend(contract::random_inputs(d, 2000, seed));
    inputs.extend((0..=8).map(|c| Input {
        c,
        n: u64::from(d.config.n_max),
        coef: 1,
    }));
    inputs.push(Input {
        c: 1 << w,
        n: 1,
        coef: (1u64 << d.coef.width()) - 1,
    });
    inputs
}

#[test]
fn float_divides_cosimulate_bit_exactly() {
    for (sim, tool) in [
        (Simulator::Verilator, "verilator"),
        (Simulator::Icarus, "iverilog"),
    ] {
        if common::skip_without(&[tool], "float pipelined-divide co-simulation") {
            continue;
        }
        let widths: &[u32] = if sim == Simulator::Verilator {
            &[6, 10]
        } else {
            &[8]
        };
        for &w in widths {
            for (output, divide) in FLOATS.into_iter().flat_map(|o| DIVIDES.map(|d| (o, d))) {
                // The naive divide shares the model and the rounding: one width each.
                if divide == Baseline::NaiveDivide && w == 6 {
                    continue;
                }
                let d = float_dp(w, Form::Integral, output);
                let inputs = inputs(&d, u64::from(w));
                let dir = tempfile::tempdir().unwrap();
                let r = baseline_sim::run(&d, divide, &inputs, sim, dir.path()).unwrap();
                assert_eq!(
                    (r.passed, r.failed),
                    (inputs.len() as u64, 0),
                    "{sim:?} W={w} {output:?} {divide:?}: {}",
                    r.log
                );
            }
        }
    }
}

#[test]
fn float_baseline_cosimulation_catches_a_wrong_output() {
    if common::skip_without(&["verilator"], "float baseline co-simulation") {
        return;
    }
    let d = float_dp(8, Form::Printed, OutputFormat::Binary16);
    let inputs = contract::random_inputs(&d, 400, 9);
    for divide in DIVIDES {
        let eval = baselines::evaluator(&d, divide);
        let mut expected: Vec<u128> = inputs.iter().map(|&i| eval(&d, i)[Signal::Out]).collect();
        // One rounding the other way: the last fraction bit.
        expected[211] ^= 1;
        let dir = tempfile::tempdir().unwrap();
        let r = baseline_sim::run_with_outputs(
            &d,
            divide,
            &inputs,
            &expected,
            Simulator::Verilator,
            dir.path(),
        )
        .unwrap();
        assert_eq!((r.passed, r.failed), (399, 1), "{divide:?}: {}", r.log);
        assert!(r.log.contains("MISMATCH at vector 211"), "{}", r.log);
    }
}

#[test]
fn float_divides_lint_clean_under_verilator_wall() {
    if common::skip_without(&["verilator"], "Verilator lint") {
        return;
    }
    for form in [Form::Integral, Form::Printed] {
        for w in [6, 8, 12, 16] {
            for (output, divide) in FLOATS.into_iter().flat_map(|o| DIVIDES.map(|d| (o, d))) {
                let d = float_dp(w, form, output);
                let design = baselines::design(&d, divide);
                let dir = tempfile::tempdir().unwrap();
                let files = design.write_to(dir.path()).unwrap();
                let out = schlick_rtl::eda::tools::tool_command("verilator")
                    .args(["--lint-only", "-Wall", "--top-module", &design.top])
                    .args(&files)
                    .output()
                    .unwrap();
                let text = String::from_utf8_lossy(&out.stderr);
                assert!(
                    out.status.success() && !text.contains("%Warning"),
                    "W={w} {form:?} {output:?} {divide:?}: {text}"
                );
            }
        }
    }
}

#[test]
fn each_output_format_gets_its_own_divides() {
    let fixed = common::dp(10, Form::Integral);
    for output in OutputFormat::ALL {
        let choice = UnitChoice {
            output,
            ..UnitChoice::default()
        };
        assert_eq!(sweep::design_choice(choice, PIPELINED), (None, output));
        assert_eq!(sweep::design_choice(choice, NAIVE), (None, output));
        let square = DesignKind::Baseline(Baseline::NaiveSquare);
        assert_eq!(
            sweep::design_choice(choice, square),
            (None, OutputFormat::Fixed)
        );
    }
    for output in FLOATS {
        let d = float_dp(10, Form::Integral, output);
        let p = match d.encoding {
            schlick_rtl::datapath::output::Encoding::Float(l) => l.frac_bits,
            _ => unreachable!(),
        };
        // The square, products, two normalization stages, p + 2 quotient bits, the rounding.
        assert_eq!(sweep::design_latency(&d, PIPELINED), p + 7);
        // The naive divide keeps its two registered stages.
        assert_eq!(sweep::design_latency(&d, NAIVE), 2);
        for divide in [PIPELINED, NAIVE] {
            assert_ne!(
                sweep::design_source(&d, divide).digest(),
                sweep::design_source(&fixed, divide).digest(),
                "{divide:?}"
            );
        }
    }
}
