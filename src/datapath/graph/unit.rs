//! The unit's arithmetic, quantity by quantity: s = c², u = 1 − s, a = round(n·u),
//! b = a + 5c/4, d, its normalization m = d << lz, the reciprocal y, then r = y << lz,
//! f = round(s·r) and out = sat(round(coef·f)) (or the float output), scheduled into stages.

use super::builder::Builder;
use super::coef::times_coef;
use super::float_output::float_output;
use super::ir::{Graph, NodeId, Op, Port, RoundMode, Variant};
use super::reciprocal::reciprocal;
use super::schedule::{self, DelayModel, Schedule};
use crate::datapath::format::{Format, Signal};
use crate::datapath::spec::{Pipeline, Spec};
use crate::math::reference::Form;

/// Builds the graph of a datapath for one variant, with products tiled and stages cut by
/// `model` under `pipeline`.
pub fn build(dp: &Spec, variant: Variant, model: &DelayModel, pipeline: Pipeline) -> Graph {
    build_with(dp, variant, model, pipeline, true)
}

/// The same graph with every product in one piece: the tiles of [`build`] sum to exactly
/// these products (their raw codes are equal by construction, and the co-simulation checks
/// every tile register), so the model evaluates this smaller graph for speed.
pub fn build_untiled(dp: &Spec, variant: Variant, model: &DelayModel) -> Graph {
    build_with(dp, variant, model, Pipeline::Min, false)
}

/// The graph for one variant, products tiled (when `tiles`) and stages cut by `model` under
/// `pipeline`: the quantities in the order the hardware computes them.
fn build_with(
    dp: &Spec,
    variant: Variant,
    model: &DelayModel,
    pipeline: Pipeline,
    tiles: bool,
) -> Graph {
    let thin_in_luts = dp.float.is_some() && model.dsp_tile.is_some();
    let budget = model.budget(pipeline, || {
        build_with(dp, variant, model, Pipeline::Min, false)
    });
    let mut b = Builder::new(model, budget, tiles, thin_in_luts);
    let c = b.push("c", Op::Input(Port::C), dp.c, "input c");
    let n = match variant.constant_n {
        None => b.push("n", Op::Input(Port::N), dp.n, "input n"),
        Some(raw) => b.konst("n_const", raw as u128, dp.n),
    };
    let (s, u) = square(&mut b, dp, c);
    let a = scale(&mut b, dp, variant, n, u);
    let d = denominator(&mut b, dp, c, n, a);
    let (lz, m) = normalize(&mut b, dp, d);
    // The reciprocal y ≈ 1/m: a digit recurrence, or a table (refined by Newton steps).
    let y = reciprocal(&mut b, dp, m);
    let out = match dp.float {
        Some(path) => float_output(&mut b, dp, path, variant, c, s, y, lz),
        None => {
            let f = quotient(&mut b, dp, s, y, lz);
            fixed_output(&mut b, dp, variant, f)
        }
    };
    finish(b, out, variant, model, pipeline)
}

/// The reciprocal alone (`synth --design reciprocal`): input m (`m_in`, UQ1.P) widened or cut
/// to the spec's m, the spec's reciprocal, and y rounded to nearest in `out` (UQ1.P), products
/// tiled and stages cut as the unit's.
pub fn build_reciprocal(
    dp: &Spec,
    m_in: Format,
    out: Format,
    model: &DelayModel,
    pipeline: Pipeline,
    tiles: bool,
) -> Graph {
    let budget = model.budget(pipeline, || {
        build_reciprocal(dp, m_in, out, model, Pipeline::Min, false)
    });
    let mut b = Builder::new(model, budget, tiles, false);
    let input = b.push("m_port", Op::Input(Port::M), m_in, "input m, UQ1.P");
    let m = if m_in.frac_bits < dp.m.frac_bits {
        let shift = dp.m.frac_bits - m_in.frac_bits;
        let wide = b.shl(input, shift);
        b.push("m", Op::Slice(wide, 0), dp.m, "m at the reciprocal's bits")
    } else {
        b.round(
            "m",
            input,
            RoundMode::Truncate,
            dp.m,
            "m at the reciprocal's bits",
        )
    };
    b.tag(m, Signal::M);
    let y = reciprocal(&mut b, dp, m);
    let y_out = b.round(
        "y_out",
        y,
        RoundMode::Nearest,
        out,
        "y rounded to nearest at P bits",
    );
    finish(b, y_out, Variant::default(), model, pipeline)
}

/// s = c², exact; u = 1 − s, exact (s ≤ 1).
fn square(b: &mut Builder, dp: &Spec, c: NodeId) -> (NodeId, NodeId) {
    let w = dp.config.bits;
    let s = b.mul("s", c, c, dp.s, "s = c*c, exact");
    b.tag(s, Signal::S);
    let one = b.konst("one", 1u128 << (2 * w), dp.u);
    let u = b.push("u", Op::Sub(one, s), dp.u, "u = 1 - s, exact");
    b.tag(u, Signal::U);
    (s, u)
}

/// a = n·u rounded to nearest at G fraction bits (n·u by shift-and-add for a constant n).
fn scale(b: &mut Builder, dp: &Spec, variant: Variant, n: NodeId, u: NodeId) -> NodeId {
    let nu_format = dp.n.product(dp.u);
    let nu = match variant.constant_n {
        None => b.mul("nu", n, u, nu_format, "n*u, exact"),
        Some(raw) => shift_add(b, raw, u, nu_format),
    };
    let a = b.round(
        "a",
        nu,
        RoundMode::Nearest,
        dp.a,
        "a = n*u rounded to nearest",
    );
    b.tag(a, Signal::A)
}

