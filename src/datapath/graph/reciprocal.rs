//! The reciprocal y ≈ 1/m (docs/math.md): a seed table refined by Newton–Raphson steps (with
//! the narrow-offset update where the range analysis allows it), a digit recurrence, a
//! multipartite table or a piecewise polynomial.

use super::builder::Builder;
use super::ir::{NodeId, Op, RoundMode};
use crate::datapath::format::{Format, Signal};
use crate::datapath::spec::{MultipartiteReciprocal, PolyReciprocal, Spec, TableReciprocal};

/// y ≈ 1/m by the spec's method: the digit recurrence when it has quotient bits, else the
/// table seed and the Newton steps. The result is tagged as the last estimate.
pub(super) fn reciprocal(b: &mut Builder, dp: &Spec, m: NodeId) -> NodeId {
    match &dp.approx {
        Some(TableReciprocal::Poly(poly)) => return polynomial(b, poly, m),
        Some(TableReciprocal::Multipartite(table)) => return multipartite(b, table, m),
        None => {}
    }
    if dp.digit_bits > 0 {
        return digit_recurrence(b, m, dp.digit_bits, dp.y0);
    }
    let mut y = table_seed(b, dp, m);
    for k in 1..=dp.newton_steps {
        y = newton_step(b, dp, k, m, y);
    }
    y
}

/// The table seed y0 ≈ 1/m, indexed by m's top fraction bits.
fn table_seed(b: &mut Builder, dp: &Spec, m: NodeId) -> NodeId {
    let index = b.push(
        "table_index",
        Op::Slice(m, dp.m.frac_bits - dp.table_bits),
        Format::new(dp.table_bits, 0),
        "top fraction bits of m",
    );
    let y0 = b.push(
        "y0",
        Op::Table {
            index,
            entries: dp.table.clone(),
        },
        dp.y0,
        "y0 = table[m]",
    );
    b.tag(y0, Signal::Y0)
}

/// Newton–Raphson step k: q = m·y, y ← y·(2 − q), both truncated to p fraction bits; the
/// product y·(2 − q) by the narrow offset where the spec gives one.
fn newton_step(b: &mut Builder, dp: &Spec, k: u32, m: NodeId, y: NodeId) -> NodeId {
    let p = dp.q.frac_bits;
    let yf = b.format(y);
    let prev = b.nodes[y].name.clone();
    let mq = b.mul(
        &format!("mq{k}"),
        m,
        y,
        Format::new(2, p + yf.frac_bits),
        &format!("m*{prev}, exact"),
    );
    let q = b.round(
        &format!("q{k}"),
        mq,
        RoundMode::Truncate,
        dp.q,
        &format!("q{k} = m*{prev}, truncated"),
    );
    b.tag(q, Signal::Q(k as u8));
    let prod_format = Format::new(yf.int_bits + 2, yf.frac_bits + p);
    let prod = match dp.newton_offset_bits[k as usize - 1] {
        Some(bits) => newton_offset_update(b, k, y, q, p, bits, prod_format),
        None => {
            let two = b.konst(&format!("two{k}"), 2u128 << p, Format::new(2, p));
            let tmq = b.push(
                &format!("two_minus_q{k}"),
                Op::Sub(two, q),
                Format::new(2, p),
                &format!("2 - q{k}"),
            );
            b.mul(
                &format!("yq{k}"),
                y,
                tmq,
                prod_format,
                &format!("{prev}*(2 - q{k}), exact"),
            )
        }
    };
    let y = b.round(
        &format!("y{k}"),
        prod,
        RoundMode::Truncate,
        dp.y,
        &format!("y{k} = {prev}*(2 - q{k}), truncated"),
    );
    b.tag(y, Signal::Y(k as u8))
}

