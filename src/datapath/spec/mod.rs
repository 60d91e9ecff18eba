//! The single description of the datapath (docs/math.md §2, §3): every stage, every signal's format,
//! the reciprocal table's contents, the Newton–Raphson schedule and the latency.
//!
//! Everything downstream — the bit-accurate model, the Verilog templates, the vectors, the
//! manifest and the sweep — reads widths from a [`Spec`]; none of them computes a width.
//!
//! # The width rule
//! One knob `W` (`--bits`). Integer bits come from range analysis of each quantity over all
//! legal inputs (c ∈ [0, 1], n ∈ [n_min, n_max], any coefficient the input format holds).
//! Fraction bits come from an error budget: the three approximation errors — rounding of
//! `a = n·u`, the reciprocal, rounding of `f = s·r` — are each held to 1/8 ulp of the output, so
//! with the final round-to-nearest (1/2 ulp) the output is within 7/8 ulp of exact: faithful.

mod approx;
mod budget;
mod config;
mod reciprocal;

pub use approx::{MultipartiteReciprocal, OffsetTable, PolyReciprocal, TableReciprocal};
pub use budget::ErrorBudget;
pub use config::*;
pub use reciprocal::{MAX_TABLE_ALONE_BITS, reciprocal_table, table_rel_error};

use super::format::{Format, Signal};
use super::output::{Encoding, FloatLayout, OutputFormat, Reciprocal};
use crate::error::InputError;
use crate::math::reference::{self, Form};
use config::{COEF_HEADROOM, is_default};
use reciprocal::{Method, choose_method, digit_bound, newton_offsets, reciprocal_bound};
use serde::{Deserialize, Serialize};

/// The widths of a floating output (docs/math.md §8): s is normalized by c's leading zeros,
/// multiplied by the reciprocal's y (not shifted by d's exponent), then by the coefficient;
/// the product is normalized, its exponent formed from the three shift counts, and the
/// exponent and fraction rounded together so the rounding's carry moves into the exponent.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, schemars::JsonSchema, Deserialize)]
pub struct FloatPath {
    /// The output's bit layout.
    pub layout: FloatLayout,
    /// Fraction bits of the normalized s and of t = s·y (p + 5, or p + 7 beside a table
    /// alone: each truncation within 2^−(p+5) or 2^−(p+7) relative).
    pub work_frac: u32,
    /// Bits kept below the output's fraction before the final rounding.
    pub guard: u32,
    /// Added to the biased exponent so the subtraction forming it never wraps for a legal
    /// nonzero input (the subnormal range of binary16 lies below it).
    pub offset: u32,
    /// Binades of the smallest nonzero and the largest output (floor(log2 x)).
    pub binades: (i32, i32),
    /// Width of the offset biased exponent before it is fitted into the field.
    pub sum_bits: u32,
    /// Whether some legal outputs fall below the smallest normal (binary16's subnormals).
    pub subnormal_path: bool,
}

/// Bounds from the range analysis (exact values over all legal inputs, before headroom).
#[derive(Clone, Debug, PartialEq, Serialize, schemars::JsonSchema, Deserialize)]
pub struct Ranges {
    /// Smallest d over all legal inputs.
    pub d_min: f64,
    /// Largest d over all legal inputs.
    pub d_max: f64,
    /// Largest b over all legal inputs.
    pub b_max: f64,
    /// Largest f over all legal inputs.
    pub f_max: f64,
    /// Largest exact coef(n) on the n range.
    pub coef_exact_max: f64,
    /// Largest coefficient the input format holds.
    pub coef_max: f64,
    /// Largest output value: coef_max · f_max.
    pub out_max: f64,
}

