//! The float output (docs/math.md §8): s normalized by c's leading zeros, times y, times the
//! coefficient, normalized again; the exponent is formed from the three counts and packed
//! above the fraction, and one rounding of the packed word carries into the exponent.

use super::builder::Builder;
use super::coef::times_coef;
use super::ir::{NodeId, Op, RoundMode, Variant};
use crate::datapath::format::{Format, Signal};
use crate::datapath::output::FloatLayout;
use crate::datapath::spec::{FloatPath, Spec, int_bits_for};

/// The float output's word from c, s = c², the reciprocal y of m and d's leading zeros `lz`,
/// stage by stage: normalized s, the scaled product, its normalization, the exponent, the
/// packed word and its rounding.
#[allow(clippy::too_many_arguments)]
pub(super) fn float_output(
    b: &mut Builder,
    dp: &Spec,
    path: FloatPath,
    variant: Variant,
    c: NodeId,
    s: NodeId,
    y: NodeId,
    lz: NodeId,
) -> NodeId {
    let (cz2, st) = normalized_s(b, dp.config.bits, path.work_frac, c, s);
    let ct = scaled_product(b, dp, variant, st, y, path.work_frac);
    let (lz2, mant) = normalized_product(b, ct);
    let eo = biased_exponent(b, dp, path, ct, lz, lz2, cz2);
    let pre = packed_word(b, path, eo, mant);
    rounded_word(b, path.layout, pre, ct)
}

/// The format of a leading-zero count of a value with `bits` bits below its top one.
fn count_format(bits: u32) -> Format {
    Format::new(int_bits_for(bits as f64).max(1), 0)
}

/// s·2^(2·cz) ∈ [1, 4) for c ≠ 0, cz = leading zeros of c, truncated to `work` fraction bits;
/// returns (2·cz, the normalized s).
fn normalized_s(b: &mut Builder, w: u32, work: u32, c: NodeId, s: NodeId) -> (NodeId, NodeId) {
    let c_raw = b.push(
        "c_raw",
        Op::Slice(c, 0),
        Format::new(w + 1, 0),
        "c's raw code",
    );
    let cz = b.push(
        "cz",
        Op::LeadingZeros(c_raw),
        count_format(w),
        "leading zeros of c (c = 0 counts as c = 2^-W)",
    );
    let cz_format = b.format(cz);
    let cz2 = b.push(
        "cz2",
        Op::Shl(cz, 1),
        Format::new(cz_format.width() + 1, 0),
        "2 * cz: s's shift",
    );
    let sn = b.push(
        "sn",
        Op::ShlBy {
            x: s,
            amount: cz2,
            max: 2 * w,
        },
        Format::new(2, 2 * w),
        "s << 2cz, in [1, 4)",
    );
    let st = b.round(
        "st",
        sn,
        RoundMode::Truncate,
        Format::new(2, work),
        "normalized s, truncated",
    );
    (cz2, st)
}

/// ct = coef·t with t = st·y truncated to `work` fraction bits (t is the float path's f).
fn scaled_product(
    b: &mut Builder,
    dp: &Spec,
    variant: Variant,
    st: NodeId,
    y: NodeId,
    work: u32,
) -> NodeId {
    let yf = b.format(y);
    let t = b.mul(
        "t",
        st,
        y,
        Format::new(2 + yf.int_bits, work + yf.frac_bits),
        "t = st * y, exact",
    );
    let tt = b.round(
        "tt",
        t,
        RoundMode::Truncate,
        Format::new(2, work),
        "t in (1/2, 4), truncated",
    );
    b.tag(tt, Signal::F);
    times_coef(b, dp, variant, tt, "ct", "coef * tt, exact")
}

/// ct's raw code shifted until its leading one is the top bit; returns (the shift lz2, the
/// shifted code).
fn normalized_product(b: &mut Builder, ct: NodeId) -> (NodeId, NodeId) {
    let wct = b.format(ct).width();
    let ct_raw = b.push(
        "ct_raw",
        Op::Slice(ct, 0),
        Format::new(wct, 0),
        "ct's raw code",
    );
    let lz2 = b.push(
        "lz2",
        Op::LeadingZeros(ct_raw),
        count_format(wct - 1),
        "leading zeros of ct",
    );
    let mant = b.push(
        "mant",
        Op::ShlBy {
            x: ct_raw,
            amount: lz2,
            max: wct - 1,
        },
        Format::new(wct, 0),
        "ct << lz2: its leading one at the top bit",
    );
    (lz2, mant)
}

