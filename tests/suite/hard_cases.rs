//! The hard cases of docs/math.md §6, each a named test, at several widths and both forms.

use schlick_rtl::datapath::Signal;
use schlick_rtl::datapath::evaluate;
use schlick_rtl::datapath::{Config, Datapath};
use schlick_rtl::math::reference::{self, Form};
use schlick_rtl::verify::contract::{self, Input, error_ulps, table_boundary_codes};
use schlick_rtl::verify::energy::coef_code;

const FORMS: [Form; 2] = [Form::Integral, Form::Printed];
const WIDTHS: [u32; 6] = [6, 8, 12, 16, 24, 32];

fn datapaths() -> impl Iterator<Item = Datapath> {
    FORMS.into_iter().flat_map(|form| {
        WIDTHS
            .into_iter()
            .map(move |w| Datapath::new(&Config::new(w, form).unwrap()).unwrap())
    })
}

fn coef_for(dp: &Datapath, n: u64) -> u64 {
    coef_code(
        dp,
        reference::coef_exact(dp.config.form, dp.n.value(n as u128)),
    )
}

/// Asserts the contract at one input and returns the trace.
fn faithful(dp: &Datapath, c: u64, n: u64, coef: u64) -> schlick_rtl::datapath::model::Trace {
    let t = evaluate(dp, c, n, coef);
    let err = error_ulps(dp, Input { c, n, coef }, &t);
    assert!(
        err <= 1.0,
        "W={} {:?} c={c:#x} n={n} coef={coef}: {err} ulp",
        dp.config.bits,
        dp.config.form
    );
    t
}

const EXPONENTS: [u64; 5] = [1, 2, 3, 512, 1023];

#[test]
fn c_zero_gives_zero() {
    for dp in datapaths() {
        for n in EXPONENTS {
            let t = faithful(&dp, 0, n, dp.coef.max_raw() as u64);
            assert_eq!((t[Signal::S], t[Signal::Out]), (0, 0));
        }
    }
}

#[test]
fn c_one_gives_the_peak() {
    for dp in datapaths() {
        let one = 1u64 << dp.config.bits;
        for n in EXPONENTS {
            let t = faithful(&dp, one, n, coef_for(&dp, n));
            assert_eq!(t[Signal::U], 0, "u is exact at c = 1");
            let d = dp.d.value(t[Signal::D]);
            match dp.config.form {
                Form::Integral => assert_eq!(d, 1.5625),
                Form::Printed => assert_eq!(d, 0.25 * n as f64 + 1.25),
            }
        }
    }
}

#[test]
fn c_one_code_below_one() {
    for dp in datapaths() {
        let one = 1u64 << dp.config.bits;
        for n in EXPONENTS {
            let t = faithful(&dp, one - 1, n, coef_for(&dp, n));
            // u = 1 − (1 − h)² = 2h − h², exactly: 2^(W+1) − 1 at 2W fraction bits.
            assert_eq!(t[Signal::U], (2u128 << dp.config.bits) - 1);
        }
    }
}

#[test]
fn c_one_code_above_zero() {
    for dp in datapaths() {
        for n in EXPONENTS {
            let t = faithful(&dp, 1, n, dp.coef.max_raw() as u64);
            assert_eq!(t[Signal::S], 1, "s = h² exactly");
        }
    }
}

#[test]
fn n_one_two_and_n_max_over_every_code() {
    for form in FORMS {
        let dp = Datapath::new(&Config::new(12, form).unwrap()).unwrap();
        for n in [1u64, 2, 1023] {
            let stats = contract::check_codes(&dp, n, coef_for(&dp, n), &contract::model_eval);
            assert_eq!(stats.failures, 0, "{form:?} n={n}: {:?}", stats.worst);
        }
    }
}

#[test]
fn n_just_above_and_below_1_25_where_the_minimum_of_d_moves() {
    for form in FORMS {
        let mut config = Config::new(12, form).unwrap();
        config.n_frac = 6;
        let dp = Datapath::new(&config).unwrap();
        let one = 1u64 << 12;
        let at_125 = 80u64; // 1.25 · 2^6
        for n in [at_125 - 1, at_125, at_125 + 1] {
            let stats = contract::check_codes(&dp, n, coef_for(&dp, n), &contract::model_eval);
            assert_eq!(stats.failures, 0, "{form:?} n={n}/64: {:?}", stats.worst);
            // Where is d smallest over c? Below 1.25 at c = 0, above it at c = 1.
            let d0 = evaluate(&dp, 0, n, 0)[Signal::D];
            let d1 = evaluate(&dp, one, n, 0)[Signal::D];
            if n < at_125 {
                assert!(d0 < d1, "{form:?} n={n}/64");
            } else if n > at_125 {
                assert!(d1 < d0, "{form:?} n={n}/64");
            } else {
                assert_eq!(d0, d1);
            }
        }
    }
}

