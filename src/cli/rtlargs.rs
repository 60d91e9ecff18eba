//! Arguments shared by `gen`, `vectors` and `cosim`: which vectors, and how the coefficient
//! enters the design.

use super::common::{parse_n, parse_n_list};
use super::values::{CoefChoice, count};
use crate::datapath::Datapath;
use crate::error::InputError;
use crate::rtl::{CoefMode, Hdl, Interface, RtlOptions};
use crate::verify::energy;
use crate::verify::vectors::{self, Selection};

/// Which vectors (at most one of --exhaustive, --random, --hard; --hard by default).
#[derive(clap::Args, Debug, Clone)]
pub struct SelectionArgs {
    /// Every c code for each n of --n (default: every n when that stays under 2^20 vectors,
    /// else 1, 2, n_max/2, n_max-1, n_max), with the unit's coefficient of each n.
    #[arg(long, conflicts_with_all = ["random", "hard"])]
    pub exhaustive: bool,
    /// The hard cases plus K random inputs (random c, n and coefficient).
    #[arg(long, value_name = "K", conflicts_with = "hard", value_parser = count())]
    pub random: Option<u64>,
    /// The hard cases of docs/math.md (the default).
    #[arg(long)]
    pub hard: bool,
    /// Exponents for --exhaustive: a list like 1,2,1000,1023 or a range 1..1023.
    #[arg(long, value_name = "LIST")]
    pub n: Option<String>,
    /// Seed of the random vectors and of the bubble/stall pattern.
    #[arg(long, default_value_t = 1, value_parser = count())]
    pub seed: u64,
}

impl SelectionArgs {
    /// The selection.
    pub fn selection(&self, dp: &Datapath) -> Result<Selection, InputError> {
        if self.n.is_some() && !self.exhaustive {
            return Err(InputError::new(
                "--n",
                self.n.clone().unwrap_or_default(),
                "only with --exhaustive",
            ));
        }
        if self.exhaustive {
            let ns = match &self.n {
                Some(text) => parse_n_list(text, dp)?,
                None => vectors::default_exhaustive_ns(dp),
            };
            Ok(Selection::Exhaustive { ns })
        } else if let Some(count) = self.random {
            Ok(Selection::Random {
                count,
                seed: self.seed,
            })
        } else {
            Ok(Selection::Hard)
        }
    }

    /// A short name of the selection.
    pub fn label(&self) -> &'static str {
        if self.exhaustive {
            "exhaustive"
        } else if self.random.is_some() {
            "random"
        } else {
            "hard"
        }
    }
}

/// How the coefficient enters the design, and the top module's name and interface.
#[derive(clap::Args, Debug, Clone)]
pub struct CoefArgs {
    /// Name of the top module; submodules take it as their prefix (`NAME_lzc`, …), so two
    /// configurations fit in one design. An identifier of both Verilog and VHDL, no reserved
    /// word of either (or of SystemVerilog), not shaped like a generated name (docs/rtl.md).
    #[arg(long, value_name = "NAME", default_value = crate::rtl::TOP)]
    pub top: String,
    /// `pipeline`: in_valid/ce/out_valid; `axis`: an AXI4-Stream wrapper (s_axis_*, m_axis_*,
    /// backpressure through a skid buffer) around the pipeline `NAME_core`.
    #[arg(long, value_name = "INTERFACE", default_value = "pipeline")]
    pub interface: Interface,
    /// `input`: a coef_in port (per-material value); `const`: a constant parameter.
    #[arg(long = "coef", value_name = "MODE", default_value = "input")]
    pub coef_mode: CoefChoice,
    /// The language of the design written or simulated: verilog (`*.v`) or vhdl (VHDL-2008,
    /// `*.vhd`, simulated by `cosim --sim ghdl`) [default: vhdl with --sim ghdl, else verilog].
    #[arg(long, value_enum, value_name = "HDL")]
    pub hdl: Option<Hdl>,
    /// The constant coefficient (value, rounded toward zero into its format); default: the
    /// unit's coefficient of --coef-n.
    #[arg(long, value_name = "VALUE", allow_hyphen_values = true)]
    pub coef_value: Option<String>,
    /// The exponent whose unit coefficient the constant takes (default n_max).
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub coef_n: Option<String>,
}

impl CoefArgs {
    /// The design's language: `--hdl`, else the one `simulator` reads (GHDL: VHDL). The VHDL
    /// has the pipeline interface only.
    pub fn hdl(
        &self,
        options: &RtlOptions,
        simulator: Option<crate::verify::cosim::Simulator>,
    ) -> Result<Hdl, InputError> {
        let hdl = self.hdl.unwrap_or(match simulator {
            Some(sim) => sim.hdl(),
            None => Hdl::Verilog,
        });
        if hdl == Hdl::Vhdl && options.interface == Interface::Axis {
            return Err(InputError::new(
                "--interface",
                "axis",
                "pipeline with --hdl vhdl (the AXI4-Stream wrapper is Verilog only)",
            ));
        }
        Ok(hdl)
    }

    /// The design options.
    pub fn options(&self, dp: &Datapath) -> Result<RtlOptions, InputError> {
        let coef = match self.coef_mode {
            CoefChoice::Input => {
                if self.coef_value.is_some() || self.coef_n.is_some() {
                    return Err(InputError::new(
                        "--coef-value/--coef-n",
                        "given",
                        "only with --coef const",
                    ));
                }
                CoefMode::Input
            }
            CoefChoice::Const => {
                let raw = match (&self.coef_value, &self.coef_n) {
                    (Some(text), _) => {
                        let max = dp.coef.value(dp.coef.max_raw());
                        let legal = format!("a number in [0, {max}]");
                        let v: f64 = text
                            .trim()
                            .parse()
                            .map_err(|_| InputError::new("--coef-value", text, legal.clone()))?;
                        if !v.is_finite() || !(0.0..=max).contains(&v) {
                            return Err(InputError::new("--coef-value", text, legal));
                        }
                        energy::coef_code(dp, v)
                    }
                    (None, Some(text)) => energy::unit_coefficient(dp, parse_n(text, dp)?).unit.raw,
                    (None, None) => {
                        let n = (dp.config.n_max as u64) << dp.config.n_frac;
                        energy::unit_coefficient(dp, n).unit.raw
                    }
                };
                CoefMode::Constant(raw)
            }
        };
        let interface = self.interface;

        let options = RtlOptions {
            coef,
            top: self.top.clone(),
            interface,
            ..RtlOptions::default()
        };
        options.validate(dp)?;
        Ok(options)
    }
}
