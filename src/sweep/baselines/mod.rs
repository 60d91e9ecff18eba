//! The designs the generated unit is compared with, each as Verilog (from
//! `rtl_templates/baseline_*.v`) and, where it computes the lobe, as a bit-accurate model:
//!
//! * (a) [`Baseline::NaiveDivide`]: the same function written with a plain `/` — every
//!   intermediate exact, `out = sat(round(coef·c² / d))`. Its accuracy is the best a divider can
//!   give (½ ulp); its cost is a full-width combinational divider.
//! * (b) [`Baseline::NaiveSquare`]: the same, but `c²` rounded to W fraction bits before
//!   `n·(1 − c²)`: near c = 1 the error of `u` is multiplied by n, losing about log2(n) bits
//!   (docs/math.md §6). [`lost_bits_model`] predicts how many; the sweep measures them.
//! * (c) [`Baseline::Multiplier`]: a lone registered W×W multiplier, the Fmax ceiling of any
//!   pipeline with such a multiplier in a stage (on a DSP target, one DSP multiplier).
//! * (d) [`Baseline::PipelinedDivide`]: the numerator and denominator of (a) into a restoring
//!   divider with one quotient bit per stage, one result per clock: what an engineer writes
//!   when a combinational `/` is too slow, and the fair area-at-equal-throughput comparison.
//!   Bit-identical to (a) ([`long_division`] is its model, stage by stage).
//!
//! Where the unit's output is a float (`float`, `binary16`, `binary32`), (d) divides in that
//! format ([`float_shape`], [`float_division`]): the same exact numerator and denominator,
//! each normalized by its leading zeros, a restoring divide of p + 2 quotient bits, then one
//! rounding to nearest (ties to even) with a sticky bit, the exponent, bias, subnormals and
//! zero of the unit's own [`FloatLayout`]: the word is correctly rounded, so it decodes with
//! the unit's decoder and meets its faithful contract with ½ ulp. [`float_reference`] is the
//! exact answer it is checked against. The naive divide (a) is also built in the unit's float
//! format: the same operands, normalization and rounding around one plain `/` for the p + 2
//! quotient bits, so the same model gives its output. The naive square (b) stays fixed point.
//!
//! All widths are read from the [`Datapath`] of the same configuration (input, coefficient and
//! output formats); the baselines' internal widths are the exact widths of their integer
//! expressions, derived here once and shared by the model and the template.

use crate::datapath::model::Trace;
use crate::datapath::output::{FloatLayout, OutputFormat};
use crate::datapath::{Datapath, Signal, int_bits_for};
use crate::eda::synth::Design;
use crate::math::reference::{self, Form};
use crate::verify::contract::Input;
use askama::Template;
use serde::Serialize;

mod float;
pub use float::{FloatShape, float_division, float_reference, float_shape};

/// The baseline designs.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, schemars::JsonSchema, PartialOrd, Ord,
)]
#[serde(rename_all = "snake_case")]
pub enum Baseline {
    /// (a) the same function with a plain `/`.
    NaiveDivide,
    /// (b) c² rounded to W bits before n·(1 − c²), then `/`.
    NaiveSquare,
    /// (c) a lone registered W×W multiplier.
    Multiplier,
    /// (d) the numerator and denominator of (a) into a pipelined restoring divider.
    PipelinedDivide,
}

impl Baseline {
    /// All baselines, in report order.
    pub const ALL: [Baseline; 4] = [
        Baseline::NaiveDivide,
        Baseline::NaiveSquare,
        Baseline::Multiplier,
        Baseline::PipelinedDivide,
    ];

