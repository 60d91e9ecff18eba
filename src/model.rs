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

/// A register value as the evaluation holds it: `u64` when every signal of the datapath fits
/// in 64 bits (W ≤ 31), `u128` otherwise. Products are always formed in `u128`; with `u64`
/// operands that is one widening multiply.
trait Word: Copy {
    fn wide(self) -> u128;
    fn narrow(x: u128) -> Self;
    /// Position of the leading one (the value is non-zero).
    fn leading_one(self) -> u32;
}

impl Word for u64 {
    #[inline(always)]
    fn wide(self) -> u128 {
        self as u128
    }
    #[inline(always)]
    fn leading_one(self) -> u32 {
        63 - self.leading_zeros()
    }
    #[inline(always)]
    fn narrow(x: u128) -> Self {
        x as u64
    }
}

impl Word for u128 {
    #[inline(always)]
    fn wide(self) -> u128 {
        self
    }
    #[inline(always)]
    fn narrow(x: u128) -> Self {
        x
    }
    #[inline(always)]
    fn leading_one(self) -> u32 {
        127 - self.leading_zeros()
    }
}

/// x·y moved from `from` to `to` fraction bits, rounding to nearest or truncating. When the
/// datapath says the product fits in 63 bits it is formed in 64-bit arithmetic: same value,
/// fewer instructions.
#[inline(always)]
fn product<T: Word>(x: T, y: T, from: u32, to: u32, narrow: bool, nearest: bool) -> u128 {
    if narrow {
        let p = (x.wide() as u64) * (y.wide() as u64);
        let v = if to >= from {
            p << (to - from)
        } else {
            let shift = from - to;
            if nearest {
                (p + (1u64 << (shift - 1))) >> shift
            } else {
                p >> shift
            }
        };
        v as u128
    } else {
        let p = x.wide() * y.wide();
        if nearest {
            round_nearest(p, from, to)
        } else {
            truncate(p, from, to)
        }
    }
}

/// Evaluates the pipeline on raw inputs: `c` in UQ1.W, `n` and `coef` in their datapath formats.
/// Inputs must be legal (c ≤ 1, n in range, coef within its format); the CLI and the vector
/// generator check that before calling.
#[inline]
pub fn evaluate(dp: &Datapath, c: u64, n: u64, coef: u64) -> Trace {
    if dp.signals_fit_u64() {
        evaluate_in::<u64>(dp, c, n, coef)
    } else {
        evaluate_in::<u128>(dp, c, n, coef)
    }
}

#[inline(always)]
fn evaluate_in<T: Word>(dp: &Datapath, c: u64, n: u64, coef: u64) -> Trace {
    let w = dp.config.bits;
    let c = T::narrow(c as u128);
    let n = T::narrow(n as u128);
    let np = dp.narrow;

    // square: exact.
    let s = T::narrow(product(c, c, 0, 0, np.square, false));
    let u = T::narrow((1u128 << (2 * w)) - s.wide());

    // scale: one multiplier, rounded to G fraction bits.
    let a = T::narrow(product(
        n,
        u,
        dp.u.frac_bits + dp.n.frac_bits,
        dp.a.frac_bits,
        np.scale,
        true,
    ));

    // shift_add_c: b = a + (c + c/4); c + c/4 = 5c at W+2 fraction bits, exact.
    let bf = dp.b.frac_bits;
    let b = T::narrow((a.wide() << (bf - dp.a.frac_bits)) + ((5 * c.wide()) << (bf - (w + 2))));

    // shift_add_d.
    let df = dp.d.frac_bits;
    let d = T::narrow(match dp.config.form {
        // b + b/4 = 5b at two more fraction bits.
        Form::Integral => 5 * b.wide(),
        // b + n/4, with n/4 = n at two more fraction bits.
        Form::Printed => (b.wide() << (df - bf)) + (n.wide() << (df - (dp.n.frac_bits + 2))),
    });

    // normalize: d ≥ 1, so its leading one is at or above the binary point.
    let lead = d.leading_one();
    let e = lead - df;
    let m = T::narrow(truncate(d.wide(), df + e, dp.m.frac_bits));

    // table: indexed by the top fraction bits of m.
    let index = (m.wide() >> (dp.m.frac_bits - dp.table_bits)) as usize & (dp.table.len() - 1);
    let y0 = T::narrow(dp.table[index] as u128);

    // Newton–Raphson: y ← y·(2 − m·y), both products truncated to the working precision.
    let p = dp.q.frac_bits;
    let mut q_trace = [0u128; 4];
    let mut y_trace = [0u128; 4];
    let mut y = y0;
    let mut y_frac = dp.y0.frac_bits;
    for k in 0..dp.newton_steps as usize {
        let q = T::narrow(product(m, y, y_frac, 0, np.newton_mul, false));
        let two_minus_q = T::narrow((2u128 << p) - q.wide());
        y = T::narrow(product(y, two_minus_q, y_frac, 0, np.newton_update, false));
        y_frac = p;
        q_trace[k] = q.wide();
        y_trace[k] = y.wide();
    }

    // denormalize: r = y·2^−e, an exact shift into r's wider fraction.
    let r = T::narrow(y.wide() << (dp.max_exponent - e));

    // product: f = s·r, rounded to nearest.
    let f = T::narrow(product(
        s,
        r,
        dp.s.frac_bits + dp.r.frac_bits,
        dp.f.frac_bits,
        np.product,
        true,
    ));

    // output: coef·f rounded to nearest, clamped at the format's maximum.
    let full = product(
        T::narrow(coef as u128),
        f,
        dp.coef.frac_bits + dp.f.frac_bits,
        dp.out.frac_bits,
        np.output,
        true,
    );
    let max = dp.out.max_raw();
    Trace {
        s: s.wide(),
        u: u.wide(),
        a: a.wide(),
        b: b.wide(),
        d: d.wide(),
        e,
        m: m.wide(),
        y0: y0.wide(),
        q: q_trace,
        y: y_trace,
        r: r.wide(),
        f: f.wide(),
        out: full.min(max),
        saturated: full > max,
    }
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
