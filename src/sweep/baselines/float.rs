//! The divides in a float output format: the shape of their widths and constants
//! ([`FloatShape`]), the model both the pipelined and the naive float divide compute
//! ([`float_division`]) and the exact answer it is checked against ([`float_reference`]).

use super::DivideShape;
use super::divide_shape;
use crate::datapath::Datapath;
use crate::datapath::int_bits_for;
use crate::datapath::output::{Encoding, FloatLayout};
use crate::math::reference::Form;
use crate::verify::contract::Input;
use serde::Serialize;

/// Widths and constants of the pipelined divide (d) in a float output format (see the
/// template): the numerator N = coef·s and the denominator D of (a), unshifted, so that the
/// output's value is N/D · 2^(df − kf − sf); each is normalized by its leading zeros in `lw`
/// bits, and the biased exponent is formed plus `offset` so that it never wraps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, schemars::JsonSchema)]
pub struct FloatShape {
    /// The unit's output layout (read from the datapath, never re-derived).
    pub layout: FloatLayout,
    /// The operand widths of (a) (its shifts are not used here).
    pub base: DivideShape,
    /// Width of N = coef·s.
    pub numw: u32,
    /// Width of the normalized operands: max(N's width, D's width).
    pub lw: u32,
    /// Width of a leading-zero count of an `lw`-bit value.
    pub lzw: u32,
    /// Added to the biased exponent E: eo = E + offset ≥ 0 for every input.
    pub offset: u32,
    /// eo when both operands have the same leading zeros and N ≥ D after normalization.
    pub exp_base: u32,
    /// Width of eo.
    pub ew: u32,
    /// Width of the packed word before its rounding's carry is clamped.
    pub pw: u32,
    /// Width of the subnormal shift (0 when the layout has no subnormals).
    pub shw: u32,
    /// The largest finite code of the layout (what an overflow saturates to).
    pub max_code: u128,
}

/// The shape of the float pipelined divide, `None` when the unit's output is fixed point.
pub fn float_shape(dp: &Datapath) -> Option<FloatShape> {
    let Encoding::Float(layout) = dp.encoding else {
        return None;
    };
    let base = divide_shape(dp, false);
    let numw = dp.coef.width() + base.sw;
    let lw = numw.max(base.dw);
    let lzw = int_bits_for(lw as f64);
    // V = N/D · 2^g; with both normalized in lw bits, E = g + bias + lzd − lzn − [Nn < Dn].
    let g = base.df as i64 - dp.coef.frac_bits as i64 - base.sf as i64;
    let plain = g + i64::from(layout.bias);
    // lzn ≤ lw and the compare takes one more: the offset keeps eo ≥ 0 even then.
    let offset = (lw as i64 + 1 - plain).max(0) as u32;
    let exp_base = (plain + i64::from(offset)) as u32;
    let ew = int_bits_for(f64::from(exp_base + lw));
    let p = layout.frac_bits;
    let top = (1u128 << layout.exp_bits) - 1 - u128::from(layout.sign_bit && layout.subnormals);
    Some(FloatShape {
        layout,
        base,
        numw,
        lw,
        lzw,
        offset,
        exp_base,
        ew,
        pw: ew + p + 1,
        shw: if layout.subnormals {
            int_bits_for(f64::from(p + 2))
        } else {
            0
        },
        max_code: (top << p) | ((1u128 << p) - 1),
    })
}

/// N = coef·s and D of the divide baselines, unshifted (the exact square).
fn float_operands(dp: &Datapath, base: &DivideShape, input: Input) -> (u128, u128) {
    let c = input.c as u128;
    let s = c * c;
    let u = (1u128 << base.sf) - s;
    let n = input.n as u128;
    let a = n * u;
    let cterm = c << base.c_shift;
    let d = match dp.config.form {
        Form::Integral => 20 * a + 25 * cterm,
        Form::Printed => 4 * a + (n << base.n_shift) + 5 * cterm,
    };
    (input.coef as u128 * s, d)
}

/// Leading zeros of `x` in a `w`-bit field.
fn leading_zeros_in(x: u128, w: u32) -> u32 {
    x.leading_zeros() - (128 - w)
}