    /// The name used in files and tables.
    pub fn name(self) -> &'static str {
        match self {
            Baseline::NaiveDivide => "naive_divide",
            Baseline::NaiveSquare => "naive_square",
            Baseline::Multiplier => "multiplier",
            Baseline::PipelinedDivide => "pipelined_divide",
        }
    }

    /// Parses a baseline name.
    pub fn parse(name: &str) -> Option<Baseline> {
        Baseline::ALL.into_iter().find(|b| b.name() == name)
    }

    /// Pipeline latency in clock cycles at the datapath's formats: the products and the
    /// divide for (a) and (b); for (d) the square, the other products, the overflow stage and
    /// one stage per quotient bit.
    pub fn latency(self, dp: &Datapath) -> u32 {
        match self {
            Baseline::PipelinedDivide => match float_shape(dp) {
                // The square, the products, the two normalization stages, the first quotient
                // bit, p + 1 more and the rounding.
                Some(f) => f.layout.frac_bits + 7,
                None => dp.out.width() + 3,
            },
            _ => 2,
        }
    }

    /// Whether it computes the lobe (and so has an accuracy).
    pub fn computes_lobe(self) -> bool {
        !matches!(self, Baseline::Multiplier)
    }

    /// Version of the baselines' models; part of the width's accuracy cache key (a synthesis
    /// key holds the source's digest itself). The float divide added in v2's time has no
    /// accuracy job, and the fixed-point models are unchanged, so the long sweeps' caches stand.
    pub fn version(self) -> &'static str {
        "baseline v2"
    }

    /// The output format this baseline computes in for a unit of output format `unit`: the
    /// two divides divide in the unit's own format, the naive square and the multiplier are
    /// fixed point.
    pub fn output_format(self, unit: OutputFormat) -> OutputFormat {
        if self.divides_in_unit_format() {
            unit
        } else {
            OutputFormat::Fixed
        }
    }

    /// [`Baseline::output_format`] by name, for rows that carry the unit's format as text
    /// (none: fixed point).
    pub fn output_name(self, unit: Option<&str>) -> &'static str {
        let unit = unit.map_or(Ok(OutputFormat::Fixed), OutputFormat::parse);
        self.output_format(unit.unwrap_or_default()).name()
    }

    /// Whether it divides in the unit's output format (see [`Baseline::output_format`]).
    pub fn divides_in_unit_format(self) -> bool {
        matches!(self, Baseline::PipelinedDivide | Baseline::NaiveDivide)
    }
}

/// Exact integer widths and shifts of the divide baselines (see the templates).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, schemars::JsonSchema)]
pub struct DivideShape {
    /// Fraction bits of s (2W exact, W for the naive square).
    pub sf: u32,
    /// Width of s and u.
    pub sw: u32,
    /// Width of a = n·u.
    pub aw: u32,
    /// Fraction bits of the denominator D.
    pub df: u32,
    /// Width of D.
    pub dw: u32,
    /// c is shifted left by this to sit at a's fraction bits.
    pub c_shift: u32,
    /// n is shifted left by this for the printed form's n/4.
    pub n_shift: u32,
    /// Left shift of coef·s (when the formats ask for it).
    pub num_shift: u32,
    /// Left shift of D (when the formats ask for it).
    pub den_shift: u32,
    /// Width of the numerator register.
    pub numw: u32,
    /// Width of the denominator register.
    pub denw: u32,
    /// Width at which the quotient is formed (and at which `/` is built).
    pub qw: u32,
    /// Width of the pipelined divider's dividend x = 2·num + den.
    pub xw: u32,
    /// Width of its divisor y = 2·den.
    pub yw: u32,
}

/// The shape of baseline (a) or (b) for a datapath.
pub fn divide_shape(dp: &Datapath, rounded_square: bool) -> DivideShape {
    let w = dp.config.bits;
    let nf = dp.n.frac_bits;
    let sf = if rounded_square { w } else { 2 * w };
    let sw = sf + 1;
    let aw = dp.n.width() + sw;
    let f = sf + nf;
    let c_shift = f - w;
    let (df, dw) = match dp.config.form {
        // D = 20a + 25·cterm < 45·2^max: five more bits than the widest term (+1 for the sum).
        Form::Integral => (f + 4, aw.max(dp.c.width() + c_shift) + 6),
        Form::Printed => (
            f + 2,
            (aw + 2)
                .max(dp.n.width() + sf)
                .max(dp.c.width() + c_shift + 3)
                + 2,
        ),
    };
    let n_shift = sf;
    let k = df as i64 - dp.coef.frac_bits as i64 - sf as i64 + w as i64;
    let num_shift = k.max(0) as u32;
    let den_shift = (-k).max(0) as u32;
    let numw = dp.coef.width() + sw + num_shift;
    let denw = dw + den_shift;
    DivideShape {
        sf,
        sw,
        aw,
        df,
        dw,
        c_shift,
        n_shift,
        num_shift,
        den_shift,
        numw,
        denw,
        qw: numw.max(denw) + 2,
        xw: (numw + 1).max(denw) + 1,
        yw: denw + 1,
    }
}

