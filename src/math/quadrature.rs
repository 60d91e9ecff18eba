//! Adaptive Gauss–Kronrod (G7/K15) quadrature, the independent check on every closed form.

/// Kronrod nodes on [-1, 1] (non-negative half, descending), 15-point rule.
const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
/// Kronrod weights matching `XGK`.
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
/// Gauss weights for the 7-point rule (nodes are XGK[1], XGK[3], XGK[5], XGK[7]).
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// One G7/K15 panel: (Kronrod estimate, |Kronrod − Gauss|).
fn panel(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    let half = 0.5 * (b - a);
    let mid = 0.5 * (a + b);
    let fc = f(mid);
    let mut kronrod = fc * WGK[7];
    let mut gauss = fc * WG[3];
    for j in 0..7 {
        let dx = half * XGK[j];
        let pair = f(mid - dx) + f(mid + dx);
        kronrod += WGK[j] * pair;
        if j % 2 == 1 {
            gauss += WG[j / 2] * pair;
        }
    }
    (kronrod * half, ((kronrod - gauss) * half).abs())
}

/// Integrates `f` over [a, b] until the summed error estimate falls below
/// `rel_tol` × |integral| (or the panel budget is spent). Panels are refined where the error
/// is largest, so sharp lobes near one end (large n) get the resolution they need.
pub fn integrate(f: impl Fn(f64) -> f64, a: f64, b: f64, rel_tol: f64) -> f64 {
    const MAX_PANELS: usize = 20_000;
    let (v, e) = panel(&f, a, b);
    let mut panels = vec![(a, b, v, e)];
    loop {
        let total: f64 = panels.iter().map(|p| p.2).sum();
        let err: f64 = panels.iter().map(|p| p.3).sum();
        if err <= rel_tol * total.abs() || panels.len() >= MAX_PANELS {
            // Sum small to large for a little extra accuracy.
            let mut vals: Vec<f64> = panels.iter().map(|p| p.2).collect();
            vals.sort_by(|x, y| x.abs().total_cmp(&y.abs()));
            return vals.iter().sum();
        }
        let worst = panels
            .iter()
            .enumerate()
            .max_by(|x, y| x.1.3.total_cmp(&y.1.3))
            .map(|(i, _)| i)
            .expect("at least one panel");
        let (pa, pb, _, _) = panels.swap_remove(worst);
        let pm = 0.5 * (pa + pb);
        let (v1, e1) = panel(&f, pa, pm);
        let (v2, e2) = panel(&f, pm, pb);
        panels.push((pa, pm, v1, e1));
        panels.push((pm, pb, v2, e2));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_polynomials_and_peaks() {
        let v = integrate(|x| x * x * x, 0.0, 1.0, 1e-15);
        assert!((v - 0.25).abs() < 1e-15);
        // A narrow Lorentzian near one end, like the lobe at large n.
        let eps = 1e-6;
        let v = integrate(|x| eps / ((1.0 - x).powi(2) + eps * eps), 0.0, 1.0, 1e-14);
        let exact = (1.0 / eps).atan();
        assert!((v - exact).abs() / exact < 1e-12, "{v} vs {exact}");
    }
}
