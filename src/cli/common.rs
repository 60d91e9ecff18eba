//! Arguments shared by the subcommands, and parsing of values with their legal ranges.

use super::Failure;
use super::values::{List, PipelineMode, int_in, list_of, within};
use crate::datapath::graph::Pipeline;
use crate::datapath::output::{OutputFormat, Reciprocal};
use crate::datapath::{Config, Datapath, MAX_BITS, MAX_N, MIN_BITS, Overrides};
use crate::eda::target::Target;
use crate::error::InputError;
use crate::math::reference::Form;
use clap::Args;

/// The lobe's flags: which reading, and the exponents' range. Shared by every subcommand
/// that builds a datapath (through [`ConfigArgs`]) and by `compare`.
#[derive(Args, Debug, Clone, Default)]
pub struct LobeArgs {
    /// Which reading of the lobe [default: integral].
    #[arg(long, value_name = "FORM")]
    pub form: Option<Form>,
    /// Largest legal exponent n (1..=4095) [default: 1023].
    #[arg(long, value_name = "N", value_parser = int_in(1, MAX_N))]
    pub n_max: Option<u32>,
}

/// The configuration flags every subcommand that builds a datapath shares, besides the
/// width (one `--bits W`, or a list for `sweep` and `render`). A flag left out takes its
/// default, or for `render` and `cosim --vectors` the scene's or the vectors file's value.
#[derive(Args, Debug, Clone, Default)]
pub struct ConfigArgs {
    /// The lobe's form and exponent range.
    #[command(flatten)]
    pub lobe: LobeArgs,
    /// Fraction bits of n (0..=8; 0 means integer exponents) [default: 0].
    #[arg(long, value_name = "BITS", value_parser = int_in(0u32, 8))]
    pub n_frac_bits: Option<u32>,
    /// Per-stage width override NAME=VALUE (repeatable), e.g. scale_frac=20.
    #[arg(long = "override", value_name = "NAME=VALUE")]
    pub overrides: Vec<String>,
    /// The target whose delays cut the pipeline (and that synth measures on); `sweep` takes
    /// a comma list [default: hx8k].
    #[arg(long, value_name = "TARGET", value_parser = list_of::<Target>())]
    pub target: Option<List<Target>>,
    /// How the pipeline is cut: auto (no stage slower than the target's lone WxW multiplier)
    /// or min (the fewest stages) [default: auto].
    #[arg(long, value_name = "MODE")]
    pub pipeline: Option<PipelineMode>,
    /// Cut the pipeline for this clock in MHz on the target instead (overrides --pipeline).
    #[arg(long, value_name = "MHZ", value_parser = within(1.0..=2000.0, "1..=2000 (MHz)"))]
    pub target_mhz: Option<f64>,
    /// How the one reciprocal unit forms 1/d: newton (table + Newton-Raphson), table (a table
    /// alone) or digit (radix-2 digit recurrence); `sweep` takes a comma list [default: newton].
    #[arg(long, value_name = "METHOD", value_parser = list_of::<Reciprocal>())]
    pub reciprocal: Option<List<Reciprocal>>,
    /// The output's number format: fixed (UQk.W), float (W-bit fraction and a wide enough
    /// exponent), binary16 or binary32 (IEEE 754); `sweep` takes a comma list [default: fixed].
    #[arg(long, value_name = "FORMAT", value_parser = list_of::<OutputFormat>())]
    pub output: Option<List<OutputFormat>>,
}

impl ConfigArgs {
    /// The overrides, parsed.
    pub fn parsed_overrides(&self) -> Result<Overrides, InputError> {
        let mut overrides = Overrides::default();
        for spec in &self.overrides {
            overrides.set(spec)?;
        }
        Ok(overrides)
    }

    /// The validated configuration at width `bits`, with the defaults for what is left out.
    pub fn config(&self, bits: u32) -> Result<Config, InputError> {
        self.config_over(&Config::new(16, Form::Integral)?, bits)
    }