impl Spec {
    /// The bound on the error that `check` prints and enforces ([`ErrorBudget::bound_ulps`]):
    /// computed from the stored budget, never stored itself (the hash stays as it is).
    pub fn error_bound_ulps(&self) -> f64 {
        // κ of d = κ·b, as in the budget of `Datapath::new`.
        let kappa = self.config.form.kappa();
        let d_rel = kappa * 0.5 * (-(self.a.frac_bits as f64)).exp2() / self.ranges.d_min;
        let mut budget = self.budget.clone();
        if self.approx.is_none()
            && self.newton_steps == 0
            && self.digit_bits == 0
            && budget.reciprocal_rel_error > 0.0
        {
            // y = table[m] alone: cutting m to the index bits picks the interval m lies in, so
            // the error is the table's own (exact in f64), without the 2^−frac that
            // `reciprocal_rel_error` adds for truncating m before Newton steps.
            let ratio = budget.table_rel_error / budget.reciprocal_rel_error;
            budget.reciprocal_ulps *= ratio;
            budget.reciprocal_rel_error = budget.table_rel_error;
        }
        budget.bound_ulps(&self.encoding, d_rel)
    }
}

/// The datapath's specification: the configuration and everything the width rule derives
/// from it (every signal's format, the table, the reciprocal's schedule, the ranges and the
/// error budget). It knows no graph, no plan and no device.
#[derive(Clone, Debug, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Spec {
    /// The configuration it was derived from.
    pub config: Config,
    /// Input c: UQ1.W.
    pub c: Format,
    /// Input n.
    pub n: Format,
    /// Input coefficient.
    pub coef: Format,
    /// s = c² (exact).
    pub s: Format,
    /// u = 1 − s (exact).
    pub u: Format,
    /// a = n·u rounded to G fraction bits.
    pub a: Format,
    /// b = a + c + c/4.
    pub b: Format,
    /// d: the denominator.
    pub d: Format,
    /// Width of the exponent e.
    pub e_bits: u32,
    /// Largest exponent: d < 2^(max_exponent + 1).
    pub max_exponent: u32,
    /// m = d·2^−e.
    pub m: Format,
    /// Table entry y0.
    pub y0: Format,
    /// Newton product q = m·y.
    pub q: Format,
    /// Newton estimate y.
    pub y: Format,
    /// r = y·2^−e, exact shift.
    pub r: Format,
    /// f = s·r.
    pub f: Format,
    /// Output.
    pub out: Format,
    /// How the output's raw code is read (left out of the hash when fixed point, as `out`
    /// says it all).
    #[serde(skip_serializing_if = "Encoding::is_fixed")]
    pub encoding: Encoding,
    /// The floating output's path, for the float formats.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub float: Option<FloatPath>,
    /// Quotient bits of the digit-recurrence reciprocal (0 for the other methods).
    #[serde(skip_serializing_if = "is_default")]
    pub digit_bits: u32,
    /// The multipartite or polynomial reciprocal (its tables, widths and bound).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub approx: Option<TableReciprocal>,
    /// Index bits of the table.
    pub table_bits: u32,
    /// Table contents: y0 raw codes, indexed by the top `table_bits` fraction bits of m.
    pub table: Vec<u64>,
    /// Newton–Raphson steps.
    pub newton_steps: u32,
    /// Per Newton step k (index k − 1): width of the offset o = 1 − q_k + 2^(j−p) (raw
    /// 2^p + 2^j − Q_k) when |1 − q_k| < 2^(j−1−p) makes it narrower than 2 − q_k, so the update
    /// y·(2 − q) = y·(1 − 2^(j−p)) + y·o needs only a y × o product; `None`: the full product.
    pub newton_offset_bits: Vec<Option<u32>>,
    /// Range analysis.
    pub ranges: Ranges,
    /// Error budget.
    pub budget: ErrorBudget,
}

/// Smallest I with `max < 2^I` (0 when max < 1).
pub fn int_bits_for(max: f64) -> u32 {
    if max < 1.0 {
        0
    } else {
        max.log2().floor() as u32 + 1
    }
}

/// Smallest k ≥ 0 with `x ≤ 2^k`, for positive x.
fn ceil_log2(x: f64) -> i64 {
    x.log2().ceil() as i64
}

