//! The sweep's options: what to sweep and how ([`SweepOptions`]), the unit configurations
//! it measures ([`UnitChoice`]) and the parsing of `--bits`.

use crate::datapath::output::{OutputFormat, Reciprocal};
use crate::datapath::{Config, Overrides};
use crate::eda::synth::{self, Flow, SynthOptions, Yosys};
use crate::eda::target::Target;
use crate::error::InputError;
use crate::math::reference::Form;
use crate::sweep::row::DesignKind;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::time::Duration;

/// What to sweep and how.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    /// Widths to sweep.
    pub bits: Vec<u32>,
    /// The lobe's form.
    pub form: Form,
    /// Largest exponent.
    pub n_max: u32,
    /// Fraction bits of n.
    pub n_frac: u32,
    /// Per-stage overrides applied at every width.
    pub overrides: Overrides,
    /// Run Yosys, nextpnr and Verilator.
    pub synth: bool,
    /// Parallel synthesis jobs.
    pub jobs: usize,
    /// Output directory.
    pub out: PathBuf,
    /// Widest W checked exhaustively.
    pub exhaustive_max_bits: u32,
    /// Random inputs above the exhaustive limit.
    pub random_inputs: u64,
    /// Seed of the random inputs.
    pub seed: u64,
    /// Clock cycles of the Verilator throughput run.
    pub sim_cycles: u64,
    /// Time limit of each tool run.
    pub tool_limit: Duration,
    /// Show a progress bar (only ever on a terminal).
    pub progress: bool,
    /// The designs to include.
    pub designs: Vec<DesignKind>,
    /// Run nextpnr after Yosys (off: cell counts only, much faster).
    pub place_and_route: bool,
    /// Placement seeds of each place and route (seeds 1..=N; Fmax is their median).
    pub pnr_seeds: u32,
    /// The targets synthesized for.
    pub targets: Vec<Target>,
    /// Which Yosys.
    pub yosys: Yosys,
    /// Run Yosys' `booth` pass before mapping.
    pub booth: bool,
    /// Where results are cached (default `OUT/cache`).
    pub cache: Option<PathBuf>,
    /// The unit's reciprocal methods swept (each with every output format).
    pub reciprocals: Vec<Reciprocal>,
    /// The unit's output formats swept.
    pub outputs: Vec<OutputFormat>,
}

impl SweepOptions {
    /// Defaults for `bits` into `out`.
    pub fn new(bits: Vec<u32>, out: impl Into<PathBuf>) -> Self {
        SweepOptions {
            bits,
            form: Form::Integral,
            n_max: 1023,
            n_frac: 0,
            overrides: Overrides::default(),
            synth: false,
            jobs: 1,
            out: out.into(),
            exhaustive_max_bits: 16,
            random_inputs: 10_000_000,
            seed: 1,
            sim_cycles: 200_000,
            tool_limit: Duration::from_secs(900),
            progress: true,
            designs: DesignKind::ALL.to_vec(),
            place_and_route: true,
            pnr_seeds: synth::DEFAULT_PNR_SEEDS,
            targets: vec![Target::Hx8k],
            yosys: Yosys::System,
            booth: false,
            cache: None,
            reciprocals: vec![Reciprocal::default()],
            outputs: vec![OutputFormat::default()],
        }
    }

    /// Every (reciprocal, output) pair of the unit, reciprocal-major.
    pub fn units(&self) -> Vec<UnitChoice> {
        self.reciprocals
            .iter()
            .flat_map(|&reciprocal| {
                self.outputs
                    .iter()
                    .map(move |&output| UnitChoice { reciprocal, output })
            })
            .collect()
    }

    /// Whether the sweep measures the unit in more than its default configuration (reports
    /// and plots then name each configuration).
    pub fn several_units(&self) -> bool {
        self.units() != [UnitChoice::default()]
    }

    /// The selected designs, in report order.
    pub fn selected_designs(&self) -> impl Iterator<Item = DesignKind> + '_ {
        DesignKind::ALL
            .into_iter()
            .filter(|d| self.designs.contains(d))
    }

    /// The cache directory.
    pub fn cache_dir(&self) -> PathBuf {
        self.cache.clone().unwrap_or_else(|| self.out.join("cache"))
    }

    /// The synthesis flow of each target.
    pub fn flows(&self) -> Vec<Flow> {
        self.targets
            .iter()
            .map(|&target| Flow::with(target, self.yosys, self.booth))
            .collect()
    }

    /// How each design is synthesized and placed with `flow`.
    pub fn synth_options(&self, flow: Flow) -> SynthOptions {
        SynthOptions {
            flow,
            place_and_route: self.place_and_route,
            limit: self.tool_limit,
            pnr_seeds: self.pnr_seeds,
        }
    }

    /// The tool runs of one synthesis job, each stopped at `tool_limit`: Yosys, and nextpnr
    /// once per placement seed.
    pub fn tool_runs(&self) -> u32 {
        1 + if self.place_and_route {
            self.pnr_seeds
        } else {
            0
        }
    }

    /// What the cache keys of synthesis results hold of the placement: whether it runs, and
    /// with which seeds (a result of other seeds is another result).
    pub fn placement_key(&self) -> String {
        match self.place_and_route {
            false => "false".into(),
            true => format!("true; seeds {:?}", synth::pnr_seeds(self.pnr_seeds)),
        }
    }

    /// The configuration at width `bits`.
    pub fn config(&self, bits: u32) -> Result<Config, InputError> {
        Config::build(
            bits,
            self.form,
            self.n_max,
            self.n_frac,
            self.overrides.clone(),
        )
    }
}

/// One configuration of the unit a sweep computes: how it forms 1/m and its output format.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, schemars::JsonSchema, Deserialize,
)]
pub struct UnitChoice {
    /// The reciprocal method.
    pub reciprocal: Reciprocal,
    /// The output's number format.
    pub output: OutputFormat,
}

impl UnitChoice {
    /// `reciprocal/output`, e.g. `newton/fixed`.
    pub fn name(self) -> String {
        format!("{}/{}", self.reciprocal.name(), self.output.name())
    }

    /// Whether this is the default (newton/fixed), whose datapaths, cache keys and file names
    /// are those of sweeps from before the choice existed.
    pub fn is_default(self) -> bool {
        self == UnitChoice::default()
    }
}

/// Parses `--bits`: `6..32` (both ends included), `6..=32`, `16`, or a list `8,12,16`.
pub fn parse_bits(text: &str) -> Result<Vec<u32>, InputError> {
    let legal = "widths in 6..=32: a range LO..HI (inclusive), one width, or a list like 8,12,16";
    let bad = || InputError::new("--bits", text, legal);
    let one = |t: &str| -> Result<u32, InputError> {
        let w: u32 = t.trim().parse().map_err(|_| bad())?;
        if !(crate::datapath::MIN_BITS..=crate::datapath::MAX_BITS).contains(&w) {
            return Err(bad());
        }
        Ok(w)
    };
    let mut out = Vec::new();
    // An empty item (`8,,12`, a trailing comma) is refused like any other bad one.
    for part in text.split(',').map(str::trim) {
        if let Some((lo, hi)) = part.split_once("..") {
            let (lo, hi) = (one(lo)?, one(hi.trim_start_matches('='))?);
            if hi < lo {
                return Err(bad());
            }
            out.extend(lo..=hi);
        } else {
            out.push(one(part)?);
        }
    }
    out.sort_unstable();
    out.dedup();
    if out.is_empty() {
        return Err(bad());
    }
    Ok(out)
}
