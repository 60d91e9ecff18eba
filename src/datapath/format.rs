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
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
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

/// A named quantity of the datapath (a node of its graph carries it).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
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
