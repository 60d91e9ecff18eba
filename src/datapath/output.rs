//! What the unit delivers and how it forms 1/d (docs/math.md §8): the output number formats
//! (`--output`), the reciprocal methods (`--reciprocal`), and the decoding of a raw output
//! code with the faithful bound of its format.

use crate::datapath::format::{Format, binade, pow2};
use crate::error::InputError;
use serde::{Deserialize, Serialize};

/// How the one reciprocal unit forms y ≈ 1/m for the normalized denominator m ∈ [1, 2).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, schemars::JsonSchema, Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum Reciprocal {
    /// A small seed table refined by Newton–Raphson steps (two products per step).
    #[default]
    Newton,
    /// One table indexed by m's top bits, no product (where it fits a block RAM).
    Table,
    /// A radix-2 restoring digit recurrence: one quotient bit per compare-and-subtract, no
    /// product and no table.
    Digit,
    /// A multipartite table: a table of initial values plus offset tables, summed; no product.
    Multipartite,
    /// A piecewise polynomial of degree 2 (or 1, `--override poly_degree=1`) in Horner form,
    /// its coefficients from a table indexed by m's top bits.
    Poly,
}

impl Reciprocal {
    /// Every method, in the order the sweep lists them.
    pub const ALL: [Reciprocal; 5] = [
        Reciprocal::Newton,
        Reciprocal::Table,
        Reciprocal::Digit,
        Reciprocal::Multipartite,
        Reciprocal::Poly,
    ];

    /// The method's name on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Reciprocal::Newton => "newton",
            Reciprocal::Table => "table",
            Reciprocal::Digit => "digit",
            Reciprocal::Multipartite => "multipartite",
            Reciprocal::Poly => "poly",
        }
    }

    /// Parses one name.
    pub fn parse(text: &str) -> Result<Reciprocal, InputError> {
        Reciprocal::ALL
            .into_iter()
            .find(|r| r.name() == text.trim())
            .ok_or_else(|| {
                InputError::new(
                    "--reciprocal",
                    text,
                    "newton, table, digit, multipartite or poly",
                )
            })
    }
}

/// The number format of the output port.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, schemars::JsonSchema, Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum OutputFormat {
    /// Unsigned fixed point UQk.W: faithful to 2^−W absolute.
    #[default]
    Fixed,
    /// A W-bit fraction with a hidden one and a biased exponent wide enough for every legal
    /// input (field 0 is the exact zero): faithful relative to the exact value's binade.
    Float,
    /// IEEE 754 binary16 (sign 0, 5 exponent bits, 10 fraction bits, subnormals).
    Binary16,
    /// IEEE 754 binary32 (sign 0, 8 exponent bits, 23 fraction bits).
    Binary32,
}

impl OutputFormat {
    /// Every format, in the order the sweep lists them.
    pub const ALL: [OutputFormat; 4] = [
        OutputFormat::Fixed,
        OutputFormat::Float,
        OutputFormat::Binary16,
        OutputFormat::Binary32,
    ];

    /// The format's name on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            OutputFormat::Fixed => "fixed",
            OutputFormat::Float => "float",
            OutputFormat::Binary16 => "binary16",
            OutputFormat::Binary32 => "binary32",
        }
    }

    /// Parses one name.
    pub fn parse(text: &str) -> Result<OutputFormat, InputError> {
        OutputFormat::ALL
            .into_iter()
            .find(|f| f.name() == text.trim())
            .ok_or_else(|| InputError::new("--output", text, "fixed, float, binary16 or binary32"))
    }

    /// Whether the format is a floating one (relative precision).
    pub fn is_float(self) -> bool {
        self != OutputFormat::Fixed
    }
}

/// The bit layout of a floating output: `[sign][exponent][fraction]`, the sign bit (always 0)
/// present only in the IEEE layouts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, schemars::JsonSchema, Deserialize)]
pub struct FloatLayout {
    /// Fraction bits p below the hidden one.
    pub frac_bits: u32,
    /// Exponent field bits.
    pub exp_bits: u32,
    /// The exponent bias: value = 1.f · 2^(field − bias).
    pub bias: i32,
    /// Whether a (zero) sign bit tops the word.
    pub sign_bit: bool,
    /// Whether field 0 holds subnormals 0.f · 2^(1 − bias) (IEEE) rather than only zero.
    pub subnormals: bool,
}

impl FloatLayout {
    /// Total bits.
    pub fn width(self) -> u32 {
        u32::from(self.sign_bit) + self.exp_bits + self.frac_bits
    }

    /// The smallest exponent of a normal number.
    pub fn min_exponent(self) -> i32 {
        1 - self.bias
    }

    /// The largest finite value.
    pub fn max_value(self) -> f64 {
        let top = (1i64 << self.exp_bits) - 1 - i64::from(self.sign_bit && self.subnormals);
        (2.0 - (-(self.frac_bits as f64)).exp2()) * ((top as i32 - self.bias) as f64).exp2()
    }
}

/// How a raw output code is read: fixed point, or a floating layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, schemars::JsonSchema, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Encoding {
    /// UQk.W.
    Fixed(Format),
    /// A floating layout.
    Float(FloatLayout),
}

