//! The bit-width sweep: for every width, how accurate the unit is and what that accuracy costs
//! in area and in time, beside the naive designs of [`crate::sweep::baselines`].
//!
//! # What is measured
//! * Accuracy (unit, naive divide, naive square) against exact math, [`crate::verify::contract`]'s
//!   statistics: exhaustive over every c code × every integer n up to
//!   [`SweepOptions::exhaustive_max_bits`] (each n with the unit's coefficient,
//!   [`energy::unit_coefficient`](crate::verify::energy::unit_coefficient)); above, the hard cases of docs/math.md §6 plus
//!   [`SweepOptions::random_inputs`] random inputs. The baselines see exactly the same inputs.
//!   The unit is measured in every (reciprocal, output) pair of [`SweepOptions::units`], its
//!   error in units of its own encoding's faithful bound ([`encoded`]); the baselines are
//!   fixed point and measured once per width. A pair the datapath refuses gives a "not built"
//!   row; [`best`] picks the cheapest faithful pair per width and target.
//! * ρ_q over n ∈ [1, 1000] with the unit's coefficient and with the article's fit
//!   ([`reference::coef_fit`](crate::math::reference::coef_fit) rounded toward zero). The unit's coefficient costs 2^W model
//!   evaluations per bisection pass per n, so above the exhaustive limit n is sampled (see
//!   [`energy_plan`]) and above [`ENERGY_MAX_BITS`] ρ_q is not computed; the JSON says which.
//! * Cost: latency, Yosys cells, nextpnr Fmax on the HX8K, ns per result and latency in ns,
//!   Verilator build time and vectors/s ([`crate::eda::synth`]), model evaluations per second.
//!
//! # Resuming
//! Every result is cached under `OUT/cache/` in a file whose name carries a SHA-256 key of
//! everything it depends on (the datapath hash, the design's Verilog, the flow and the sweep
//! options). A rerun loads what matches and recomputes only what changed.
//!
//! # Modules, one job each
//! `options` what to sweep; `accuracy` the error measurement; `designs` the designs and their
//! sources; `cost` synthesis and simulation cost; `cache` the cache's keys and entries; `jobs`
//! the tool jobs and the plan's lines; `state` what the cache holds and what is missing;
//! `estimate` the plan's expected tool time; `assemble` the rows; `reports` `sweep.csv`,
//! `sweep.json` and `report.md`; `run` running it all, or job by job for a farm.

mod accuracy;
mod assemble;
pub mod baseline_sim;
pub mod baselines;
pub mod best;
mod cache;
mod cost;
mod designs;
mod estimate;
mod jobs;
mod options;
pub mod plots;
mod reports;
pub mod row;
mod run;
mod state;
mod text;

pub use accuracy::{
    Accuracy, ENERGY_MAX_BITS, EnergyRecord, LOST_BITS_N, LostBits, RHO_N_MAX, UnitAccuracy,
    WidthAccuracy, WorstInput, energy_plan, measure_accuracy, measure_unit_accuracy,
};
pub use cache::SCHEMA;
pub use cost::{Cost, SimCost, measure_cost, measure_sim};
pub use designs::{
    RECIPROCAL_DESIGN, baseline_choices, baseline_datapath, design_choice, design_latency,
    design_source, for_target, reciprocal_design, unit_design,
};
pub use estimate::{PlanEstimate, estimate_plan};
pub use jobs::{JobSpec, shell_quote};
pub use options::{SweepOptions, UnitChoice, parse_bits};
pub use reports::{ColumnInfo, JsonRow, OptionsInfo, SweepFile, SweepSummary, report_markdown};
pub use row::{DesignKind, to_csv};
pub use run::{check_output_paths, collect, missing_line, plan, run, run_job};
// `best` formats its tables like the report's.
use text::{fmt_count, fmt_fits, fmt_opt, ratio};