impl Spec {
    /// Derives every width, the table and the error budget from a configuration.
    pub fn new(config: &Config) -> Result<Spec, InputError> {
        config.validate()?;
        let ov = &config.overrides;
        let w = config.bits;
        let ranges = Ranges::analyze(config);
        let c = Format::new(1, w);
        let n = Format::new(int_bits_for(config.n_max as f64), config.n_frac);
        let coef = coef_format(config, ranges.coef_exact_max);
        let out = Format::new(
            ov.out_int.unwrap_or_else(|| int_bits_for(ranges.out_max)),
            w,
        );
        let targets = Targets::new(config, &ranges);
        let recip = ReciprocalChoice::new(config, &targets, None)?;
        let fm = Formats::new(config, &ranges, n, &targets, &recip.method);

        // The float output's layout and widths.
        let float = if config.output.is_float() {
            Some(float_path(
                config,
                targets.p,
                (-targets.rel_log2) as u32 - targets.p,
                coef,
                ranges.out_max,
                reference::lobe(config.form, (-(w as f64)).exp2(), config.n_max as f64),
            )?)
        } else {
            None
        };
        // A float's raw word is the output port: `out` holds its width (as an integer code).
        let (out, encoding) = match float {
            Some(path) => (
                Format::new(path.layout.width(), 0),
                Encoding::Float(path.layout),
            ),
            None => (out, Encoding::Fixed(out)),
        };
        check_products(n, coef, &fm)?;
        let budget = error_budget(w, &ranges, &targets, &recip, float);
        let Method {
            table_bits,
            newton_steps,
            digit_bits,
            ref approx,
            ..
        } = recip.method;
        let approx = approx.clone();
        Ok(Spec {
            config: config.clone(),
            c,
            n,
            coef,
            s: fm.s,
            u: fm.u,
            a: fm.a,
            b: fm.b,
            d: fm.d,
            e_bits: fm.e_bits,
            max_exponent: fm.max_exponent,
            m: fm.m,
            y0: fm.y0,
            q: fm.q,
            y: fm.y,
            r: fm.r,
            f: fm.f,
            out,
            encoding,
            float,
            digit_bits,
            approx,
            table_bits,
            table: recip.table,
            newton_steps,
            newton_offset_bits: recip.newton_offset_bits,
            ranges,
            budget,
        })
    }

    /// The format of any signal.
    pub fn format(&self, signal: Signal) -> Format {
        match signal {
            Signal::S => self.s,
            Signal::U => self.u,
            Signal::A => self.a,
            Signal::B => self.b,
            Signal::D => self.d,
            Signal::E => Format::new(self.e_bits, 0),
            Signal::M => self.m,
            Signal::Y0 => self.y0,
            Signal::Q(_) => self.q,
            Signal::Y(_) => self.y,
            Signal::R => self.r,
            Signal::F => self.f,
            Signal::Out => self.out,
        }
    }

    /// The reciprocal's tables in a few words: `512-entry table, 1 Newton step(s)`, or the
    /// multipartite or polynomial tables.
    pub fn reciprocal_summary(&self) -> String {
        match &self.approx {
            Some(approx) => {
                approx
                    .tables()
                    .iter()
                    .map(|(name, _, entries, bits)| format!("{name} {entries}x{bits}"))
                    .collect::<Vec<_>>()
                    .join(", ")
                    + match approx {
                        TableReciprocal::Poly(p) => format!(" (degree-{} polynomial)", p.degree),
                        TableReciprocal::Multipartite(_) => " (multipartite table)".to_string(),
                    }
                    .as_str()
            }
            None => format!(
                "{}-entry table, {} Newton step(s)",
                self.table.len(),
                self.newton_steps
            ),
        }
    }

    /// Bits of every table the reciprocal reads (the seed table, or the multipartite or
    /// polynomial tables).
    pub fn table_bits_total(&self) -> u64 {
        match &self.approx {
            Some(approx) => approx.table_bits_total(),
            None => self.table.len() as u64 * u64::from(self.y0.width()),
        }
    }

    /// The last Newton estimate (or the table entry when there are no steps).
    pub fn final_estimate(&self) -> Signal {
        if self.newton_steps == 0 {
            Signal::Y0
        } else {
            Signal::Y(self.newton_steps as u8)
        }
    }
}

