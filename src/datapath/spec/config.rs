//! What the user chooses: the configuration with its legal ranges, the per-stage overrides
//! and how the pipeline is cut.

use super::super::output::{OutputFormat, Reciprocal};
use super::super::target::Target;
use crate::error::InputError;
use crate::math::reference::Form;
use serde::{Deserialize, Serialize};

/// Narrowest supported `--bits`.
pub const MIN_BITS: u32 = 6;
/// Widest supported `--bits`.
pub const MAX_BITS: u32 = 32;
/// Largest supported n_max (keeps every product inside 128 bits).
pub const MAX_N: u32 = 4095;
pub use super::super::format::MAX_NEWTON_STEPS;
/// Widest table index the reciprocal may use (a ROM of 2^this entries).
pub const MAX_TABLE_BITS: u32 = 12;
/// Most fraction bits of a table entry (entries are held in 64 bits).
pub const MAX_ENTRY_FRAC: u32 = 62;
/// Widest table the width rule picks by itself: 2^12 entries of at most 15 bits fill 15 of an
/// iCE40 HX8K's 32 block RAMs, and one Newton step from such a table replaces two from a
/// small one (two fewer wide products) up to W = 16.
pub const AUTO_TABLE_BITS: u32 = 12;
/// Headroom on the largest exact coefficient when sizing the coefficient input.
pub(super) const COEF_HEADROOM: f64 = 1.0625;

/// Per-stage width overrides for exploration (`--override name=value`). Unset fields follow
/// the width rule.
#[derive(
    Clone, Debug, Default, PartialEq, Eq, Hash, Serialize, schemars::JsonSchema, Deserialize,
)]
pub struct Overrides {
    /// G: fraction bits of `a = n·u`.
    pub scale_frac: Option<u32>,
    /// Index bits of the reciprocal table.
    pub table_bits: Option<u32>,
    /// Fraction bits of a table entry.
    pub table_entry_frac: Option<u32>,
    /// Newton–Raphson steps.
    pub newton_steps: Option<u32>,
    /// Working fraction bits of the reciprocal (m, q, y).
    pub newton_frac: Option<u32>,
    /// Fraction bits of `f = s·r`.
    pub product_frac: Option<u32>,
    /// Integer bits of the coefficient input.
    pub coef_int: Option<u32>,
    /// Fraction bits of the coefficient input.
    pub coef_frac: Option<u32>,
    /// Integer bits of the output.
    pub out_int: Option<u32>,
    /// Degree of the `poly` reciprocal (1 or 2; 2 when unset). Left out of the hash when
    /// unset, so the other methods' hashes stay as they were.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub poly_degree: Option<u32>,
}

impl Overrides {
    /// Names accepted by [`Overrides::set`].
    pub const NAMES: [&'static str; 10] = [
        "scale_frac",
        "table_bits",
        "table_entry_frac",
        "newton_steps",
        "newton_frac",
        "product_frac",
        "coef_int",
        "coef_frac",
        "out_int",
        "poly_degree",
    ];

    /// Sets one override from `name=value` text.
    pub fn set(&mut self, spec: &str) -> Result<(), InputError> {
        let legal = format!("NAME=VALUE with NAME one of {}", Self::NAMES.join(", "));
        let (name, value) = spec
            .split_once('=')
            .ok_or_else(|| InputError::new("--override", spec, legal.clone()))?;
        if !Self::NAMES.contains(&name) {
            return Err(InputError::new("--override", name, legal));
        }
        // The same legal range whether the value is not a number or a number out of range.
        let (lo, hi) = match name {
            "table_bits" => (1, MAX_TABLE_BITS),
            "newton_steps" => (0, MAX_NEWTON_STEPS),
            "table_entry_frac" => (1, MAX_ENTRY_FRAC),
            "poly_degree" => (1, 2),
            _ => (0, 127),
        };
        let range = || InputError::new(format!("--override {name}"), value, format!("{lo}..={hi}"));
        let value: u32 = value.parse().map_err(|_| range())?;
        if !(lo..=hi).contains(&value) {
            return Err(range());
        }
        let slot = match name {
            "scale_frac" => &mut self.scale_frac,
            "table_bits" => &mut self.table_bits,
            "table_entry_frac" => &mut self.table_entry_frac,
            "newton_steps" => &mut self.newton_steps,
            "newton_frac" => &mut self.newton_frac,
            "product_frac" => &mut self.product_frac,
            "coef_int" => &mut self.coef_int,
            "coef_frac" => &mut self.coef_frac,
            "out_int" => &mut self.out_int,
            "poly_degree" => &mut self.poly_degree,
            _ => return Err(InputError::new("--override", name, legal)),
        };
        *slot = Some(value);
        Ok(())
    }

    /// The overrides that are set, as `name=value` texts [`Overrides::set`] reads back.
    pub fn specs(&self) -> Vec<String> {
        let values = [
            self.scale_frac,
            self.table_bits,
            self.table_entry_frac,
            self.newton_steps,
            self.newton_frac,
            self.product_frac,
            self.coef_int,
            self.coef_frac,
            self.out_int,
            self.poly_degree,
        ];
        Self::NAMES
            .iter()
            .zip(values)
            .filter_map(|(n, v)| v.map(|v| format!("{n}={v}")))
            .collect()
    }
}

