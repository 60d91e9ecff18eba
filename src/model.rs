//! The bit-accurate model: evaluates a [`Datapath`] stage by stage on raw integer codes, exactly
//! as the generated Verilog does. Every stage value is kept in a [`Trace`].

use crate::datapath::{Datapath, Signal};
use crate::reference::Form;

/// Every signal of one evaluation, as raw codes in the formats the datapath gives.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Trace {
    /// s = c².
    pub s: u128,
    /// u = 1 − s.
    pub u: u128,
    /// a = n·u, rounded.
    pub a: u128,
    /// b = a + c + c/4.
    pub b: u128,
    /// The denominator d.
    pub d: u128,
    /// e = floor(log2 d).
    pub e: u32,
    /// m = d·2^−e, truncated.
    pub m: u128,
    /// Table entry.
    pub y0: u128,
    /// Newton products q1.. (index k−1).
    pub q: [u128; 4],
    /// Newton estimates y1.. (index k−1).
    pub y: [u128; 4],
    /// r = y·2^−e.
    pub r: u128,
    /// f = s·r, rounded.
    pub f: u128,
    /// The output, rounded and saturated.
    pub out: u128,
    /// Whether the output was clamped at its maximum.
    pub saturated: bool,
}

impl Trace {
    /// The raw value of any signal.
    pub fn get(&self, signal: Signal) -> u128 {
        match signal {
            Signal::S => self.s,
            Signal::U => self.u,
            Signal::A => self.a,
            Signal::B => self.b,
            Signal::D => self.d,
            Signal::E => self.e as u128,
            Signal::M => self.m,
            Signal::Y0 => self.y0,
            Signal::Q(k) => self.q[k as usize - 1],
            Signal::Y(k) => self.y[k as usize - 1],
            Signal::R => self.r,
            Signal::F => self.f,
            Signal::Out => self.out,
        }
    }
}

/// Moves `x` from `from` to `to` fraction bits, rounding to nearest (ties up) when bits drop.
#[inline(always)]
pub fn round_nearest(x: u128, from: u32, to: u32) -> u128 {
    if to >= from {
        x << (to - from)
    } else {
        let shift = from - to;
        (x + (1u128 << (shift - 1))) >> shift
    }
}

/// Moves `x` from `from` to `to` fraction bits, truncating when bits drop.
#[inline(always)]
pub fn truncate(x: u128, from: u32, to: u32) -> u128 {
    if to >= from {
        x << (to - from)
    } else {
        x >> (from - to)
    }
}

/// Evaluates the pipeline on raw inputs: `c` in UQ1.W, `n` and `coef` in their datapath formats.
/// Inputs must be legal (c ≤ 1, n in range, coef within its format); the CLI and the vector
/// generator check that before calling.
#[inline]
pub fn evaluate(dp: &Datapath, c: u64, n: u64, coef: u64) -> Trace {
    let w = dp.config.bits;
    let c = c as u128;
    let n = n as u128;
    let mut t = Trace::default();

    // square: exact.
    t.s = c * c;
    t.u = (1u128 << (2 * w)) - t.s;

    // scale: one multiplier, rounded to G fraction bits.
    t.a = round_nearest(n * t.u, dp.u.frac_bits + dp.n.frac_bits, dp.a.frac_bits);

    // shift_add_c: b = a + (c + c/4); c + c/4 = 5c at W+2 fraction bits, exact.
    let bf = dp.b.frac_bits;
    t.b = (t.a << (bf - dp.a.frac_bits)) + ((5 * c) << (bf - (w + 2)));

    // shift_add_d.
    let df = dp.d.frac_bits;
    t.d = match dp.config.form {
        // b + b/4 = 5b at two more fraction bits.
        Form::Integral => 5 * t.b,
        // b + n/4, with n/4 = n at two more fraction bits.
        Form::Printed => (t.b << (df - bf)) + (n << (df - (dp.n.frac_bits + 2))),
    };

    // normalize: d ≥ 1, so its leading one is at or above the binary point.
    let lead = 127 - t.d.leading_zeros();
    t.e = lead - df;
    t.m = truncate(t.d, df + t.e, dp.m.frac_bits);

    // table: indexed by the top fraction bits of m.
    let index = (t.m >> (dp.m.frac_bits - dp.table_bits)) & ((1u128 << dp.table_bits) - 1);
    t.y0 = dp.table[index as usize] as u128;

    // Newton–Raphson: y ← y·(2 − m·y), both products truncated to the working precision.
    let p = dp.q.frac_bits;
    let mut y = t.y0;
    let mut y_frac = dp.y0.frac_bits;
    for k in 0..dp.newton_steps as usize {
        let q = (t.m * y) >> y_frac;
        t.q[k] = q;
        let two_minus_q = (2u128 << p) - q;
        y = (y * two_minus_q) >> y_frac;
        y_frac = p;
        t.y[k] = y;
    }

    // denormalize: r = y·2^−e, an exact shift into r's wider fraction.
    t.r = y << (dp.max_exponent - t.e);

    // product: f = s·r, rounded to nearest.
    t.f = round_nearest(t.s * t.r, dp.s.frac_bits + dp.r.frac_bits, dp.f.frac_bits);

    // output: coef·f rounded to nearest, clamped at the format's maximum.
    let full = round_nearest(
        coef as u128 * t.f,
        dp.coef.frac_bits + dp.f.frac_bits,
        dp.out.frac_bits,
    );
    let max = dp.out.max_raw();
    t.saturated = full > max;
    t.out = full.min(max);
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::datapath::Config;

    #[test]
    fn rounding_helpers() {
        assert_eq!(round_nearest(0b1011, 2, 0), 0b11); // 2.75 → 3
        assert_eq!(round_nearest(0b1010, 2, 0), 0b11); // 2.5 → 3 (ties up)
        assert_eq!(round_nearest(0b1001, 2, 0), 0b10); // 2.25 → 2
        assert_eq!(truncate(0b1011, 2, 0), 0b10);
        assert_eq!(round_nearest(3, 0, 2), 12);
    }

    #[test]
    fn peak_value_at_c_one() {
        let dp = Datapath::new(&Config::new(16, Form::Integral).unwrap()).unwrap();
        let one = 1u64 << 16;
        let coef_one = 1u64 << dp.coef.frac_bits;
        let t = evaluate(&dp, one, 7, coef_one);
        // u = 0, a = 0, b = 1.25, d = 1.5625, f = 0.64.
        assert_eq!(t.u, 0);
        assert_eq!(t.a, 0);
        assert_eq!(dp.d.value(t.d), 1.5625);
        assert!((dp.out.value(t.out) - 0.64).abs() <= dp.out.value(1));
    }
}