/// Relative error asked of the reciprocal alone at P bits: y is then rounded to P bits, so
/// |y − 1/m| < 2^−(P+1) before that rounding keeps it faithful (y ≤ 1).
pub fn reciprocal_alone_target(bits: u32) -> f64 {
    0.999 * (-(bits as f64 + 1.0)).exp2()
}

impl Spec {
    /// The unit's specification with its reciprocal chosen instead for the reciprocal alone
    /// (`synth --design reciprocal`): m exact with `bits` fraction bits, y faithful to 2^−bits
    /// after rounding ([`reciprocal_alone_target`]). The method's widths follow the same rules
    /// as in the unit; only the target differs.
    pub fn for_reciprocal_alone(config: &Config, bits: u32) -> Result<Spec, InputError> {
        // The unit's own reciprocal may not build (a table alone at W = 16): the rest of the
        // spec is the default method's.
        let base = Config {
            reciprocal: Reciprocal::Newton,
            ..config.clone()
        };
        let mut spec = Spec::new(&base)?;
        spec.config = config.clone();
        let target = reciprocal_alone_target(bits);
        let targets = Targets {
            recip_target: target,
            newton_frac_base: ((-target.log2()).ceil() as u32) + 3,
            ..Targets::new(config, &spec.ranges)
        };
        let recip = ReciprocalChoice::new(config, &targets, Some(bits))?;
        let fm = Formats::new(config, &spec.ranges, spec.n, &targets, &recip.method);
        spec.m = fm.m;
        spec.y0 = fm.y0;
        spec.q = fm.q;
        spec.y = fm.y;
        spec.table_bits = recip.method.table_bits;
        spec.newton_steps = recip.method.newton_steps;
        spec.digit_bits = recip.method.digit_bits;
        spec.approx = recip.method.approx.clone();
        spec.table = recip.table;
        spec.newton_offset_bits = recip.newton_offset_bits;
        spec.budget.reciprocal_rel_error = recip.recip_error;
        spec.budget.table_rel_error = recip.table_error;
        Ok(spec)
    }
}

impl Ranges {
    /// The range analysis: exact bounds over all legal inputs of `config`, and the largest
    /// coefficient and output its coefficient format allows.
    fn analyze(config: &Config) -> Ranges {
        let form = config.form;
        let n_min = config.n_min as f64;
        let n_max = config.n_max as f64;
        // d(c) is concave in c and increasing in n: its minimum sits at c ∈ {0, 1}, n = n_min;
        // its maximum at n = n_max, c* = 0.625/n (the vertex), clipped to [0, 1].
        let d_min =
            reference::denominator(form, 0.0, n_min).min(reference::denominator(form, 1.0, n_min));
        let vertex = (0.625 / n_max).min(1.0);
        let d_max = reference::denominator(form, vertex, n_max);
        let b_max = n_max * (1.0 - vertex * vertex) + 1.25 * vertex;
        // f is increasing in c, so its maximum is f(1, n); the peak falls with n.
        let f_max = reference::lobe(form, 1.0, n_min).max(reference::lobe(form, 1.0, n_max));
        // coef(n) rises with n.
        let coef_exact_max =
            reference::coef_exact(form, n_max).max(reference::coef_exact(form, n_min));
        let coef = coef_format(config, coef_exact_max);
        let coef_max = coef.value(coef.max_raw());
        Ranges {
            d_min,
            d_max,
            b_max,
            f_max,
            coef_exact_max,
            coef_max,
            out_max: coef_max * f_max,
        }
    }
}

/// The coefficient's input format: enough integer bits for the exact coefficient with
/// headroom, W + 2 fraction bits (either overridable).
fn coef_format(config: &Config, coef_exact_max: f64) -> Format {
    let ov = &config.overrides;
    let coef_int = ov
        .coef_int
        .unwrap_or_else(|| int_bits_for(coef_exact_max * COEF_HEADROOM));
    Format::new(coef_int, ov.coef_frac.unwrap_or(config.bits + 2))
}

