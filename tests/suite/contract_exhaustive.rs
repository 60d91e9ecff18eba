//! The accuracy contract (docs/math.md §4) and the energy requirement (docs/math.md §5), exhaustively at
//! widths up to 16: every c code × every integer n in 1..=1023, each n with the unit's
//! coefficient. Run at release speed (`cargo test --release`).

use schlick_rtl::datapath::{Config, Datapath};
use schlick_rtl::math::reference::Form;
use schlick_rtl::verify::contract::{self, CheckReport};

fn exhaustive(bits: u32, form: Form) -> CheckReport {
    let dp = Datapath::new(&Config::new(bits, form).unwrap()).unwrap();
    let report = contract::check_exhaustive(&dp, &contract::Model);
    assert_eq!(report.errors.inputs, ((1u64 << bits) + 1) * 1023);
    assert_eq!(
        report.errors.failures, 0,
        "W={bits} {form:?}: {:?}",
        report.errors.worst
    );
    assert!(report.errors.max_ulps <= 1.0);
    assert!(
        report.errors.max_ulps <= dp.budget.total_ulps,
        "the budget bounds the error"
    );
    assert_eq!(
        report.errors.saturated, 0,
        "the range analysis leaves no room to saturate"
    );
    let energy = report.energy.expect("exhaustive mode measures energy");
    assert!(energy.conserves && energy.unit_rho_max.0 <= 1.0);
    assert!(report.passed);
    report
}

#[test]
fn w6_both_forms() {
    exhaustive(6, Form::Integral);
    exhaustive(6, Form::Printed);
}

#[test]
fn w8_both_forms() {
    exhaustive(8, Form::Integral);
    exhaustive(8, Form::Printed);
}

#[test]
fn w11_integral() {
    exhaustive(11, Form::Integral);
}

#[test]
fn w12_both_forms_lose_at_most_1e3_of_energy() {
    for form in [Form::Integral, Form::Printed] {
        let report = exhaustive(12, form);
        let energy = report.energy.unwrap();
        assert!(
            1.0 - energy.unit_rho_min.0 <= 1e-3,
            "{form:?}: {:?}",
            energy.unit_rho_min
        );
    }
}

#[test]
fn w16_integral_full_contract() {
    let report = exhaustive(16, Form::Integral);
    let energy = report.energy.unwrap();
    assert!(1.0 - energy.unit_rho_min.0 <= 1e-3);
}

#[test]
fn w16_printed_full_contract() {
    exhaustive(16, Form::Printed);
}

#[test]
fn random_above_16_with_hard_cases() {
    for bits in [20u32, 24, 28, 32] {
        for form in [Form::Integral, Form::Printed] {
            let dp = Datapath::new(&Config::new(bits, form).unwrap()).unwrap();
            let report = contract::check_random(&dp, 200_000, bits as u64, &contract::model_eval);
            assert_eq!(
                report.errors.failures, 0,
                "W={bits} {form:?}: {:?}",
                report.errors.worst
            );
            assert!(report.errors.inputs > 200_000);
        }
    }
}

#[test]
fn ten_million_random_inputs_at_w32() {
    // docs/math.md §4 above W = 16: at least 10⁷ random inputs plus all the hard cases.
    let dp = Datapath::new(&Config::new(32, Form::Integral).unwrap()).unwrap();
    let report = contract::check_random(&dp, 10_000_000, 7, &contract::model_eval);
    assert!(report.errors.inputs >= 10_000_000);
    assert_eq!(report.errors.failures, 0, "{:?}", report.errors.worst);
    assert!(report.passed);
}