/// y·(2 − q) exactly, as y·(1 − 2^(j−p)) + y·o with the narrow offset o = 1 − q + 2^(j−p)
/// (`bits` = j + 1 wide): a y × o product instead of y × (2 − q). The range analysis keeps
/// |1 − q| < 2^(j−1−p), so o is fixed by the low j + 1 bits L of q alone: o = (L with its low j
/// bits inverted) + 1, the + 1 folded into the y·(…) term ([`Spec::newton_offset_bits`]).
fn newton_offset_update(
    b: &mut Builder,
    k: u32,
    y: NodeId,
    q: NodeId,
    p: u32,
    bits: u32,
    format: Format,
) -> NodeId {
    let j = bits - 1;
    let prev = b.nodes[y].name.clone();
    let low = b.push(
        &format!("q{k}_low"),
        Op::Slice(q, 0),
        Format::new(bits, 0),
        &format!("|1 - q{k}| < 2^-{}: its low {bits} bits fix it", p - j + 1),
    );
    let flipped = b.push(
        &format!("offset{k}_m1"),
        Op::Xor(low, (1u128 << j) - 1),
        Format::new(bits, 0),
        &format!("o - 2^-{p} = 1 - q{k} + 2^-{} - 2^-{p}", p - j),
    );
    let width = b.format(y).width() + p + 2;
    let raw = Format::new(width, 0);
    let yp = b.shl(y, p);
    let yj = b.shl(y, j);
    let base_hi = b.push(
        &format!("base{k}_hi"),
        Op::Sub(yp, yj),
        raw,
        &format!("{prev}*(1 - 2^-{})", p - j),
    );
    let base = b.add(
        &format!("base{k}"),
        base_hi,
        y,
        raw,
        &format!("{prev}*(1 - 2^-{} + 2^-{p})", p - j),
    );
    let corr_format = Format::new(b.format(y).width() + bits, 0);
    let corr = b.mul(
        &format!("corr{k}"),
        y,
        flipped,
        corr_format,
        &format!("{prev}*(o - 2^-{p})"),
    );
    let sum = b.add(
        &format!("yq{k}_raw"),
        base,
        corr,
        raw,
        &format!("{prev}*(2 - q{k}), exact"),
    );
    b.push(
        &format!("yq{k}"),
        Op::Slice(sum, 0),
        format,
        "the raw product in its format",
    )
}

/// y = 1/m to `bits` fraction bits by radix-2 restoring division of 1 by m: one quotient bit
/// per compare-and-subtract, the remainder (below m, so 2·rem < 4) carried in m's raw scale.
fn digit_recurrence(b: &mut Builder, m: NodeId, bits: u32, format: Format) -> NodeId {
    let mf = b.format(m);
    let rem_format = Format::new(2, mf.frac_bits);
    let one = b.konst("rem0", 1u128 << mf.frac_bits, rem_format);
    // q0 = 1 only at m = 1 (then every later bit is 0).
    let q0 = b.push(
        "qd0",
        Op::Ge(one, m),
        Format::new(1, 0),
        "quotient bit 0: 1 >= m",
    );
    let diff = b.push(
        "remd0_sub",
        Op::Sub(one, m),
        rem_format,
        "1 - m (used when 1 >= m)",
    );
    let mut rem = b.push(
        "remd0",
        Op::Select {
            sel: q0,
            yes: diff,
            no: one,
        },
        rem_format,
        "remainder after bit 0",
    );
    let mut acc = q0;
    for i in 1..=bits {
        let two = b.push(
            &format!("remd{i}_x2"),
            Op::Shl(rem, 1),
            rem_format,
            &format!("2 * remainder {}", i - 1),
        );
        let q = b.push(
            &format!("qd{i}"),
            Op::Ge(two, m),
            Format::new(1, 0),
            &format!("quotient bit {i}: 2*rem >= m"),
        );
        acc = b.push(
            &format!("yd{i}"),
            Op::Concat(acc, q),
            Format::new(1, i),
            &format!("quotient bits 0..{i}"),
        );
        if i < bits {
            let sub = b.push(
                &format!("remd{i}_sub"),
                Op::Sub(two, m),
                rem_format,
                "2*rem - m (used when 2*rem >= m)",
            );
            rem = b.push(
                &format!("remd{i}"),
                Op::Select {
                    sel: q,
                    yes: sub,
                    no: two,
                },
                rem_format,
                &format!("remainder after bit {i}"),
            );
        }
    }
    debug_assert_eq!(b.format(acc), format);
    let y = b.push(
        "y0",
        Op::Slice(acc, 0),
        format,
        "y0 = 1/m by digit recurrence, truncated",
    );
    b.tag(y, Signal::Y0)
}