/// What the error budget asks of each approximation. Fixed point: each held to 1/8 ulp of
/// 2^−W. A float output of p fraction bits: each held to 2^−(p+5) relative (docs/math.md §8),
/// so with the final rounding the output is one of the two floats bracketing the exact value.
struct Targets {
    /// Fraction bits of the output (W for fixed point).
    p: u32,
    /// d = κ·b: 1.25 (integral) or 1 (printed, whose n/4 is exact).
    kappa: f64,
    /// log2 of the relative target of each term of a float output.
    rel_log2: i64,
    /// Fraction bits G of a = n·u.
    scale_frac: u32,
    /// Fraction bits of f = s·r.
    product_frac: u32,
    /// The reciprocal's relative error target.
    recip_target: f64,
    /// The Newton iterates' working fraction bits before the search adds one.
    newton_frac_base: u32,
}

impl Targets {
    /// The targets for `config` over `ranges`.
    fn new(config: &Config, ranges: &Ranges) -> Targets {
        let ov = &config.overrides;
        let w = config.bits;
        let (d_min, coef_max, out_max) = (ranges.d_min, ranges.coef_max, ranges.out_max);
        let float_out = config.output.is_float();
        let p = match config.output {
            OutputFormat::Fixed | OutputFormat::Float => w,
            OutputFormat::Binary16 => 10,
            OutputFormat::Binary32 => 23,
        };
        let eighth_ulp_log2 = -(w as i64) - 3;
        // An error δa in a moves the output by at most coef·s·κ·δa/d² ≤ coef_max·κ·δa/d_min²,
        // and d by κ·δa.
        let kappa = config.form.kappa();
        // A table alone is the costly term: it gets 0.2 of the 0.25 ulp and the others 2^−(p+7).
        let table_alone = float_out && config.reciprocal == Reciprocal::Table;
        let rel_log2 = -(p as i64) - if table_alone { 7 } else { 5 };
        let scale_frac = ov.scale_frac.unwrap_or_else(|| {
            let need = if float_out {
                -rel_log2 - 1 + ceil_log2(kappa / d_min)
            } else {
                -eighth_ulp_log2 - 1 + ceil_log2(coef_max * kappa / (d_min * d_min))
            };
            (need.max(w as i64 + 2)) as u32
        });
        let product_frac = ov
            .product_frac
            .unwrap_or_else(|| (-eighth_ulp_log2 - 1 + ceil_log2(coef_max)).max(1) as u32);
        // Reciprocal: out_max·ε_r ≤ 1/8 ulp, or ε_r ≤ 2^−(p+5) for a float.
        let recip_target = if table_alone {
            0.2 * (-(p as f64)).exp2()
        } else if float_out {
            (rel_log2 as f64).exp2()
        } else {
            (eighth_ulp_log2 as f64).exp2() / out_max
        };
        let newton_frac_base = ((-recip_target.log2()).ceil() as u32) + 3;
        Targets {
            p,
            kappa,
            rel_log2,
            scale_frac,
            product_frac,
            recip_target,
            newton_frac_base,
        }
    }
}

/// The reciprocal as chosen for the configuration: its parameters, its table, its error
/// bounds and the Newton steps' narrow offsets.
struct ReciprocalChoice {
    /// Table, Newton and digit parameters.
    method: Method,
    /// The seed table's entries (empty without a table).
    table: Vec<u64>,
    /// The table's worst relative error (0 without a table).
    table_error: f64,
    /// Bound on the reciprocal's relative error.
    recip_error: f64,
    /// Per Newton step, the narrow offset's width ([`Spec::newton_offset_bits`]).
    newton_offset_bits: Vec<Option<u32>>,
}

