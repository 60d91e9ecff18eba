//! The energy check (docs/math.md §5) can fail: a coefficient that is not the unit's own is caught.

use schlick_rtl::datapath::{Config, Datapath};
use schlick_rtl::math::reference::{self, Form};
use schlick_rtl::verify::contract::summarize_energy;
use schlick_rtl::verify::energy::{self, LoadedCoef, unit_coefficient};

#[test]
fn continuous_coefficient_gains_energy_at_coarse_widths_and_large_n() {
    // docs/math.md §5: the code at c = 1 takes the peak over its whole interval, so coef(n) rounded
    // toward zero gains energy when the lobe is narrow; the unit's coefficient does not.
    let dp = Datapath::new(&Config::new(8, Form::Integral).unwrap()).unwrap();
    let n = 1000;
    let uc = unit_coefficient(&dp, n);
    let continuous = energy::coef_code(&dp, reference::coef_exact(Form::Integral, n as f64));
    assert!(energy::rho_q(&dp, n, continuous) > 1.0);
    assert!(uc.unit.rho_q <= 1.0);
    assert!(uc.unit.raw < continuous);
}

#[test]
fn energy_summary_flags_a_corrupted_coefficient() {
    let dp = Datapath::new(&Config::new(10, Form::Integral).unwrap()).unwrap();
    let mut coefs: Vec<_> = [1u64, 100, 1023]
        .iter()
        .map(|&n| unit_coefficient(&dp, n))
        .collect();
    assert!(summarize_energy(&coefs).conserves);
    // Corrupt one loaded coefficient upward by 1 %.
    let bad = &mut coefs[1];
    let raw = bad.unit.raw + bad.unit.raw / 100;
    bad.unit = LoadedCoef {
        raw,
        value: dp.coef.value(raw as u128),
        rho_q: energy::rho_q(&dp, 100, raw),
    };
    let summary = summarize_energy(&coefs);
    assert!(!summary.conserves);
    assert_eq!(summary.unit_rho_max.1, 100.0);
}

#[test]
fn unit_keeps_energy_for_every_n_and_loses_under_1e3_from_w12() {
    for w in [12u32, 14] {
        let dp = Datapath::new(&Config::new(w, Form::Integral).unwrap()).unwrap();
        let coefs: Vec<_> = (1..=1023).map(|n| unit_coefficient(&dp, n)).collect();
        let s = summarize_energy(&coefs);
        assert!(s.conserves, "W={w}: {:?}", s.unit_rho_max);
        assert!(coefs.iter().all(|u| u.unit.rho_q <= 1.0));
        assert!(
            coefs[..1000].iter().all(|u| 1.0 - u.unit.rho_q <= 1e-3),
            "W={w}: {:?}",
            s.unit_rho_min
        );
    }
}