/// The model of baseline (a) (`rounded_square = false`) or (b) (`true`): the same integer
/// arithmetic as the template, in u128.
pub fn divide_output(dp: &Datapath, shape: &DivideShape, input: Input) -> (u128, bool) {
    let w = dp.config.bits;
    let c = input.c as u128;
    let n = input.n as u128;
    let s = if shape.sf == 2 * w {
        c * c
    } else {
        (c * c + (1u128 << (w - 1))) >> w
    };
    let u = (1u128 << shape.sf) - s;
    let a = n * u;
    let cterm = c << shape.c_shift;
    let d = match dp.config.form {
        Form::Integral => 20 * a + 25 * cterm,
        Form::Printed => 4 * a + (n << shape.n_shift) + 5 * cterm,
    };
    let num = (input.coef as u128 * s) << shape.num_shift;
    let den = d << shape.den_shift;
    let q = (2 * num + den) / (2 * den);
    let max = dp.out.max_raw();
    (q.min(max), q > max)
}

/// The model of baseline (d), stage by stage as the template computes it: the overflow check
/// on the high part of x = 2·num + den against y = 2·den, then one restoring step per
/// quotient bit. Equal to [`divide_output`] for every input (tested).
pub fn long_division(dp: &Datapath, shape: &DivideShape, input: Input) -> (u128, bool) {
    let w = dp.config.bits;
    let ow = dp.out.width();
    let c = input.c as u128;
    let s = c * c;
    let u = (1u128 << shape.sf) - s;
    let a = input.n as u128 * u;
    let cterm = c << shape.c_shift;
    let d = match dp.config.form {
        Form::Integral => 20 * a + 25 * cterm,
        Form::Printed => 4 * a + ((input.n as u128) << shape.n_shift) + 5 * cterm,
    };
    debug_assert_eq!(shape.sf, 2 * w);
    let num = (input.coef as u128 * s) << shape.num_shift;
    let den = d << shape.den_shift;
    let x = 2 * num + den;
    let y = 2 * den;
    let high = x >> ow;
    let max = dp.out.max_raw();
    if high >= y {
        return (max, true);
    }
    let mut rem = high;
    let mut q = 0u128;
    for k in 1..=ow {
        let trial = (rem << 1) | ((x >> (ow - k)) & 1);
        let take = trial >= y;
        rem = if take { trial - y } else { trial };
        q = (q << 1) | u128::from(take);
    }
    (q, false)
}

/// A baseline as an evaluator for the contract checks (only `out` and `saturated` are set).
pub fn evaluator(dp: &Datapath, baseline: Baseline) -> impl Fn(&Datapath, Input) -> Trace + Sync {
    let shape = divide_shape(dp, baseline == Baseline::NaiveSquare);
    // The naive float divide's one `/` gives the same quotient bits and remainder as the
    // pipelined one's restoring steps, so one model serves both.
    let float = float_shape(dp).filter(|_| baseline.divides_in_unit_format());
    move |dp: &Datapath, input: Input| {
        let (out, saturated) = if let Some(f) = &float {
            float_division(dp, f, input)
        } else if baseline == Baseline::PipelinedDivide {
            long_division(dp, &shape, input)
        } else {
            divide_output(dp, &shape, input)
        };
        let mut trace = Trace {
            saturated,
            ..Trace::default()
        };
        trace[Signal::Out] = out;
        trace
    }
}

/// A first-order upper bound on the bits the naive square loses at exponent `n` (value) with coefficient `coef`
/// (value): rounding s costs δs ≤ 2^−(W+1); it enters d as κ·n·δs and the output as
/// F·(δs/s + κ·n·δs/d); the largest over c (on a grid of 4096 points and at c = 1), in output
/// ulps, and log2 of that (0 when under one ulp).
pub fn lost_bits_model(dp: &Datapath, n: f64, coef: f64) -> (f64, f64) {
    let form = dp.config.form;
    let kappa = match form {
        Form::Integral => 1.25,
        Form::Printed => 1.0,
    };
    let w = dp.config.bits as f64;
    let ds = (-(w + 1.0)).exp2();
    let mut worst: f64 = 0.0;
    for i in 1..=4096 {
        let c = i as f64 / 4096.0;
        let s = c * c;
        let d = reference::denominator(form, c, n);
        let big_f = coef * reference::lobe(form, c, n);
        let err = big_f * (ds / s + kappa * n * ds / d);
        worst = worst.max(err);
    }
    let ulps = worst * w.exp2();
    (ulps, ulps.max(1.0).log2())
}

