use schlick_rtl::reference::*;
fn main() {
    for form in [Form::Integral, Form::Printed] {
        for n in [1.0, 1.25, 2.0, 10.0, 100.0, 1000.0, 1023.0, 1e6] {
            let a = int_closed(form, n); let b = int_quadrature(form, n);
            let c = coef_exact(form, n);
            println!("{:?} n={n} int={a:.15e} quad={b:.15e} rel={:.2e} coef={c:.6} fit={:.6} rho_fit={:.6}", form, (a-b).abs()/a, coef_fit(n), reflectance(form,n,coef_fit(n)));
        }
        for n in [1.0, 10.0, 1000.0] { let c = coef_exact(form,n); let v: Vec<String> = [0.0f64,30.0,60.0,80.0,89.0].iter().map(|d| format!("{:.5}", directional_albedo(form,n,c,d.to_radians()))).collect(); println!("albedo n={n}: {:?}", v); }
    }
}