impl ReciprocalChoice {
    /// Chooses the method's widths to meet the target, refusing overrides that cannot be
    /// built (m no wider than the index, entries that round up to 1 or overflow u64).
    fn new(
        config: &Config,
        targets: &Targets,
        m_bits: Option<u32>,
    ) -> Result<ReciprocalChoice, InputError> {
        let method = choose_method(
            config.reciprocal,
            &config.overrides,
            targets.newton_frac_base,
            targets.recip_target,
            config.bits,
            targets.p,
            m_bits,
        )?;
        let Method {
            table_bits,
            entry_frac,
            newton_steps,
            newton_frac,
            digit_bits,
            ref approx,
        } = method;
        if config.reciprocal == Reciprocal::Newton && newton_frac <= table_bits {
            return Err(InputError::new(
                "--override newton_frac",
                newton_frac,
                format!("more than table_bits ({table_bits})"),
            ));
        }
        let table = if table_bits == 0 {
            Vec::new()
        } else {
            reciprocal_table(table_bits, entry_frac)
        };
        // y0 < 1 must fit UQ0.entry_frac (a coarse entry can round the first interval up to 1),
        // and the table is held in u64.
        let fits = |e: u32| {
            reciprocal_table(table_bits, e)
                .iter()
                .all(|&y| y < 1u64 << e)
        };
        if table_bits > 0 && (!(1..=MAX_ENTRY_FRAC).contains(&entry_frac) || !fits(entry_frac)) {
            let least = (1..=MAX_ENTRY_FRAC)
                .find(|&e| fits(e))
                .unwrap_or(MAX_ENTRY_FRAC);
            return Err(InputError::new(
                "--override table_entry_frac",
                entry_frac,
                format!(
                    "{least}..={MAX_ENTRY_FRAC} with table_bits = {table_bits} (entries below 1)"
                ),
            ));
        }
        let (table_error, recip_error) = if let Some(approx) = approx {
            (0.0, approx.bound())
        } else if digit_bits > 0 {
            (0.0, digit_bound(digit_bits, newton_frac))
        } else {
            let err = table_rel_error(&table, table_bits, entry_frac);
            (err, reciprocal_bound(err, newton_steps, newton_frac))
        };
        let newton_offset_bits = newton_offsets(table_error, newton_steps, newton_frac);
        Ok(ReciprocalChoice {
            method,
            table,
            table_error,
            recip_error,
            newton_offset_bits,
        })
    }
}

/// The internal signals' formats (the fields of [`Spec`] from s to f).
struct Formats {
    s: Format,
    u: Format,
    a: Format,
    b: Format,
    d: Format,
    e_bits: u32,
    max_exponent: u32,
    m: Format,
    y0: Format,
    q: Format,
    y: Format,
    r: Format,
    f: Format,
}

impl Formats {
    /// The width rule: each signal just wide enough for its range and its error target.
    fn new(
        config: &Config,
        ranges: &Ranges,
        n: Format,
        targets: &Targets,
        method: &Method,
    ) -> Formats {
        let w = config.bits;
        let scale_frac = targets.scale_frac;
        let two_w = 2 * w;
        let s = Format::new(1, two_w);
        let u = Format::new(1, two_w);
        let scale_ulp = (-(scale_frac as f64)).exp2();
        let a = Format::new(n.int_bits, scale_frac);
        let b_frac = scale_frac.max(w + 2);
        let b = Format::new(int_bits_for(ranges.b_max + scale_ulp), b_frac);
        let d_frac = match config.form {
            Form::Integral => b_frac + 2,
            Form::Printed => b_frac.max(config.n_frac + 2),
        };
        let d = Format::new(int_bits_for(ranges.d_max + 2.0 * scale_ulp), d_frac);
        let max_exponent = d.int_bits - 1;
        let e_bits = int_bits_for(max_exponent as f64).max(1);
        let m = Format::new(1, method.newton_frac);
        // The reciprocal's estimate: a table entry below 1, or a quotient that is 1 at m = 1.
        let y0 = if let Some(approx) = &method.approx {
            approx.y()
        } else if method.digit_bits > 0 {
            Format::new(1, method.digit_bits)
        } else {
            Format::new(0, method.entry_frac)
        };
        let q = Format::new(1, method.newton_frac);
        // y can round up to exactly 1 when m is a power of two: one integer bit.
        let y = Format::new(1, method.newton_frac);
        let final_estimate = if method.newton_steps == 0 { y0 } else { y };
        // r = y·2^−e < 1 because d ≥ 1.25 keeps r ≤ 0.8; the shift is exact.
        let r = Format::new(0, final_estimate.frac_bits + max_exponent);
        let f = Format::new(0, targets.product_frac);
        Formats {
            s,
            u,
            a,
            b,
            d,
            e_bits,
            max_exponent,
            m,
            y0,
            q,
            y,
            r,
            f,
        }
    }
}