/// One bit stage of the pipelined divider (its quotient bit is `ow − k`).
struct BitStage {
    k: u32,
    last: bool,
}

/// The three divide baselines: (a) with the exact square, (b) with c² rounded to W bits,
/// (d) (a) into a pipelined restoring divider.
#[derive(Template)]
#[template(path = "baseline_naive.v", escape = "none")]
struct NaiveTemplate {
    /// The float divide: the fields below up to `max_code` are read only then.
    float: bool,
    layout: String,
    p: u32,
    lw: u32,
    lzw: u32,
    ew: u32,
    pw: u32,
    shw: u32,
    offset: u32,
    exp_base: u32,
    max_code: String,
    subnormals: bool,
    lz_rows: Vec<String>,
    num_ext: String,
    den_ext: String,
    rounded_square: bool,
    pipelined: bool,
    stages: Vec<BitStage>,
    xw: u32,
    yw: u32,
    c_src: &'static str,
    n_src: &'static str,
    coef_src: &'static str,
    top: String,
    w: u32,
    form: String,
    integral: bool,
    denominator: String,
    cw: u32,
    nw: u32,
    kw: u32,
    ow: u32,
    sf: u32,
    half: String,
    sw: u32,
    aw: u32,
    dw: u32,
    one_s: String,
    c_shift: u32,
    n_shift: u32,
    num_shift: u32,
    den_shift: u32,
    numw: u32,
    denw: u32,
    qw: u32,
    out_max: String,
}

#[derive(Template)]
#[template(path = "baseline_multiplier.v", escape = "none")]
struct MultiplierTemplate {
    top: String,
    w: u32,
}