/// b = a + c + (c >> 2), then d by the second shift-and-add (5b/4, or b + n/4 for the printed
/// form); both exact.
fn denominator(b: &mut Builder, dp: &Spec, c: NodeId, n: NodeId, a: NodeId) -> NodeId {
    let w = dp.config.bits;
    // c + c/4 = 5c at W + 2 fraction bits, one adder.
    let c4 = b.shl(c, 2);
    let c5 = b.add(
        "c5",
        c4,
        c,
        Format::new(dp.c.int_bits + 2, w + 2),
        "c + (c >> 2) = 5c at W+2 fraction bits",
    );
    let a_al = b.shl(a, dp.b.frac_bits - dp.a.frac_bits);
    let c5_al = b.shl(c5, dp.b.frac_bits - (w + 2));
    let bv = b.add("b", a_al, c5_al, dp.b, "b = a + c + (c >> 2), exact");
    b.tag(bv, Signal::B);
    let d = match dp.config.form {
        Form::Integral => {
            let b4 = b.shl(bv, 2);
            b.add(
                "d",
                b4,
                bv,
                dp.d,
                "d = b + (b >> 2) = 5b at 2 more fraction bits",
            )
        }
        Form::Printed => {
            let b_al = b.shl(bv, dp.d.frac_bits - dp.b.frac_bits);
            let n_al = b.shl(n, dp.d.frac_bits - (dp.n.frac_bits + 2));
            b.add("d", b_al, n_al, dp.d, "d = b + (n >> 2)")
        }
    };
    b.tag(d, Signal::D)
}

/// lz = max_exponent − e leading zeros (e = floor(log2 d), which the model's trace reports)
/// and m = d·2^−e = d << lz, truncated; returns (lz, m).
fn normalize(b: &mut Builder, dp: &Spec, d: NodeId) -> (NodeId, NodeId) {
    let e_format = Format::new(dp.e_bits, 0);
    let lz = b.push(
        "lz",
        Op::LeadingZeros(d),
        e_format,
        "leading zeros of d's integer part: max_exponent - e",
    );
    let norm = b.push(
        "norm",
        Op::ShlBy {
            x: d,
            amount: lz,
            max: dp.max_exponent,
        },
        Format::new(1, dp.d.width() - 1),
        "d << lz: the leading one at the top bit",
    );
    let m = b.round(
        "m",
        norm,
        RoundMode::Truncate,
        dp.m,
        "m = d * 2^-e, truncated",
    );
    (lz, b.tag(m, Signal::M))
}

/// r = y·2^−e (an exact shift into r's wider fraction), then f = s·r rounded to nearest.
fn quotient(b: &mut Builder, dp: &Spec, s: NodeId, y: NodeId, lz: NodeId) -> NodeId {
    let r = b.push(
        "r",
        Op::ShlBy {
            x: y,
            amount: lz,
            max: dp.max_exponent,
        },
        dp.r,
        "r = y * 2^-e, exact",
    );
    b.tag(r, Signal::R);
    let sr = b.mul("sr", s, r, dp.s.product(dp.r), "s*r, exact");
    let f = b.round(
        "f",
        sr,
        RoundMode::Nearest,
        dp.f,
        "f = s*r rounded to nearest",
    );
    b.tag(f, Signal::F)
}

/// out = coef·f rounded to nearest, then saturated at the format's maximum (no saturation
/// when the rounded product cannot exceed the format).
fn fixed_output(b: &mut Builder, dp: &Spec, variant: Variant, f: NodeId) -> NodeId {
    let full = times_coef(b, dp, variant, f, "cf", "coef*f, exact");
    let full_format = b.format(full);
    let from = full_format.frac_bits;
    let to = dp.out.frac_bits;
    // Every integer bit kept through the rounding, so the saturation sees an overflow.
    let kept_int = if to >= from {
        full_format.int_bits
    } else {
        full_format.int_bits + 1
    };
    if kept_int > dp.out.int_bits {
        let rounded = b.round(
            "out_rnd",
            full,
            RoundMode::Nearest,
            Format::new(kept_int, to),
            "rounded to nearest, every integer bit kept",
        );
        b.push(
            "out",
            Op::Saturate(rounded),
            dp.out,
            "saturate at the format's maximum, never wrap",
        )
    } else {
        b.round(
            "out",
            full,
            RoundMode::Nearest,
            dp.out,
            "out, rounded (cannot exceed its format)",
        )
    }
}

/// n·u for a constant n: shifted copies of u summed by a balanced tree of adders.
fn shift_add(b: &mut Builder, n: u64, u: NodeId, format: Format) -> NodeId {
    let bits: Vec<u32> = (0..64).filter(|i| n >> i & 1 == 1).collect();
    if bits.is_empty() {
        return b.konst("nu", 0, format);
    }
    // Raw code of n·u = Σ u << bit; terms are integral raw codes, the result takes `format`.
    let uf = b.format(u);
    let level: Vec<NodeId> = bits
        .iter()
        .map(|&bit| {
            let id = b.shl(u, bit);
            b.nodes[id].format = Format::new(uf.width() + bit, 0);
            id
        })
        .collect();
    let sum = b.sum_tree("nu_sum", level, format.width(), "shift-and-add term");
    b.push(
        "nu",
        Op::Slice(sum, 0),
        format,
        &format!("n*u for constant n = {n} by shift-and-add"),
    )
}

/// Tags the output and schedules the graph.
fn finish(
    mut b: Builder,
    out: NodeId,
    variant: Variant,
    model: &DelayModel,
    pipeline: Pipeline,
) -> Graph {
    b.tag(out, Signal::Out);
    let (nodes, budget) = (b.nodes, b.budget);
    let mut graph = Graph {
        nodes,
        output: out,
        schedule: Schedule::default(),
        variant,
    };
    graph.schedule = schedule::schedule(&graph, model, pipeline, budget);
    graph
}