/// Every intermediate product must fit the model's 128-bit words.
fn check_products(n: Format, coef: Format, fm: &Formats) -> Result<(), InputError> {
    let products = [
        ("n·u", n.width() + fm.u.width()),
        ("s·r", fm.s.width() + fm.r.width()),
        ("coef·f", coef.width() + fm.f.width()),
        ("m·y", fm.m.width() + fm.y.width().max(fm.y0.width())),
        ("y·(2−q)", fm.y.width().max(fm.y0.width()) + fm.q.width()),
    ];
    for (what, width) in products {
        if width > 127 {
            return Err(InputError::new(
                "--override",
                format!("{what} needs {width} bits"),
                "products of at most 127 bits",
            ));
        }
    }
    Ok(())
}

/// The error budget (docs/math.md §4): in ulps of 2^−W for fixed point; for a float in units
/// of 2^−p relative to the exact value.
fn error_budget(
    w: u32,
    ranges: &Ranges,
    targets: &Targets,
    recip: &ReciprocalChoice,
    float: Option<FloatPath>,
) -> ErrorBudget {
    let (d_min, coef_max, out_max) = (ranges.d_min, ranges.coef_max, ranges.out_max);
    let (kappa, p) = (targets.kappa, targets.p);
    let (recip_error, table_error) = (recip.recip_error, recip.table_error);
    let scale_ulp = (-(targets.scale_frac as f64)).exp2();
    let budget = if let Some(path) = float {
        // δa, the reciprocal, truncating s (≥ 1) and t (≥ 1/2) at work_frac bits, the
        // fraction kept below the output's, then the final rounding.
        let unit = (-(p as f64)).exp2();
        let work = (-(path.work_frac as f64)).exp2();
        let scale = kappa * 0.5 * scale_ulp / d_min / unit;
        let product = (work + 2.0 * work) / unit + (-(path.guard as f64)).exp2();
        ErrorBudget {
            scale_ulps: scale,
            reciprocal_ulps: recip_error / unit,
            product_ulps: product,
            output_ulps: 0.5,
            reciprocal_rel_error: recip_error,
            table_rel_error: table_error,
            total_ulps: 0.0,
        }
    } else {
        let out_ulp = (-(w as f64)).exp2();
        ErrorBudget {
            scale_ulps: coef_max * kappa * 0.5 * scale_ulp / (d_min * d_min) / out_ulp,
            reciprocal_ulps: out_max * recip_error / out_ulp,
            product_ulps: coef_max * 0.5 * (-(targets.product_frac as f64)).exp2() / out_ulp,
            output_ulps: 0.5,
            reciprocal_rel_error: recip_error,
            table_rel_error: table_error,
            total_ulps: 0.0,
        }
    };
    ErrorBudget {
        total_ulps: budget.scale_ulps
            + budget.reciprocal_ulps
            + budget.product_ulps
            + budget.output_ulps,
        ..budget
    }
}

