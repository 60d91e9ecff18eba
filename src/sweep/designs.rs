//! The designs a sweep builds: the generated unit and the baselines, their Verilog, their
//! datapaths, latencies and configurations, and the names their results are filed under.

use crate::datapath::Datapath;
use crate::datapath::output::{OutputFormat, Reciprocal};
use crate::eda::synth::Design;
use crate::sweep::baselines::{self, Baseline};
use crate::sweep::options::{SweepOptions, UnitChoice};
use crate::sweep::row::DesignKind;

/// The generated unit's Verilog ([`crate::rtl::generate`] with its default options: the
/// coefficient and n as input ports, normalized).
pub fn unit_design(dp: &Datapath) -> Design {
    crate::rtl::generate(dp, &crate::rtl::RtlOptions::default()).into()
}

/// The design name of the reciprocal alone (`synth --design reciprocal`; not a sweep design).
pub const RECIPROCAL_DESIGN: &str = "reciprocal";

/// The reciprocal alone of a configuration ([`Datapath::reciprocal_alone`]), and its
/// Verilog (top `schlick_recip`).
pub fn reciprocal_design(
    config: &crate::datapath::Config,
) -> Result<(Datapath, Design), crate::error::InputError> {
    let alone = Datapath::reciprocal_for_target(config)?;
    let options = crate::rtl::RtlOptions {
        top: "schlick_recip".into(),
        ..crate::rtl::RtlOptions::default()
    };
    let design = crate::rtl::generate(&alone, &options).into();
    Ok((alone, design))
}

/// The Verilog of a design at the datapath's width and formats.
pub fn design_source(dp: &Datapath, design: DesignKind) -> Design {
    match design {
        DesignKind::Unit => unit_design(dp),
        DesignKind::Baseline(b) => baselines::design(&baseline_datapath(dp, b), b),
    }
}

/// The datapath a baseline is built from for a unit datapath `dp`: `dp` itself where the
/// baseline computes in the unit's output format ([`Baseline::output_format`]), else the same
/// configuration with a fixed-point output.
pub fn baseline_datapath(dp: &Datapath, baseline: Baseline) -> Datapath {
    let output = baseline.output_format(dp.config.output);
    if output == dp.config.output {
        return dp.clone();
    }
    let config = dp.config.clone().with_unit(dp.config.reciprocal, output);
    Datapath::new(&config).expect("the fixed-point output builds wherever a float one does")
}

/// The configurations a baseline design is swept in: the default's (fixed point), and for
/// the two divides also each float output format swept, with the default reciprocal (a
/// baseline has none). Only the output format of the choice matters to a baseline.
pub fn baseline_choices(options: &SweepOptions, design: DesignKind) -> Vec<UnitChoice> {
    let mut out = vec![UnitChoice::default()];
    if design
        .baseline()
        .is_some_and(Baseline::divides_in_unit_format)
    {
        for &output in &options.outputs {
            let c = UnitChoice {
                output,
                ..UnitChoice::default()
            };
            if !out.contains(&c) {
                out.push(c);
            }
        }
    }
    out
}

/// The datapath with its pipeline scheduled for `target` (the unit's stages follow the
/// device it is measured on).
pub fn for_target(dp: &Datapath, target: crate::eda::target::Target) -> Datapath {
    if dp.config.target == target {
        return dp.clone();
    }
    Datapath::new(&dp.config.clone().scheduled(target, dp.config.pipeline))
        .expect("a valid configuration stays valid on another target")
}

/// The reciprocal method and output format of a design built with the unit's
/// `choice`: the unit's own; a baseline has no reciprocal, and its output is fixed point
/// except for the two divides, which divide in the unit's output format.
pub fn design_choice(choice: UnitChoice, design: DesignKind) -> (Option<Reciprocal>, OutputFormat) {
    match design.baseline() {
        Some(b) => (None, b.output_format(choice.output)),
        None => (Some(choice.reciprocal), choice.output),
    }
}

/// Pipeline latency in cycles of a design.
pub fn design_latency(dp: &Datapath, design: DesignKind) -> u32 {
    match design.baseline() {
        Some(b) => b.latency(&baseline_datapath(dp, b)),
        None => dp.latency(),
    }
}

/// The file-name stem of a design in one unit configuration: the design's name, and
/// `unit-{reciprocal}-{output}` for a unit configuration other than the default (which keeps
/// the names, and so the cache entries, of sweeps from before the choice existed).
pub(super) fn design_stem(design: DesignKind, unit: UnitChoice) -> String {
    if design == DesignKind::Unit && !unit.is_default() {
        format!("unit-{}-{}", unit.reciprocal.name(), unit.output.name())
    } else if design != DesignKind::Unit && !unit.is_default() {
        // A baseline in a float output format: only the format names it.
        format!("{design}-{}", unit.output.name())
    } else {
        design.name().to_string()
    }
}