/// The model of the float pipelined divide, stage by stage as the template computes it:
/// leading zeros, normalization, the compare that fixes the leading quotient bit, p + 1
/// restoring steps, then the subnormal shift, the rounding to nearest even with sticky, the
/// clamp at the largest finite code and the exact zero. Returns (word, clamped).
pub fn float_division(dp: &Datapath, shape: &FloatShape, input: Input) -> (u128, bool) {
    let (num, den) = float_operands(dp, &shape.base, input);
    let lw = shape.lw;
    let mask = |x: u128, w: u32| x & ((1u128 << w) - 1);
    // Stages 1-2: the counts, then the shifts.
    let lzn = leading_zeros_in(num, lw);
    let lzd = leading_zeros_in(den, lw);
    let nn = mask(num << lzn, lw);
    let dn = mask(den << lzd, lw);
    // Stage 3: the leading quotient bit is 1 once x = nn or 2·nn is in [dn, 2·dn).
    let lt = nn < dn;
    let x = if lt { nn << 1 } else { nn };
    let mut rem = mask(x.wrapping_sub(dn), lw);
    let eo = mask(
        (u128::from(shape.exp_base) + u128::from(lzd))
            .wrapping_sub(u128::from(lzn) + u128::from(lt)),
        shape.ew,
    );
    // Stages 4..: p + 1 restoring steps.
    let p = shape.layout.frac_bits;
    let mut sig = 1u128;
    for _ in 0..=p {
        let trial = rem << 1;
        let take = trial >= dn;
        rem = mask(if take { trial - dn } else { trial }, lw);
        sig = (sig << 1) | u128::from(take);
    }
    // The rounding stage.
    let off = u128::from(shape.offset);
    let sub = eo <= off;
    if sub && !shape.layout.subnormals {
        // Below the smallest normal (no legal input of such a layout comes here): zero.
        return (0, false);
    }
    let sh = if sub {
        (off + 1 - eo).min(u128::from(p + 2)) as u32
    } else {
        0
    };
    let sig_sh = sig >> sh;
    let lost = (sig_sh << sh) != sig;
    let sticky = rem != 0 || lost;
    let field = if sub { 0 } else { eo - off - 1 };
    let pre = mask((field << p) + (sig_sh >> 1), shape.pw);
    let inc = (sig_sh & 1 == 1) && (pre & 1 == 1 || sticky);
    let word = pre + u128::from(inc);
    if num == 0 {
        (0, false)
    } else if word > shape.max_code {
        (shape.max_code, true)
    } else {
        (word, false)
    }
}

/// The exact answer the float divide is checked against, by plain integer division: the
/// value N/D · 2^g rounded once to the nearest code (ties to even) of the layout, with its
/// subnormals, clamped at the largest finite code; zero for N = 0. Panics where the scaled
/// operands do not fit 128 bits (W up to about 16 at p = 23).
pub fn float_reference(dp: &Datapath, shape: &FloatShape, input: Input) -> u128 {
    let (num, den) = float_operands(dp, &shape.base, input);
    if num == 0 {
        return 0;
    }
    let l = shape.layout;
    let p = l.frac_bits as i64;
    let g = i64::from(shape.exp_base) - i64::from(shape.offset) - i64::from(l.bias);
    // e = floor(log2(N/D)) + g.
    let bits = |x: u128| 128 - i64::from(x.leading_zeros());
    let mut e = bits(num) - bits(den);
    let ge = |k: i64| {
        // N ≥ D·2^k
        if k >= 0 {
            num >= den << k
        } else {
            num << -k >= den
        }
    };
    if !ge(e) {
        e -= 1;
    }
    let e = e + g;
    let min_e = i64::from(l.min_exponent());
    if e < min_e && !l.subnormals {
        return 0;
    }
    let et = e.max(min_e);
    // q = N·2^(g + p − et) / D, rounded to nearest even.
    let k = g + p - et;
    let shl = |x: u128, k: i64| {
        assert!(k < 126, "fits 128 bits");
        let y = x << k;
        assert!(y >> k == x && y.leading_zeros() > 1, "fits 128 bits");
        y
    };
    let (a, b) = if k >= 0 {
        (shl(num, k), den)
    } else {
        (num, shl(den, -k))
    };
    let (mut q, r) = (a / b, a % b);
    if 2 * r > b || (2 * r == b && q & 1 == 1) {
        q += 1;
    }
    let code = (((et + i64::from(l.bias) - 1) as u128) << p) + q;
    code.min(shape.max_code)
}
