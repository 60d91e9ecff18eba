//! Arguments shared by the subcommands, and parsing of values with their legal ranges.

use crate::datapath::{Config, Datapath, MAX_N, Overrides};
use crate::error::InputError;
use crate::reference::Form;
use clap::Args;

/// The datapath configuration as given on the command line.
#[derive(Args, Debug, Clone)]
pub struct DatapathArgs {
    /// W: input c is UQ1.W, the output has W fraction bits (6..=32).
    #[arg(long, value_name = "W", default_value_t = 16)]
    pub bits: u32,
    /// Which reading of the lobe: integral (default) or printed.
    #[arg(long, value_name = "FORM", default_value = "integral")]
    pub form: Form,
    /// Largest legal exponent n (1..=4095).
    #[arg(long, value_name = "N", default_value_t = 1023)]
    pub n_max: u32,
    /// Fraction bits of n (0..=8; 0 means integer exponents).
    #[arg(long, value_name = "BITS", default_value_t = 0)]
    pub n_frac_bits: u32,
    /// Per-stage width override NAME=VALUE (repeatable), e.g. scale_frac=20.
    #[arg(long = "override", value_name = "NAME=VALUE")]
    pub overrides: Vec<String>,
}

impl DatapathArgs {
    /// The validated configuration.
    pub fn config(&self) -> Result<Config, InputError> {
        let mut overrides = Overrides::default();
        for spec in &self.overrides {
            overrides.set(spec)?;
        }
        if !(1..=MAX_N).contains(&self.n_max) {
            return Err(InputError::new(
                "--n-max",
                self.n_max,
                format!("1..={MAX_N}"),
            ));
        }
        let config = Config {
            bits: self.bits,
            form: self.form,
            n_min: 1,
            n_max: self.n_max,
            n_frac: self.n_frac_bits,
            overrides,
        };
        config.validate()?;
        Ok(config)
    }

    /// The derived datapath.
    pub fn datapath(&self) -> Result<Datapath, InputError> {
        Datapath::new(&self.config()?)
    }
}

/// Parses c ∈ [0, 1] and rounds it to nearest into UQ1.W. Decimal text is read exactly
/// through the `fixed` crate (no detour through binary floating point).
pub fn parse_c(text: &str, dp: &Datapath) -> Result<u64, InputError> {
    let legal = "a number in [0, 1]";
    let exact = match text.trim().parse::<fixed::types::U1F63>() {
        Ok(v) => v,
        Err(_) => {
            let v: f64 = text
                .trim()
                .parse()
                .map_err(|_| InputError::new("--c", text, legal))?;
            if !(0.0..=1.0).contains(&v) {
                return Err(InputError::new("--c", text, legal));
            }
            fixed::types::U1F63::from_num(v)
        }
    };
    if exact > fixed::types::U1F63::ONE {
        return Err(InputError::new("--c", text, legal));
    }
    let shift = 63 - dp.config.bits;
    let bits = exact.to_bits() as u128;
    Ok(((bits + (1u128 << (shift - 1))) >> shift) as u64)
}

/// Parses one exponent n into its raw code; n must lie in [n_min, n_max] on the n grid.
pub fn parse_n(text: &str, dp: &Datapath) -> Result<u64, InputError> {
    let cfg = &dp.config;
    let step = (-(cfg.n_frac as f64)).exp2();
    let legal = if cfg.n_frac == 0 {
        format!("an integer in {}..={}", cfg.n_min, cfg.n_max)
    } else {
        format!(
            "{}..={} in steps of 2^-{}",
            cfg.n_min, cfg.n_max, cfg.n_frac
        )
    };
    let v: f64 = text
        .trim()
        .parse()
        .map_err(|_| InputError::new("--n", text, legal.clone()))?;
    if !v.is_finite() || v < cfg.n_min as f64 || v > cfg.n_max as f64 {
        return Err(InputError::new("--n", text, legal));
    }
    let raw = v / step;
    if raw.fract() != 0.0 {
        return Err(InputError::new("--n", text, legal));
    }
    Ok(raw as u64)
}

/// Parses a list of exponents: `2,10,100`, a range `1..1023` / `1..=1023`, or a mix.
pub fn parse_n_list(text: &str, dp: &Datapath) -> Result<Vec<u64>, InputError> {
    let mut out = Vec::new();
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        if let Some((lo, hi)) = part.split_once("..") {
            let hi = hi.trim_start_matches('=');
            let lo = parse_n(lo, dp)?;
            let hi = parse_n(hi, dp)?;
            if hi < lo {
                return Err(InputError::new("--n", part, "a range LO..HI with LO ≤ HI"));
            }
            let step = 1u64 << dp.config.n_frac;
            out.extend((lo..=hi).step_by(step as usize));
        } else {
            out.push(parse_n(part, dp)?);
        }
    }
    if out.is_empty() {
        return Err(InputError::new(
            "--n",
            text,
            "a list like 2,10,100 or a range 1..1023",
        ));
    }
    Ok(out)
}

/// Prints a value as pretty JSON.
pub fn print_json(value: &impl serde::Serialize) {
    println!(
        "{}",
        serde_json::to_string_pretty(value).expect("report serializes")
    );
}