/// The biased exponent plus the subnormal offset: F ≈ ct·2^−(2cz + e), so it is
/// K + lz − lz2 − 2cz with K = (integer bits of ct − 1) − max_exponent + bias (+ offset).
#[allow(clippy::too_many_arguments)]
fn biased_exponent(
    b: &mut Builder,
    dp: &Spec,
    path: FloatPath,
    ct: NodeId,
    lz: NodeId,
    lz2: NodeId,
    cz2: NodeId,
) -> NodeId {
    let ctf = b.format(ct);
    let k = ctf.int_bits as i64 - 1 - dp.max_exponent as i64
        + path.layout.bias as i64
        + path.offset as i64;
    assert!(k >= 0, "the exponent's constant is non-negative");
    let sum = Format::new(path.sum_bits, 0);
    let kc = b.konst("exp_base", k as u128, sum);
    let up = b.add("exp_up", kc, lz, sum, "K + lz");
    let down = b.add(
        "exp_down",
        lz2,
        cz2,
        Format::new(b.format(lz2).width().max(b.format(cz2).width()) + 1, 0),
        "lz2 + 2cz",
    );
    b.push(
        "exp_biased",
        Op::Sub(up, down),
        sum,
        "biased exponent (plus the subnormal offset)",
    )
}

/// The exponent field above the fraction (with its guard bits), before the rounding; where
/// some outputs are subnormal, those get exponent field 0 and a shifted significand.
fn packed_word(b: &mut Builder, path: FloatPath, eo: NodeId, mant: NodeId) -> NodeId {
    let (p, g) = (path.layout.frac_bits, path.guard);
    let wct = b.format(mant).width();
    let frac = b.push(
        "frac_g",
        Op::Slice(mant, wct - 1 - (p + g)),
        Format::new(p + g, 0),
        "fraction below the leading one, with guard bits",
    );
    if path.subnormal_path {
        return subnormal_or_normal(b, path, eo, frac, mant);
    }
    let field = Format::new(path.layout.exp_bits, 0);
    let packed_format = Format::new(path.layout.exp_bits + p, g);
    let e_field = b.push("exp_field", Op::Slice(eo, 0), field, "exponent field");
    b.push(
        "word",
        Op::Concat(e_field, frac),
        packed_format,
        "exponent and fraction",
    )
}

/// The packed word where the exponent may fall below the smallest normal: the normal word,
/// or exponent field 0 with the significand (its leading one included) shifted right by the
/// shortfall, clamped where the fraction is 0 anyway.
fn subnormal_or_normal(
    b: &mut Builder,
    path: FloatPath,
    eo: NodeId,
    frac: NodeId,
    mant: NodeId,
) -> NodeId {
    let (p, g) = (path.layout.frac_bits, path.guard);
    let wct = b.format(mant).width();
    let sum = Format::new(path.sum_bits, 0);
    let field = Format::new(path.layout.exp_bits, 0);
    let packed_format = Format::new(path.layout.exp_bits + p, g);
    let off = b.konst("exp_offset", path.offset as u128, sum);
    let sub = b.push(
        "subnormal",
        Op::Ge(off, eo),
        Format::new(1, 0),
        "the exponent is below the smallest normal",
    );
    let e_field = b.push("exp_field", Op::Sub(eo, off), field, "exponent field");
    let normal = b.push(
        "word_normal",
        Op::Concat(e_field, frac),
        packed_format,
        "exponent and fraction",
    );
    let off1 = b.konst("exp_offset1", path.offset as u128 + 1, sum);
    let shift = b.push(
        "sub_shift_raw",
        Op::Sub(off1, eo),
        sum,
        "1 - biased exponent",
    );
    let shift_bits = int_bits_for((p + g + 1) as f64);
    let shift = b.push(
        "sub_shift",
        Op::Saturate(shift),
        Format::new(shift_bits, 0),
        "clamped: beyond p+g+1 the fraction is 0",
    );
    let hidden = b.push(
        "mant_h",
        Op::Slice(mant, wct - 1 - (p + g)),
        Format::new(p + g + 1, 0),
        "significand with its leading one",
    );
    let shifted = b.push(
        "mant_sub",
        Op::ShrBy {
            x: hidden,
            amount: shift,
            max: (1 << shift_bits) - 1,
        },
        Format::new(p + g + 1, 0),
        "the subnormal's significand",
    );
    b.push(
        "word",
        Op::Select {
            sel: sub,
            yes: shifted,
            no: normal,
        },
        packed_format,
        "subnormal (exponent field 0) or normal",
    )
}

/// The packed word rounded to nearest once (the carry moves into the exponent), or exact
/// zero when ct is 0.
fn rounded_word(b: &mut Builder, layout: FloatLayout, pre: NodeId, ct: NodeId) -> NodeId {
    let word = Format::new(layout.width(), 0);
    let rounded = b.push(
        "rounded",
        Op::Round(pre, RoundMode::Nearest),
        word,
        "rounded to nearest; the carry moves into the exponent",
    );
    let nonzero = b.push(
        "nonzero",
        Op::NonZero(ct),
        Format::new(1, 0),
        "ct = 0 only when c = 0 or coef = 0",
    );
    let zero = b.konst("zero", 0, word);
    b.push(
        "out",
        Op::Select {
            sel: nonzero,
            yes: rounded,
            no: zero,
        },
        word,
        "out: exact zero, or the rounded float",
    )
}