#[test]
fn d_at_its_minimum_and_maximum_fits_its_format() {
    for dp in datapaths() {
        let one = 1u64 << dp.config.bits;
        let n_max = dp.config.n_max as u64;
        // Largest d: the vertex c* = 0.625/n at n_max; scan its neighbourhood.
        let vertex = (0.625 / n_max as f64 * one as f64) as u64;
        let d_max = (vertex.saturating_sub(3)..=vertex + 3)
            .map(|c| faithful(&dp, c, n_max, coef_for(&dp, n_max))[Signal::D])
            .max()
            .unwrap();
        assert!(d_max <= dp.d.max_raw());
        assert!((dp.d.value(d_max) - dp.ranges.d_max).abs() < 1e-3);
        // Smallest d at n = 1: 1.25 at c = 0 (both forms).
        let d_min = faithful(&dp, 0, 1, coef_for(&dp, 1))[Signal::D];
        assert_eq!(dp.d.value(d_min), 1.25);
        assert_eq!(dp.ranges.d_min, 1.25);
    }
}

#[test]
fn large_n_near_c_one_keeps_the_bits_a_rounded_square_loses() {
    // n·(1 − c²) with c near 1: rounding c² to W bits first loses about log2(n) bits of the
    // output. The unit forms u exactly; a design that rounds the square does not.
    for dp in datapaths() {
        let w = dp.config.bits;
        let one = 1u64 << w;
        let n = 1023u64;
        let coef = coef_for(&dp, n);
        let coef_value = dp.coef.value(coef as u128);
        let ulp = (-(w as f64)).exp2();
        let mut naive_worst_ulps = 0.0f64;
        let mut k = 1u64;
        while k < one && k <= 1u64 << (w / 2 + 3) {
            let c = one - k;
            faithful(&dp, c, n, coef);
            let cv = c as f64 * ulp;
            let s_rounded = (cv * cv / ulp).round() * ulp;
            let d_naive = match dp.config.form {
                Form::Integral => 1.25 * (n as f64 * (1.0 - s_rounded) + 1.25 * cv),
                Form::Printed => n as f64 * (1.25 - s_rounded) + 1.25 * cv,
            };
            let naive = coef_value * cv * cv / d_naive;
            let exact = coef_value * reference::lobe(dp.config.form, cv, n as f64);
            naive_worst_ulps = naive_worst_ulps.max((naive - exact).abs() / ulp);
            k = k * 3 / 2 + 1;
        }
        // At W = 6 there are too few codes near 1 for the loss to show; from W = 8 the rounded
        // square breaks the 1-ulp contract that the exact u keeps.
        if w >= 8 {
            assert!(
                naive_worst_ulps > 1.0,
                "W={w}: rounded square only {naive_worst_ulps} ulp"
            );
        }
    }
}

#[test]
fn table_boundary_values_of_m() {
    for dp in datapaths() {
        let t_bits = dp.table_bits;
        let index =
            |t: &schlick_rtl::datapath::model::Trace| t[Signal::M] >> (dp.m.frac_bits - t_bits);
        for n in [1u64, 2, 500, 1023] {
            let codes = table_boundary_codes(&dp, n);
            assert!(!codes.is_empty());
            let coef = coef_for(&dp, n);
            let mut crossings = 0;
            for &c in &codes {
                let here = faithful(&dp, c, n, coef);
                if c < 1u64 << dp.config.bits {
                    let next = faithful(&dp, c + 1, n, coef);
                    if index(&here) != index(&next) || here[Signal::E] != next[Signal::E] {
                        crossings += 1;
                    }
                }
            }
            assert!(
                crossings > 0,
                "W={} n={n}: no boundary crossed",
                dp.config.bits
            );
        }
    }
}

#[test]
fn outputs_at_the_saturation_limit_clamp_and_never_wrap() {
    for form in FORMS {
        let mut config = Config::new(12, form).unwrap();
        config.overrides.out_int = Some(3); // outputs up to 8 only: coef·0.64 overflows it
        let dp = Datapath::new(&config).unwrap();
        let one = 1u64 << 12;
        let max = dp.out.max_raw();
        let mut saturated = 0;
        for n in [1u64, 2] {
            let mut prev = 0;
            for coef in (0..=dp.coef.max_raw() as u64).step_by(997) {
                let t = evaluate(&dp, one, n, coef);
                assert!(t[Signal::Out] <= max);
                assert!(t[Signal::Out] >= prev, "monotone in coef: no wrap-around");
                if t.saturated {
                    assert_eq!(t[Signal::Out], max);
                    saturated += 1;
                }
                prev = t[Signal::Out];
            }
        }
        assert!(saturated > 0);
    }
}

#[test]
fn the_hard_case_list_holds_at_every_width() {
    for form in FORMS {
        for w in 6..=32 {
            let dp = Datapath::new(&Config::new(w, form).unwrap()).unwrap();
            let inputs = contract::hard_cases(&dp);
            let stats = contract::check_inputs(&dp, &inputs, &contract::model_eval);
            assert_eq!(stats.failures, 0, "W={w} {form:?}: {:?}", stats.worst);
        }
    }
}
