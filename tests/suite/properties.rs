//! Properties over random inputs (proptest).

use proptest::prelude::*;
use schlick_rtl::datapath::Signal;
use schlick_rtl::datapath::evaluate;
use schlick_rtl::datapath::{Config, Datapath, MAX_BITS, MIN_BITS};
use schlick_rtl::math::reference::{self, Form};
use schlick_rtl::verify::contract::{Input, error_ulps};
use schlick_rtl::verify::energy;
use std::sync::OnceLock;

/// Datapaths for every width and form, built once.
fn datapath(bits: u32, form: Form) -> &'static Datapath {
    static ALL: OnceLock<Vec<Datapath>> = OnceLock::new();
    let all = ALL.get_or_init(|| {
        [Form::Integral, Form::Printed]
            .into_iter()
            .flat_map(|form| {
                (MIN_BITS..=MAX_BITS)
                    .map(move |w| Datapath::new(&Config::new(w, form).unwrap()).unwrap())
            })
            .collect()
    });
    let offset = if form == Form::Integral {
        0
    } else {
        (MAX_BITS - MIN_BITS + 1) as usize
    };
    &all[offset + (bits - MIN_BITS) as usize]
}

fn form() -> impl Strategy<Value = Form> {
    prop_oneof![Just(Form::Integral), Just(Form::Printed)]
}

/// (datapath, c code, n, coef code) with every field uniform over its legal range.
fn legal_input() -> impl Strategy<Value = (&'static Datapath, Input)> {
    (MIN_BITS..=MAX_BITS, form()).prop_flat_map(|(w, form)| {
        let dp = datapath(w, form);
        (
            Just(dp),
            0..=(1u64 << w),
            1..=1023u64,
            0..=dp.coef.max_raw() as u64,
        )
            .prop_map(|(dp, c, n, coef)| (dp, Input { c, n, coef }))
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    #[test]
    fn model_is_within_one_ulp_of_exact((dp, input) in legal_input()) {
        let t = evaluate(dp, input.c, input.n, input.coef);
        prop_assert!(error_ulps(dp, input, &t) <= 1.0);
    }

    #[test]
    fn outputs_never_wrap((dp, input) in legal_input()) {
        // More coefficient never gives less output: a wrap-around would.
        let t = evaluate(dp, input.c, input.n, input.coef);
        let more = evaluate(dp, input.c, input.n, dp.coef.max_raw() as u64);
        prop_assert!(t[Signal::Out] <= more[Signal::Out]);
        prop_assert!(more[Signal::Out] <= dp.out.max_raw());
        // Every node's result fits its format before the hardware drops its top bits: the
        // range analysis holds and nothing wraps.
        let natural = schlick_rtl::datapath::model::Plan::compile_natural(&dp.graph);
        for coef in [input.coef, dp.coef.max_raw() as u64] {
            let bad = schlick_rtl::datapath::model::overflows(&dp.graph, &natural, input.c, input.n, coef);
            prop_assert!(bad.is_empty(), "{:?} overflow", bad.iter().map(|&i| &dp.graph.nodes[i].name).collect::<Vec<_>>());
        }
    }

    #[test]
    fn exact_lobe_is_monotone_in_c(form in form(), n in 1.0f64..1023.0, a in 0.0f64..=1.0, b in 0.0f64..=1.0) {
        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
        prop_assert!(reference::lobe(form, lo, n) <= reference::lobe(form, hi, n));
    }

    #[test]
    fn model_is_monotone_in_c((dp, input) in legal_input(), step in 1u64..64) {
        let hi = (input.c + step).min(1u64 << dp.config.bits);
        let a = evaluate(dp, input.c, input.n, input.coef);
        let b = evaluate(dp, hi, input.n, input.coef);
        prop_assert!(a[Signal::Out] <= b[Signal::Out], "out({}) = {} > out({hi}) = {}", input.c, a[Signal::Out], b[Signal::Out]);
        prop_assert!(a[Signal::F] <= b[Signal::F]);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn unit_coefficient_never_gains_energy(w in 6u32..=14, form in form(), n in 1u64..=1023) {
        let dp = datapath(w, form);
        let uc = energy::unit_coefficient(dp, n);
        prop_assert!(uc.unit.rho_q <= 1.0);
        prop_assert!(energy::rho_q(dp, n, uc.unit.raw) <= 1.0);
    }
}