/// The Verilog of a baseline at the datapath's width and formats. The module is named
/// `baseline_<name>_w<W>`.
pub fn design(dp: &Datapath, baseline: Baseline) -> Design {
    let w = dp.config.bits;
    let top = format!("baseline_{}_w{w}", baseline.name());
    let integral = dp.config.form == Form::Integral;
    let denominator = if integral {
        "1.25*(n*(1 - s) + 1.25*c)"
    } else {
        "1.25*n - n*s + 1.25*c"
    }
    .to_string();
    let text = match baseline {
        Baseline::Multiplier => MultiplierTemplate {
            top: top.clone(),
            w,
        }
        .render(),
        Baseline::NaiveDivide | Baseline::NaiveSquare | Baseline::PipelinedDivide => {
            let rounded_square = baseline == Baseline::NaiveSquare;
            let pipelined = baseline == Baseline::PipelinedDivide;
            let float = float_shape(dp).filter(|_| baseline.divides_in_unit_format());
            assert!(
                float.is_some() || dp.encoding.is_fixed(),
                "the naive square is fixed point: build it from a fixed-point datapath"
            );
            let mut sh = divide_shape(dp, rounded_square);
            let ow = dp.out.width();
            // The template saturates by the overflow flag alone: q < 2^ow is the whole range.
            assert_eq!(
                dp.out.max_raw(),
                (1u128 << ow) - 1,
                "output format is UQk.W"
            );
            let f = float.unwrap_or(FloatShape {
                layout: FloatLayout {
                    frac_bits: 0,
                    exp_bits: 0,
                    bias: 0,
                    sign_bit: false,
                    subnormals: false,
                },
                base: sh,
                numw: 0,
                lw: 1,
                lzw: 1,
                offset: 0,
                exp_base: 0,
                ew: 1,
                pw: 1,
                shw: 0,
                max_code: 0,
            });
            if float.is_some() {
                // N and D unshifted: the exponent takes the scale.
                (sh.num_shift, sh.den_shift, sh.numw, sh.denw) = (0, 0, f.numw, sh.dw);
            }
            let p = f.layout.frac_bits;
            let extend = |name: &str, w: u32| {
                if f.lw > w {
                    format!("{{{}'d0, {name}}}", f.lw - w)
                } else {
                    name.to_string()
                }
            };
            let stages = match float {
                Some(_) => (1..=p + 1)
                    .map(|k| BitStage {
                        k,
                        last: k == p + 1,
                    })
                    .collect(),
                None => (1..=ow).map(|k| BitStage { k, last: k == ow }).collect(),
            };
            NaiveTemplate {
                float: float.is_some(),
                layout: dp.encoding.describe(),
                p,
                lw: f.lw,
                lzw: f.lzw,
                ew: f.ew,
                pw: f.pw,
                shw: f.shw,
                offset: f.offset,
                exp_base: f.exp_base,
                max_code: f.max_code.to_string(),
                subnormals: f.layout.subnormals,
                lz_rows: (0..f.lw)
                    .map(|k| {
                        let pattern = format!(
                            "{}1{}",
                            "0".repeat(k as usize),
                            "?".repeat((f.lw - 1 - k) as usize)
                        );
                        format!("{}'b{pattern}: lzc = {}'d{k};", f.lw, f.lzw)
                    })
                    .collect(),
                num_ext: extend("num_q", sh.numw),
                den_ext: extend("den_q", sh.denw),
                rounded_square,
                pipelined,
                stages,
                xw: sh.xw,
                yw: sh.yw,
                c_src: if pipelined { "c_s" } else { "c" },
                n_src: if pipelined { "n_s" } else { "n" },
                coef_src: if pipelined { "coef_s" } else { "coef" },
                top: top.clone(),
                w,
                form: dp.config.form.name().into(),
                integral,
                denominator,
                cw: dp.c.width(),
                nw: dp.n.width(),
                kw: dp.coef.width(),
                ow: dp.out.width(),
                sf: sh.sf,
                half: (1u128 << (w - 1)).to_string(),
                sw: sh.sw,
                aw: sh.aw,
                dw: sh.dw,
                one_s: (1u128 << sh.sf).to_string(),
                c_shift: sh.c_shift,
                n_shift: sh.n_shift,
                num_shift: sh.num_shift,
                den_shift: sh.den_shift,
                numw: sh.numw,
                denw: sh.denw,
                qw: sh.qw,
                out_max: dp.out.max_raw().to_string(),
            }
            .render()
        }
    }
    .expect("baseline templates render");
    Design {
        top: top.clone(),
        files: vec![(format!("{top}.v"), text)],
    }
}

