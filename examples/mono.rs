use schlick_rtl::datapath::*; use schlick_rtl::model::evaluate; use schlick_rtl::reference::Form; use schlick_rtl::energy;
fn main() {
    for form in [Form::Integral, Form::Printed] { for w in [8u32, 12, 16] {
        let dp = Datapath::new(&Config::new(w, form).unwrap()).unwrap();
        let mut bad = 0u64; let mut badf = 0u64; let mut first = None;
        for n in 1..=1023u64 {
            let coef = energy::coef_code(&dp, schlick_rtl::reference::coef_exact(form, n as f64));
            let mut prev = 0u128; let mut prevf = 0u128;
            for c in 0..=(1u64<<w) { let t = evaluate(&dp, c, n, coef); if t.out < prev { bad += 1; if first.is_none() { first = Some((n,c)); } } if t.f < prevf { badf += 1; } prev = t.out; prevf = t.f; }
        }
        println!("{form:?} W={w}: out decreases {bad}, f decreases {badf}, first {first:?}");
    }}
}