/// The float output's layout and widths: the exponent covers every legal output, from c one
/// code above 0 at n = n_max with the smallest coefficient code (`f_small` is that lobe
/// value) to the largest output.
fn float_path(
    config: &Config,
    p: u32,
    extra: u32,
    coef: Format,
    out_max: f64,
    f_small: f64,
) -> Result<FloatPath, InputError> {
    let smallest = coef.value(1) * f_small;
    let binades = (
        smallest.log2().floor() as i32,
        out_max.log2().floor() as i32,
    );
    // One binade of margin each way: the computed value may sit just across a boundary.
    let (lowest, highest) = (binades.0 - 1, binades.1 + 1);
    let layout = match config.output {
        OutputFormat::Float => {
            let bias = 1 - lowest;
            FloatLayout {
                frac_bits: p,
                exp_bits: int_bits_for((highest + bias) as f64),
                bias,
                sign_bit: false,
                subnormals: false,
            }
        }
        OutputFormat::Binary16 => FloatLayout {
            frac_bits: 10,
            exp_bits: 5,
            bias: 15,
            sign_bit: true,
            subnormals: true,
        },
        OutputFormat::Binary32 => FloatLayout {
            frac_bits: 23,
            exp_bits: 8,
            bias: 127,
            sign_bit: true,
            subnormals: true,
        },
        OutputFormat::Fixed => unreachable!("fixed point has no float path"),
    };
    let top_field = (1i64 << layout.exp_bits) - 2;
    if i64::from(highest + layout.bias) > top_field {
        return Err(InputError::new(
            "--output",
            config.output.name(),
            format!(
                "fixed, float or binary32 here: outputs up to {out_max:.1} (n_max = {}) exceed its largest finite value",
                config.n_max
            ),
        ));
    }
    let subnormal_path = lowest < layout.min_exponent();
    let offset = if subnormal_path {
        (layout.min_exponent() - lowest) as u32 + 1
    } else {
        0
    };
    let sum_bits = int_bits_for((highest + layout.bias) as f64 + f64::from(offset)).max(1);
    Ok(FloatPath {
        layout,
        work_frac: p + extra,
        guard: extra,
        offset,
        binades,
        sum_bits,
        subnormal_path,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::datapath::Datapath;

    #[test]
    fn widths_follow_the_rule_at_every_supported_width() {
        for form in [Form::Integral, Form::Printed] {
            for w in MIN_BITS..=MAX_BITS {
                let dp = Datapath::new(&Config::new(w, form).unwrap()).unwrap();
                assert!(dp.budget.total_ulps < 1.0, "W={w}: {:?}", dp.budget);
                assert_eq!(dp.c, Format::new(1, w));
                assert_eq!(dp.out.frac_bits, w);
                assert!(dp.a.frac_bits >= w + 2);
                // Each approximation keeps to its eighth of an ulp.
                for share in [
                    dp.budget.scale_ulps,
                    dp.budget.reciprocal_ulps,
                    dp.budget.product_ulps,
                ] {
                    assert!(share <= 0.125, "W={w} {form:?}: {:?}", dp.budget);
                }
                assert!(dp.table_bits <= AUTO_TABLE_BITS);
            }
        }
    }

    #[test]
    fn one_newton_step_reaches_w16_from_a_2_12_entry_table() {
        // Needs one more working bit than the base rule: the search's second precision.
        let dp = Datapath::new(&Config::new(16, Form::Integral).unwrap()).unwrap();
        assert_eq!((dp.newton_steps, dp.table_bits), (1, 12));
        assert_eq!(dp.m.frac_bits, 30);
        // Above W = 16 one step would need 2^13 entries: two steps from a small table.
        let dp = Datapath::new(&Config::new(17, Form::Integral).unwrap()).unwrap();
        assert_eq!(dp.newton_steps, 2);
        assert!(dp.table_bits <= 8);
    }

    #[test]
    fn unsupported_width_is_refused_with_its_range() {
        let err = Config::new(5, Form::Integral).unwrap_err();
        assert_eq!(err.field, "--bits");
        assert_eq!(err.legal, "6..=32");
        assert!(Config::new(33, Form::Integral).is_err());
    }

    #[test]
    fn exact_coefficient_rises_with_n_as_the_range_analysis_assumes() {
        for form in [Form::Integral, Form::Printed] {
            let mut last = 0.0;
            for n in 1..=MAX_N {
                let c = reference::coef_exact(form, n as f64);
                assert!(c > last, "{form:?} n={n}");
                last = c;
            }
        }
    }

    #[test]
    fn table_entries_fit_their_format() {
        for t in 3..=MAX_TABLE_BITS {
            let table = reciprocal_table(t, t + 3);
            assert!(table.iter().all(|&e| e < 1 << (t + 3) && e > 1 << (t + 2)));
        }
    }

    #[test]
    fn hash_changes_with_configuration() {
        let a = Datapath::new(&Config::new(12, Form::Integral).unwrap()).unwrap();
        let b = Datapath::new(&Config::new(12, Form::Printed).unwrap()).unwrap();
        let a2 = Datapath::new(&Config::new(12, Form::Integral).unwrap()).unwrap();
        assert_ne!(a.hash, b.hash);
        assert_eq!(a.hash, a2.hash);
    }
}