/// Largest value the quotient register must hold, as a check on [`divide_shape`]: the shape's
/// widths bound every intermediate for every legal input.
pub fn shape_holds(dp: &Datapath, shape: &DivideShape) -> bool {
    let d_max = reference::denominator(
        dp.config.form,
        (0.625 / dp.config.n_max as f64).min(1.0),
        dp.config.n_max as f64,
    );
    let d_bits = int_bits_for(d_max * 1.01) + shape.df;
    d_bits <= shape.dw && shape.qw < 127
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::datapath::Config;
    use crate::datapath::output::Encoding;
    use crate::verify::contract::{check_codes, model_eval};
    use crate::verify::energy;

    fn dp(w: u32, form: Form) -> Datapath {
        Datapath::new(&Config::new(w, form).unwrap()).unwrap()
    }

    #[test]
    fn naive_divide_is_faithful_and_naive_square_is_not_at_large_n() {
        for form in [Form::Integral, Form::Printed] {
            let d = dp(10, form);
            for n in [1u64, 7, 300, 1023] {
                let coef = energy::coef_code(&d, reference::coef_exact(form, n as f64));
                let div = check_codes(&d, n, coef, &evaluator(&d, Baseline::NaiveDivide));
                assert!(div.max_ulps <= 0.5 + 1e-9, "{form:?} n={n}: {div:?}");
                let unit = check_codes(&d, n, coef, &model_eval);
                assert_eq!(unit.failures, 0);
                if n == 1023 {
                    // The integral form's lobe is narrow at large n: the lost bits show most.
                    let sq = check_codes(&d, n, coef, &evaluator(&d, Baseline::NaiveSquare));
                    let floor = if form == Form::Integral { 8.0 } else { 1.0 };
                    assert!(sq.max_ulps > floor, "{form:?}: {sq:?}");
                }
            }
        }
    }

    fn float_dp(w: u32, form: Form, output: OutputFormat) -> Datapath {
        let config = Config::new(w, form)
            .unwrap()
            .with_unit(Default::default(), output);
        Datapath::new(&config).unwrap()
    }

    const FLOATS: [OutputFormat; 3] = [
        OutputFormat::Float,
        OutputFormat::Binary16,
        OutputFormat::Binary32,
    ];

    #[test]
    fn float_divide_is_the_exact_rounding_and_within_half_an_ulp() {
        // Exhaustive at W = 6 (every c code × every n, the unit's coefficient), both forms.
        for form in [Form::Integral, Form::Printed] {
            for output in FLOATS {
                let d = float_dp(6, form, output);
                let shape = float_shape(&d).unwrap();
                assert_eq!(Encoding::Float(shape.layout), d.encoding);
                let eval = evaluator(&d, Baseline::PipelinedDivide);
                for n in 1..=1023u64 {
                    let coef = energy::coef_code(&d, reference::coef_exact(form, n as f64));
                    for c in 0..=(1u64 << 6) {
                        let i = Input { c, n, coef };
                        assert_eq!(
                            float_division(&d, &shape, i).0,
                            float_reference(&d, &shape, i),
                            "{form:?} {output:?} {i:?}"
                        );
                    }
                    let stats = check_codes(&d, n, coef, &eval);
                    assert_eq!(stats.failures, 0, "{output:?} n={n}");
                    assert!(stats.max_ulps <= 0.5 + 1e-9, "{output:?} n={n}: {stats:?}");
                }
            }
        }
    }

    #[test]
    fn float_divide_equals_the_reference_on_the_hard_cases() {
        use crate::verify::contract::{hard_cases, random_inputs};
        for output in FLOATS {
            for w in [10, 12, 16] {
                let d = float_dp(w, Form::Integral, output);
                let shape = float_shape(&d).unwrap();
                let mut inputs = hard_cases(&d);
                inputs.extend(random_inputs(&d, 20_000, u64::from(w)));
                // The smallest coefficient code: binary16's subnormals.
                inputs.extend((0..=64).map(|c| Input {
                    c,
                    n: 1023,
                    coef: 1,
                }));
                for i in inputs {
                    assert_eq!(
                        float_division(&d, &shape, i).0,
                        float_reference(&d, &shape, i),
                        "W={w} {output:?} {i:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn float_divide_rounds_ties_to_even_and_reaches_subnormals() {
        let d = float_dp(12, Form::Integral, OutputFormat::Binary16);
        let shape = float_shape(&d).unwrap();
        let subnormal = (1..=1 << 12)
            .map(|c| Input {
                c,
                n: 1023,
                coef: 1,
            })
            .map(|i| float_division(&d, &shape, i).0)
            .filter(|&w| w != 0 && w < 1 << 10)
            .count();
        assert!(subnormal > 0, "some binary16 outputs are subnormal");
        // The contract catches a model one code off.
        let n = 7;
        let coef = energy::coef_code(&d, reference::coef_exact(Form::Integral, 7.0));
        let eval = evaluator(&d, Baseline::PipelinedDivide);
        let off = |d: &Datapath, i: Input| {
            let mut t = eval(d, i);
            t[Signal::Out] += 1;
            t
        };
        assert!(check_codes(&d, n, coef, &off).failures > 0);
    }

    #[test]
    fn shapes_bound_every_width() {
        for form in [Form::Integral, Form::Printed] {
            for w in 6..=32 {
                let d = dp(w, form);
                for rounded in [false, true] {
                    assert!(shape_holds(&d, &divide_shape(&d, rounded)), "W={w}");
                }
            }
        }
    }

    #[test]
    fn templates_render_with_their_widths() {
        let d = dp(8, Form::Integral);
        for b in Baseline::ALL {
            let design = design(&d, b);
            assert!(
                design.files[0]
                    .1
                    .contains(&format!("module {}", design.top))
            );
            assert!(!design.files[0].1.contains("{{"));
        }
        for output in FLOATS {
            let d = float_dp(8, Form::Integral, output);
            let text = &design(&d, Baseline::PipelinedDivide).files[0].1;
            assert!(text.contains("in the unit's float output format"), "{text}");
            assert!(!text.contains("{{"));
        }
    }
}