    /// The validated configuration at width `bits`, taking from `base` what is left out.
    pub fn config_over(&self, base: &Config, bits: u32) -> Result<Config, InputError> {
        let n_max = self.lobe.n_max.unwrap_or(base.n_max);
        let overrides = if self.overrides.is_empty() {
            base.overrides.clone()
        } else {
            self.parsed_overrides()?
        };
        let target = match self.targets()? {
            Some(list) => list[0],
            None => base.target,
        };
        let pipeline = match (&self.pipeline, self.target_mhz) {
            (None, None) => base.pipeline,
            (mode, mhz) => Pipeline::parse(mode.map_or("auto", |m| m.name()), mhz)?,
        };
        let reciprocal = match self.reciprocals()? {
            Some(list) => list[0],
            None => base.reciprocal,
        };
        let output = match self.outputs()? {
            Some(list) => list[0],
            None => base.output,
        };
        Ok(Config::build(
            bits,
            self.lobe.form.unwrap_or(base.form),
            n_max,
            self.n_frac_bits.unwrap_or(base.n_frac),
            overrides,
        )?
        .scheduled(target, pipeline)
        .with_unit(reciprocal, output))
    }

    /// The reciprocal methods given with `--reciprocal` (a comma list), if any.
    pub fn reciprocals(&self) -> Result<Option<Vec<Reciprocal>>, InputError> {
        Ok(self.reciprocal.clone().map(|l| l.0))
    }

    /// The output formats given with `--output` (a comma list), if any.
    pub fn outputs(&self) -> Result<Option<Vec<OutputFormat>>, InputError> {
        Ok(self.output.clone().map(|l| l.0))
    }

    /// The targets given with `--target` (a comma list), if any.
    pub fn targets(&self) -> Result<Option<Vec<Target>>, InputError> {
        Ok(self.target.clone().map(|l| l.0))
    }
}

/// Which Yosys synthesizes, and whether its `booth` pass runs first (`synth` and `sweep`).
#[derive(Args, Debug, Clone)]
pub struct YosysArgs {
    /// Which Yosys.
    #[arg(long, value_name = "YOSYS", default_value = "system")]
    pub yosys: crate::eda::synth::Yosys,
    /// Run Yosys' booth pass (radix-4 Booth multipliers) before mapping; needs --yosys current.
    #[arg(long)]
    pub booth: bool,
}

impl YosysArgs {
    /// The Yosys and the booth choice, checked together.
    pub fn choice(&self) -> Result<(crate::eda::synth::Yosys, bool), InputError> {
        let yosys = self.yosys;
        if self.booth && yosys != crate::eda::synth::Yosys::Current {
            return Err(InputError::new(
                "--booth",
                "with --yosys system",
                "--booth needs --yosys current (Yosys 0.23 has no booth pass)",
            ));
        }
        Ok((yosys, self.booth))
    }
}

/// How each design is placed and routed (`synth` and `sweep`): over how many seeds.
#[derive(Args, Debug, Clone)]
pub struct PnrArgs {
    /// Placement seeds: nextpnr runs with seeds 1..=N and Fmax is their median, with the
    /// min and max beside (1..=16).
    #[arg(
        long,
        value_name = "N",
        default_value_t = crate::eda::synth::DEFAULT_PNR_SEEDS,
        value_parser = int_in(1u32, crate::eda::synth::MAX_PNR_SEEDS)
    )]
    pub pnr_seeds: u32,
}

/// One configuration as given on the command line: `--bits W` and the shared flags.
#[derive(Args, Debug, Clone)]
pub struct DatapathArgs {
    /// W: input c is UQ1.W, the output has W fraction bits (6..=32) [default: 16].
    #[arg(long, value_name = "W", value_parser = int_in(MIN_BITS, MAX_BITS))]
    pub bits: Option<u32>,
    /// The shared configuration flags.
    #[command(flatten)]
    pub config: ConfigArgs,
}

impl DatapathArgs {
    /// The validated configuration.
    pub fn config(&self) -> Result<Config, InputError> {
        self.config.config(self.bits.unwrap_or(16))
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
    for part in super::values::items(text, "--n", "a list like 2,10,100 or a range 1..1023")? {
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

/// Prints a value as pretty JSON (a closed stdout: [`Failure::ClosedPipe`]).
pub fn print_json<T: crate::formats::PublicFormat>(value: &T) -> Result<(), Failure> {
    outln!(
        "{}",
        serde_json::to_string_pretty(&crate::formats::versioned(value)).expect("report serializes")
    )
}