/// How the scheduler cuts stages.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, schemars::JsonSchema, Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum Pipeline {
    /// No stage slower than the target's lone W×W multiplier (the default).
    #[default]
    Auto,
    /// The fewest stages: everything between the input and output registers.
    Min,
    /// Stages for a clock of this many kHz (`--target-mhz`).
    Clock {
        /// The clock in kHz.
        khz: u32,
    },
}

impl Pipeline {
    /// From `--pipeline auto|min` and `--target-mhz F` (the clock wins when given).
    pub fn parse(mode: &str, target_mhz: Option<f64>) -> Result<Pipeline, InputError> {
        if let Some(mhz) = target_mhz {
            if !(1.0..=2000.0).contains(&mhz) || !mhz.is_finite() {
                return Err(InputError::new("--target-mhz", mhz, "1..=2000 (MHz)"));
            }
            return Ok(Pipeline::Clock {
                khz: (mhz * 1000.0).round() as u32,
            });
        }
        match mode {
            "auto" => Ok(Pipeline::Auto),
            "min" => Ok(Pipeline::Min),
            other => Err(InputError::new("--pipeline", other, "auto or min")),
        }
    }

    /// A token without spaces, as in the vectors header: `auto`, `min` or `62.5MHz`.
    pub fn token(self) -> String {
        self.describe().replace(' ', "")
    }

    /// Reads [`Pipeline::token`] back.
    pub fn from_token(text: &str) -> Option<Pipeline> {
        match text {
            "auto" => Some(Pipeline::Auto),
            "min" => Some(Pipeline::Min),
            _ => {
                let mhz: f64 = text.strip_suffix("MHz")?.parse().ok()?;
                Pipeline::parse("auto", Some(mhz)).ok()
            }
        }
    }

    /// For people: `auto`, `min` or `62.5 MHz`.
    pub fn describe(self) -> String {
        match self {
            Pipeline::Auto => "auto".into(),
            Pipeline::Min => "min".into(),
            Pipeline::Clock { khz } => format!("{} MHz", khz as f64 / 1000.0),
        }
    }
}

/// What the user chooses; everything else is derived from it.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, schemars::JsonSchema, Deserialize)]
pub struct Config {
    /// W: the input c is UQ1.W and the output has W fraction bits.
    pub bits: u32,
    /// Which reading of the lobe.
    pub form: Form,
    /// Smallest legal exponent n.
    pub n_min: u32,
    /// Largest legal exponent n.
    pub n_max: u32,
    /// Fraction bits of n (0: integer exponents only).
    pub n_frac: u32,
    /// Per-stage overrides.
    pub overrides: Overrides,
    /// The device whose delays the pipeline is cut for.
    #[serde(default)]
    pub target: Target,
    /// How the pipeline is cut.
    #[serde(default)]
    pub pipeline: Pipeline,
    /// How the reciprocal unit forms 1/m (left out of the hash when the default).
    #[serde(default, skip_serializing_if = "is_default")]
    pub reciprocal: Reciprocal,
    /// The output's number format (left out of the hash when the default).
    #[serde(default, skip_serializing_if = "is_default")]
    pub output: OutputFormat,
}

pub(super) fn is_default<T: Default + PartialEq>(value: &T) -> bool {
    *value == T::default()
}

impl Config {
    /// The same configuration with its pipeline cut for `target` under `pipeline`.
    pub fn scheduled(mut self, target: Target, pipeline: Pipeline) -> Self {
        self.target = target;
        self.pipeline = pipeline;
        self
    }

    /// The same configuration with another reciprocal method and output format.
    pub fn with_unit(mut self, reciprocal: Reciprocal, output: OutputFormat) -> Self {
        self.reciprocal = reciprocal;
        self.output = output;
        self
    }

    /// The default configuration at width `bits` and form `form`, validated.
    pub fn new(bits: u32, form: Form) -> Result<Self, InputError> {
        Config::build(bits, form, 1023, 0, Overrides::default())
    }

    /// The one constructor of a configuration: n ∈ [1, `n_max`] in steps of 2^−`n_frac`,
    /// every field checked against its legal range (the command line, the sweep and the
    /// scenes all build theirs here).
    pub fn build(
        bits: u32,
        form: Form,
        n_max: u32,
        n_frac: u32,
        overrides: Overrides,
    ) -> Result<Self, InputError> {
        let config = Config {
            bits,
            form,
            n_min: 1,
            n_max,
            n_frac,
            overrides,
            target: Target::default(),
            pipeline: Pipeline::default(),
            reciprocal: Reciprocal::default(),
            output: OutputFormat::default(),
        };
        config.validate()?;
        Ok(config)
    }

    /// Checks every field against its legal range.
    pub fn validate(&self) -> Result<(), InputError> {
        if !(MIN_BITS..=MAX_BITS).contains(&self.bits) {
            return Err(InputError::new(
                "--bits",
                self.bits,
                format!("{MIN_BITS}..={MAX_BITS}"),
            ));
        }
        if !(1..=MAX_N).contains(&self.n_max) {
            return Err(InputError::new(
                "--n-max",
                self.n_max,
                format!("1..={MAX_N}"),
            ));
        }
        if !(1..=self.n_max).contains(&self.n_min) {
            return Err(InputError::new(
                "n_min",
                self.n_min,
                format!("1..={} (at most n_max)", self.n_max),
            ));
        }
        if self.n_frac > 8 {
            return Err(InputError::new("--n-frac-bits", self.n_frac, "0..=8"));
        }
        Ok(())
    }
}