impl Encoding {
    /// Whether this is the fixed-point encoding (the default, left out of the hash).
    pub fn is_fixed(&self) -> bool {
        matches!(self, Encoding::Fixed(_))
    }

    /// Bits of the output port.
    pub fn width(&self) -> u32 {
        match *self {
            Encoding::Fixed(f) => f.width(),
            Encoding::Float(l) => l.width(),
        }
    }

    /// The value of a raw output code.
    pub fn decode(&self, raw: u128) -> f64 {
        match *self {
            Encoding::Fixed(f) => f.value(raw),
            Encoding::Float(l) => {
                let frac = raw & ((1u128 << l.frac_bits) - 1);
                let field = ((raw >> l.frac_bits) & ((1u128 << l.exp_bits) - 1)) as i32;
                let scale = |e: i32| pow2(e - l.frac_bits as i32);
                if field == 0 {
                    if l.subnormals {
                        frac as f64 * scale(l.min_exponent())
                    } else {
                        // Field 0 is zero; a nonzero fraction there is no legal code.
                        if frac == 0 { 0.0 } else { f64::NAN }
                    }
                } else {
                    ((1u128 << l.frac_bits) + frac) as f64 * scale(field - l.bias)
                }
            }
        }
    }

    /// The faithful bound at the exact value x: 2^−W for fixed point; for a float, one ulp of
    /// x's binade 2^(floor(log2 x) − p), and in binary16's subnormal range its spacing 2^−24.
    pub fn unit(&self, exact: f64) -> f64 {
        match *self {
            Encoding::Fixed(f) => pow2(-(f.frac_bits as i32)),
            Encoding::Float(l) => {
                let binade = binade(exact);
                let e = if l.subnormals {
                    binade.max(l.min_exponent())
                } else {
                    binade
                };
                pow2(e - l.frac_bits as i32)
            }
        }
    }

    /// |out − exact| in units of the faithful bound ([`Encoding::unit`]); 0 for an exact zero
    /// delivered as zero, infinite for anything else at x = 0.
    pub fn error_units(&self, raw: u128, exact: f64) -> f64 {
        self.decoded_error_units(self.decode(raw), exact)
    }

    /// [`Encoding::error_units`] of an output already decoded to `out`.
    pub fn decoded_error_units(&self, out: f64, exact: f64) -> f64 {
        if exact == 0.0 {
            return if out == 0.0 { 0.0 } else { f64::INFINITY };
        }
        (out - exact).abs() / self.unit(exact)
    }

    /// Whether an error in units of the bound is faithful: at most one ulp in fixed point, less
    /// than one in a float (the output is one of the two floats that bracket x).
    pub fn faithful(&self, units: f64) -> bool {
        match self {
            Encoding::Fixed(_) => units <= 1.0,
            Encoding::Float(_) => units < 1.0,
        }
    }

    /// The layout in words, for headers and reports.
    pub fn describe(&self) -> String {
        match *self {
            Encoding::Fixed(f) => f.notation(),
            Encoding::Float(l) => format!(
                "{}{}-bit exponent (bias {}), {}-bit fraction{}",
                if l.sign_bit { "sign 0, " } else { "" },
                l.exp_bits,
                l.bias,
                l.frac_bits,
                if l.subnormals {
                    ", subnormals"
                } else {
                    ", field 0 = zero"
                }
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary16_layout_decodes_as_ieee() {
        let l = FloatLayout {
            frac_bits: 10,
            exp_bits: 5,
            bias: 15,
            sign_bit: true,
            subnormals: true,
        };
        let e = Encoding::Float(l);
        assert_eq!(e.decode(0x3c00), 1.0);
        assert_eq!(e.decode(0x0001), 2f64.powi(-24));
        assert_eq!(e.decode(0x7bff), 65504.0);
        assert_eq!(l.max_value(), 65504.0);
        assert_eq!(e.unit(1e-9), 2f64.powi(-24));
        assert_eq!(e.unit(1.5), 2f64.powi(-10));
    }

    #[test]
    fn float_bound_is_strict_and_zero_is_exact() {
        let e = Encoding::Float(FloatLayout {
            frac_bits: 4,
            exp_bits: 6,
            bias: 40,
            sign_bit: false,
            subnormals: false,
        });
        let one = 40u128 << 4;
        assert_eq!(e.decode(one), 1.0);
        assert_eq!(e.error_units(one, 1.0 + 1.0 / 16.0), 1.0);
        assert!(!e.faithful(1.0));
        assert!(e.faithful(e.error_units(one, 1.03)));
        assert_eq!(e.error_units(0, 0.0), 0.0);
        assert!(e.error_units(one, 0.0).is_infinite());
        assert!(e.decode(3).is_nan());
    }

    #[test]
    fn names_round_trip() {
        for r in Reciprocal::ALL {
            assert_eq!(Reciprocal::parse(r.name()).unwrap(), r);
        }
        for f in OutputFormat::ALL {
            assert_eq!(OutputFormat::parse(f.name()).unwrap(), f);
        }
        assert_eq!(Reciprocal::parse("srt").unwrap_err().field, "--reciprocal");
    }
}
