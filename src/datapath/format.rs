//! The leaf of the core: fixed-point formats, exact powers of two, and the named signals of
//! the datapath with the one list of them ([`Signal::all`]) that the formats, the model's
//! trace, the vectors' columns and `eval` read.

use serde::{Deserialize, Serialize};

/// 2^k exactly, for the exponents of normal f64 values (|k| ≤ 1022): the scale of a binary
/// point, formed from the bits instead of a libm call in the loops that decode codes.
#[inline(always)]
pub fn pow2(k: i32) -> f64 {
    debug_assert!((-1022..=1023).contains(&k), "2^{k} is a normal f64");
    f64::from_bits(((1023 + k) as u64) << 52)
}

/// floor(log2 x): for a positive normal x read from its exponent field (exact, where
/// `log2().floor()` can round up just below a power of two), through `log2` otherwise.
#[inline(always)]
pub fn binade(x: f64) -> i32 {
    if x.is_normal() && x > 0.0 {
        ((x.to_bits() >> 52) & 0x7ff) as i32 - 1023
    } else {
        x.log2().floor() as i32
    }
}

/// An unsigned fixed-point format UQ`int_bits`.`frac_bits`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, schemars::JsonSchema, Deserialize)]
pub struct Format {
    /// Integer bits.
    pub int_bits: u32,
    /// Fraction bits.
    pub frac_bits: u32,
}

impl Format {
    /// A format with `int_bits` integer and `frac_bits` fraction bits.
    pub const fn new(int_bits: u32, frac_bits: u32) -> Self {
        Format {
            int_bits,
            frac_bits,
        }
    }

    /// The format of the exact product of a value in `self` and one in `other`.
    pub const fn product(self, other: Format) -> Format {
        Format::new(
            self.int_bits + other.int_bits,
            self.frac_bits + other.frac_bits,
        )
    }

    /// Total bits.
    pub const fn width(self) -> u32 {
        self.int_bits + self.frac_bits
    }

    /// The largest raw code.
    pub fn max_raw(self) -> u128 {
        if self.width() >= 128 {
            u128::MAX
        } else {
            (1u128 << self.width()) - 1
        }
    }

    /// The value of a raw code (f64; exact up to 53 significant bits).
    #[inline]
    pub fn value(self, raw: u128) -> f64 {
        raw as f64 * pow2(-(self.frac_bits as i32))
    }

    /// The value of a raw code through the `fixed` crate's U64F64 where it fits; used where a
    /// value is shown to a person.
    pub fn to_fixed(self, raw: u128) -> Option<fixed::types::U64F64> {
        if self.frac_bits > 64 || self.int_bits > 64 {
            return None;
        }
        Some(fixed::types::U64F64::from_bits(
            raw << (64 - self.frac_bits),
        ))
    }

    /// `UQi.f` notation.
    pub fn notation(self) -> String {
        format!("UQ{}.{}", self.int_bits, self.frac_bits)
    }
}

/// Most Newton–Raphson steps the reciprocal may take (the signals hold q_k and y_k up to it).
pub const MAX_NEWTON_STEPS: u32 = 4;

/// How many signals there are: eleven fixed ones and q_k, y_k for every Newton step.
pub const SIGNAL_COUNT: usize = 11 + 2 * MAX_NEWTON_STEPS as usize;

/// A named quantity of the datapath (a node of its graph carries it).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, schemars::JsonSchema, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Signal {
    /// s = c².
    S,
    /// u = 1 − c².
    U,
    /// a = n·u.
    A,
    /// b = a + c + (c >> 2).
    B,
    /// d: the full denominator.
    D,
    /// e = floor(log2 d).
    E,
    /// m = d·2^−e ∈ [1, 2).
    M,
    /// y0 = `table[m]`.
    Y0,
    /// q_k = m·y_{k−1} (k from 1).
    Q(u8),
    /// y_k = y_{k−1}·(2 − q_k) (k from 1).
    Y(u8),
    /// r = y·2^−e ≈ 1/d.
    R,
    /// f = s·r.
    F,
    /// The output: coef·f.
    Out,
}

impl Signal {
    /// Every signal in datapath order (q_k and y_k for every possible Newton step): the one
    /// list that [`SignalMap`] indexes.
    pub fn all() -> impl Iterator<Item = Signal> {
        let fixed_head = [
            Signal::S,
            Signal::U,
            Signal::A,
            Signal::B,
            Signal::D,
            Signal::E,
            Signal::M,
            Signal::Y0,
        ];
        let steps = (1..=MAX_NEWTON_STEPS as u8).flat_map(|k| [Signal::Q(k), Signal::Y(k)]);
        fixed_head
            .into_iter()
            .chain(steps)
            .chain([Signal::R, Signal::F, Signal::Out])
    }

    /// The signal's place in [`Signal::all`].
    pub fn index(self) -> usize {
        let steps = 2 * MAX_NEWTON_STEPS as usize;
        match self {
            Signal::S => 0,
            Signal::U => 1,
            Signal::A => 2,
            Signal::B => 3,
            Signal::D => 4,
            Signal::E => 5,
            Signal::M => 6,
            Signal::Y0 => 7,
            Signal::Q(k) => 8 + 2 * (k as usize - 1),
            Signal::Y(k) => 9 + 2 * (k as usize - 1),
            Signal::R => 8 + steps,
            Signal::F => 9 + steps,
            Signal::Out => 10 + steps,
        }
    }

    /// The name used in the model, the Verilog and the vectors.
    pub fn name(self) -> String {
        match self {
            Signal::S => "s".into(),
            Signal::U => "u".into(),
            Signal::A => "a".into(),
            Signal::B => "b".into(),
            Signal::D => "d".into(),
            Signal::E => "e".into(),
            Signal::M => "m".into(),
            Signal::Y0 => "y0".into(),
            Signal::Q(k) => format!("q{k}"),
            Signal::Y(k) => format!("y{k}"),
            Signal::R => "r".into(),
            Signal::F => "f".into(),
            Signal::Out => "out".into(),
        }
    }
}

/// One value per signal, indexed by [`Signal`] (the model's trace, the formats).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SignalMap<T>([T; SIGNAL_COUNT]);

impl<T: Copy + Default> Default for SignalMap<T> {
    fn default() -> Self {
        SignalMap([T::default(); SIGNAL_COUNT])
    }
}

impl<T> std::ops::Index<Signal> for SignalMap<T> {
    type Output = T;
    fn index(&self, signal: Signal) -> &T {
        &self.0[signal.index()]
    }
}

impl<T> std::ops::IndexMut<Signal> for SignalMap<T> {
    fn index_mut(&mut self, signal: Signal) -> &mut T {
        &mut self.0[signal.index()]
    }
}

impl<T> SignalMap<T> {
    /// Every signal with its value, in datapath order.
    pub fn iter(&self) -> impl Iterator<Item = (Signal, &T)> {
        Signal::all().zip(self.0.iter())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_signal_has_its_own_place() {
        let all: Vec<Signal> = Signal::all().collect();
        assert_eq!(all.len(), SIGNAL_COUNT);
        for (i, s) in all.iter().enumerate() {
            assert_eq!(s.index(), i, "{s:?}");
        }
    }
}