/// y = c0 − τ·2^−k·(C1 − C2·τ'·2^−k) (degree 2) or c0 − τ·2^−k·C1 (degree 1), the
/// coefficients sliced from one table word indexed by m's top k fraction bits, each product
/// truncated ([`PolyReciprocal`]). The 2^−k factors are the products' extra fraction bits.
fn polynomial(b: &mut Builder, poly: &PolyReciprocal, m: NodeId) -> NodeId {
    let k = poly.index_bits;
    let t = poly.tau_bits;
    let (w0, w1) = (poly.c0.width(), poly.c1.width());
    let index = b.push(
        "poly_index",
        Op::Slice(m, t),
        Format::new(k, 0),
        "segment: the top fraction bits of m",
    );
    let entry = b.push(
        "coeffs",
        Op::Table {
            index,
            entries: poly.entries.clone(),
        },
        Format::new(poly.entry_bits(), 0),
        "coefficient word: c0 | C1 | C2 of the segment",
    );
    let c0 = b.push(
        "c0",
        Op::Slice(entry, 0),
        poly.c0,
        "c0: 1/m at the segment's start",
    );
    let c1 = b.push(
        "c1",
        Op::Slice(entry, w0),
        poly.c1,
        "C1: the slope, times 2^k",
    );
    let tau = b.push(
        "tau",
        Op::Slice(m, 0),
        Format::new(0, t),
        "tau: m's fraction bits below the segment",
    );
    let s1 = if poly.degree == 2 {
        let c2 = b.push(
            "c2",
            Op::Slice(entry, w0 + w1),
            poly.c2,
            "C2: the curvature, times 2^2k",
        );
        let tau2 = b.push(
            "tau_hi",
            Op::Slice(m, t - poly.tau2_bits),
            Format::new(0, poly.tau2_bits),
            "the top bits of tau, enough for the C2 term",
        );
        let p1 = b.mul(
            "c2_tau",
            c2,
            tau2,
            Format::new(0, poly.c2.frac_bits + poly.tau2_bits + k),
            &format!("C2*tau_hi*2^-{k}, exact"),
        );
        let p1 = b.round(
            "c2_tau_t",
            p1,
            RoundMode::Truncate,
            Format::new(0, poly.c1.frac_bits),
            "truncated to C1's bits",
        );
        b.push(
            "s1",
            Op::Sub(c1, p1),
            poly.c1,
            &format!("s1 = C1 - C2*tau_hi*2^-{k}"),
        )
    } else {
        c1
    };
    let p2 = b.mul(
        "s1_tau",
        s1,
        tau,
        Format::new(0, poly.c1.frac_bits + t + k),
        &format!("{}*tau*2^-{k}, exact", b.nodes[s1].name),
    );
    let p2 = b.round(
        "s1_tau_t",
        p2,
        RoundMode::Truncate,
        Format::new(0, poly.c0.frac_bits),
        "truncated to y's bits",
    );
    let y = b.push(
        "y0",
        Op::Sub(c0, p2),
        poly.c0,
        "y0 = 1/m by the segment's polynomial",
    );
    b.tag(y, Signal::Y0)
}

/// y = TIV(A) − Σ TO_i(C_i, B_i) ([`MultipartiteReciprocal`]): A the top α fraction bits of m;
/// each offset table indexed by its C (top bits) and B (a field of m). The offsets are codes in
/// units of y's last bit, held as integers of their entries' width.
fn multipartite(b: &mut Builder, table: &MultipartiteReciprocal, m: NodeId) -> NodeId {
    let f = b.format(m).frac_bits;
    let index = b.push(
        "tiv_index",
        Op::Slice(m, f - table.tiv_bits),
        Format::new(table.tiv_bits, 0),
        "A: the top fraction bits of m",
    );
    let tiv = b.push(
        "tiv",
        Op::Table {
            index,
            entries: table.tiv.clone(),
        },
        table.y,
        "initial value of the segment",
    );
    let mut sum: Option<(NodeId, u64)> = None;
    for (i, o) in table.offsets.iter().enumerate() {
        let i = i + 1;
        let c = b.push(
            &format!("to{i}_c"),
            Op::Slice(m, f - o.c_bits),
            Format::new(o.c_bits, 0),
            "C: the top bits of m that pick the slope",
        );
        let field = b.push(
            &format!("to{i}_b"),
            Op::Slice(m, o.b_lo),
            Format::new(o.b_bits, 0),
            &format!("B: bits {}..{} of m's fraction", o.b_lo, o.b_lo + o.b_bits),
        );
        let idx = b.push(
            &format!("to{i}_index"),
            Op::Concat(c, field),
            Format::new(o.c_bits + o.b_bits, 0),
            "C and B",
        );
        let offset = b.push(
            &format!("to{i}"),
            Op::Table {
                index: idx,
                entries: o.entries.clone(),
            },
            Format::new(o.entry_bits, 0),
            &format!("offset: slope(C)*B in units of 2^-{}", table.y.frac_bits),
        );
        let max = o.entries.iter().copied().max().unwrap_or(0);
        sum = Some(match sum {
            None => (offset, max),
            Some((acc, acc_max)) => {
                let total = acc_max + max;
                let bits = 64 - total.leading_zeros();
                let id = b.add(
                    &format!("offsets{i}"),
                    acc,
                    offset,
                    Format::new(bits.max(1), 0),
                    &format!("offset tables 1..{i}, summed"),
                );
                (id, total)
            }
        });
    }
    let (offsets, _) = sum.expect("at least one offset table");
    let y = b.push(
        "y0",
        Op::Sub(tiv, offsets),
        table.y,
        "y0 = TIV - the offsets",
    );
    b.tag(y, Signal::Y0)
}
