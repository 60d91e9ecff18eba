//! The rows of a sweep from what is in hand: each width × target × design (× unit
//! configuration) with its accuracy and cost, or a note saying what is missing.

use crate::datapath::Datapath;
use crate::eda::synth::{self, Flow};
use crate::eda::tools;
use crate::sweep::accuracy::{Accuracy, ENERGY_MAX_BITS, EnergyRecord, WidthAccuracy};
use crate::sweep::baselines::Baseline;
use crate::sweep::cost::{Cost, SimCost};
use crate::sweep::designs::{baseline_choices, design_choice, design_latency};
use crate::sweep::jobs::{Done, Job};
use crate::sweep::options::{SweepOptions, UnitChoice};
use crate::sweep::reports::{SweepSummary, write_outputs};
use crate::sweep::row::{DesignKind, Row};
use crate::sweep::state::{Measured, State};

/// A row's datapaths, measured and scheduled for its target, or why they were not built.
type Built<'a> = Result<(&'a Datapath, &'a Datapath), &'a String>;

impl State {
    /// The rows, the summary and the output files from what is in hand.
    pub(super) fn assemble(
        self,
        options: &SweepOptions,
        computed: usize,
    ) -> Result<SweepSummary, String> {
        let mut rows = Vec::new();
        let mut from_cache = Vec::new();
        let mut longest: Vec<(f64, String)> = Vec::new();
        let cached = self.cached_count();
        for (i, dp) in self.datapaths.iter().enumerate() {
            let w = dp.config.bits;
            let width = self.width_accuracy(w);
            for (fi, flow) in self.flows.iter().enumerate() {
                for design in options.selected_designs() {
                    // (configuration, measured and scheduled datapaths, or why not built).
                    let variants: Vec<(UnitChoice, Built)> = if design == DesignKind::Unit {
                        self.units[i]
                            .iter()
                            .map(|b| {
                                let built = match (&b.measured, &b.per_flow[fi]) {
                                    (Ok(m), Ok(s)) => Ok((m, s)),
                                    (_, Err(e)) | (Err(e), _) => Err(e),
                                };
                                (b.choice, built)
                            })
                            .collect()
                    } else {
                        baseline_choices(options, design)
                            .into_iter()
                            .filter_map(|c| {
                                let b = self.baseline_dps[i].iter().find(|b| b.0 == c)?;
                                let built = match &b.1 {
                                    Ok(bdp) => Ok((bdp, bdp)),
                                    Err(e) => Err(e),
                                };
                                Some((c, built))
                            })
                            .collect()
                    };
                    for (unit, built) in variants {
                        let (measured, scheduled) = match built {
                            Ok(pair) => pair,
                            Err(_) if design != DesignKind::Unit => continue,
                            Err(reason) => {
                                rows.push(not_built_row(dp, unit, *flow, reason));
                                from_cache.push(false);
                                continue;
                            }
                        };
                        let (acc, fresh) = match (design, unit.is_default()) {
                            (DesignKind::Unit, false) => match self.unit_accuracy(w, unit) {
                                Some((a, f)) => {
                                    (Some((&a.unit, a.energy.as_ref(), a.evals_per_second)), f)
                                }
                                None => (None, false),
                            },
                            // A float divide is correctly rounded (its model is checked
                            // against the exact rounding in the tests): no accuracy job.
                            (_, false) => (None, false),
                            _ => match width {
                                Some((a, f)) => (width_part(a, design), f),
                                None => (None, false),
                            },
                        };
                        let key = (w, design, unit, Job::Synth(*flow));
                        let cost = self.done.get(&key);
                        let sim = self.done.get(&(w, design, unit, Job::Sim));
                        let cost_ref = cost.and_then(|(d, _)| match d {
                            Done::Synth(c) => Some(&**c),
                            Done::Sim(_) => None,
                        });
                        let sim_ref = sim.and_then(|(d, _)| match d {
                            Done::Sim(c) => Some(c),
                            Done::Synth(_) => None,
                        });
                        let row = make_row(
                            &RowSource {
                                measured,
                                scheduled,
                                design,
                                unit,
                                flow: *flow,
                                accuracy: acc,
                                cost: cost_ref,
                                sim: sim_ref,
                            },
                            options,
                        );
                        let what = if design == DesignKind::Unit && options.several_units() {
                            format!("unit {}", unit.name())
                        } else {
                            design.name().to_string()
                        };
                        for (s, tool) in [(row.yosys_s, "yosys"), (row.pnr_s, "nextpnr")] {
                            if let Some(s) = s {
                                longest.push((s, format!("{tool} {what} W={w} {}", flow.name())));
                            }
                        }
                        from_cache
                            .push(!fresh && cost.is_none_or(|c| c.1) && sim.is_none_or(|s| s.1));
                        rows.push(row);
                    }
                }
            }
        }
        longest.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        longest.dedup();
        longest.truncate(8);
        let versions: Vec<String> = self
            .flows
            .iter()
            .zip(&self.flow_versions)
            .filter(|(_, v)| !v.is_empty())
            .map(|(f, v)| format!("{}: {}", f.name(), v.join(", ")))
            .chain((!self.verilator_version.is_empty()).then(|| self.verilator_version.clone()))
            .collect();
        let mut widths = Vec::new();
        let mut units = Vec::new();
        for j in self.accuracy {
            match j.result {
                Ok(Measured::Width(a)) => widths.push(*a),
                Ok(Measured::Unit(a)) => units.push(*a),
                Err(_) => {}
            }
        }
        let summary = SweepSummary {
            rows,
            from_cache,
            widths,
            units,
            computed,
            cached,
            longest,
        };
        std::fs::create_dir_all(&options.out)
            .map_err(|e| format!("{}: {e}", options.out.display()))?;
        write_outputs(options, &summary, &versions.join("; "))?;
        Ok(summary)
    }
}

/// A design's part of a width's accuracy: (accuracy, energy, model evaluations per second);
/// `None` for the multiplier, which computes no lobe.
fn width_part(
    a: &WidthAccuracy,
    design: DesignKind,
) -> Option<(&Accuracy, Option<&EnergyRecord>, f64)> {
    match design {
        DesignKind::Unit => Some((&a.unit, a.energy.as_ref(), a.evals_per_second[0])),
        DesignKind::Baseline(b) => match b {
            Baseline::NaiveDivide => Some((&a.naive_divide, None, a.evals_per_second[1])),
            Baseline::NaiveSquare => Some((&a.naive_square, None, a.evals_per_second[2])),
            Baseline::PipelinedDivide => Some((&a.pipelined_divide, None, a.evals_per_second[3])),
            Baseline::Multiplier => None,
        },
    }
}

/// What one row is made from.
struct RowSource<'a> {
    /// The datapath the row's accuracy was measured on (its hash is the row's).
    measured: &'a Datapath,
    /// The same scheduled for the row's target (the unit's latency and table).
    scheduled: &'a Datapath,
    design: DesignKind,
    unit: UnitChoice,
    flow: Flow,
    /// (accuracy, ρ_q, model evaluations per second), when measured.
    accuracy: Option<(&'a Accuracy, Option<&'a EnergyRecord>, f64)>,
    cost: Option<&'a Cost>,
    sim: Option<&'a SimCost>,
}

/// The row of a unit configuration that was not built at this width on this target.
fn not_built_row(dp: &Datapath, unit: UnitChoice, flow: Flow, reason: &str) -> Row {
    Row {
        bits: dp.config.bits,
        design: DesignKind::Unit.name().into(),
        target: flow.target.name().into(),
        flow: flow.name(),
        form: dp.config.form.name().into(),
        reciprocal: Some(unit.reciprocal.name().into()),
        output: Some(unit.output.name().into()),
        not_built: Some(reason.to_string()),
        note: format!("not built: {reason}"),
        ..Row::default()
    }
}

fn make_row(src: &RowSource, options: &SweepOptions) -> Row {
    let (dp, design, flow, cost, sim) = (src.measured, src.design, src.flow, src.cost, src.sim);
    let mut notes: Vec<String> = Vec::new();
    let accuracy = src.accuracy.map(|a| a.0);
    let evals = src.accuracy.map(|a| a.2);
    let lobe = design.computes_lobe();
    if design != DesignKind::Unit && !src.unit.is_default() {
        notes.push(format!(
            "{} output: correctly rounded (≤ ½ ulp), checked against the exact rounding by the tests, not measured here",
            src.unit.output.name()
        ));
    } else if lobe && accuracy.is_none() {
        notes.push("accuracy missing: its job has not run (see --plan)".into());
    }
    let latency = design_latency(src.scheduled, design);
    let (reciprocal, output) = design_choice(src.unit, design);
    let unit = reciprocal.is_some();
    let mut row = Row {
        bits: dp.config.bits,
        design: design.name().into(),
        target: flow.target.name().into(),
        flow: flow.name(),
        form: dp.config.form.name().into(),
        reciprocal: reciprocal.map(|r| r.name().into()),
        output: Some(output.name().into()),
        config_hash: dp.hash.clone(),
        latency_cycles: latency,
        model_evals_per_s: evals,
        ..Row::default()
    };
    if let Some(a) = accuracy {
        row.accuracy_mode = Some(a.mode.clone());
        row.inputs_checked = Some(a.inputs);
        row.failures = Some(a.failures);
        row.max_err_ulps = Some(a.max_ulps);
        row.rms_err_ulps = Some(a.rms_ulps);
        row.max_err_abs = Some(a.max_abs);
        row.rms_err_abs = Some(a.rms_abs);
        row.correct_bits = Some(if a.max_abs > 0.0 {
            -a.max_abs.log2()
        } else {
            f64::from(dp.config.bits) + 1.0
        });
        row.peak_rel_err = Some(a.peak_rel);
        if let Some(wi) = &a.worst {
            row.worst_c = Some(wi.c);
            row.worst_n = Some(wi.n);
            row.worst_coef = Some(wi.coef);
        }
    }
    if unit {
        let table = src.scheduled;
        row.table_rom_bits = Some(table.table_bits_total());
        match src.accuracy.and_then(|a| a.1) {
            Some(e) => {
                row.rho_n_count = Some(e.n_count);
                row.rho_n_sampled = Some(e.sampled);
                row.rho_unit_min = Some(e.unit_min.0);
                row.rho_unit_max = Some(e.unit_max.0);
                row.rho_fit_min = Some(e.fit_min.0);
                row.rho_fit_max = Some(e.fit_max.0);
                row.rho_fit_max_n = Some(e.fit_max.1);
                row.rho_continuous_max = Some(e.continuous_max.0);
            }
            None if accuracy.is_some() => notes.push(format!(
                "rho_q not computed above W={ENERGY_MAX_BITS} (2^W evaluations per pass per n)"
            )),
            None => {}
        }
    }
    match cost {
        Some(c) => {
            if let Some(s) = &c.synth {
                let gates = flow.target.is_gates();
                if !gates {
                    row.luts = Some(s.unit.luts);
                    row.lut4 = Some(s.unit.lut4);
                    row.carries = Some(s.unit.carries);
                    row.dsps = Some(s.unit.dsps);
                    row.brams = Some(s.unit.ram_blocks);
                    row.ram_bits = Some(s.unit.ram_bits);
                }
                row.ffs = Some(s.unit.ffs);
                row.gates = s.unit.gates;
                row.nand2_eq = s.unit.nand2_eq;
                row.depth = s.unit.depth;
                row.yosys_s = Some(s.yosys_seconds);
                row.tools = Some(s.tools.join(", "));
                // Checked against the seeds asked for: a cached report missing one says so.
                let checked = s
                    .timing
                    .as_ref()
                    .map(|t| t.checked(&synth::pnr_seeds(options.pnr_seeds)));
                row.fits = Some(checked.as_ref().map_or(s.misfit.is_none(), |t| t.fits));
                if let Some(why) = &s.misfit
                    && s.timing.is_none()
                {
                    notes.push(why.clone());
                }
                match &checked {
                    Some(t) => {
                        row.logic_cells = t.logic_cells;
                        row.pnr_s = Some(t.seconds);
                        row.fmax_mhz = t.fmax_mhz;
                        row.fmax_min_mhz = t.fmax_min_mhz;
                        row.fmax_max_mhz = t.fmax_max_mhz;
                        row.fmax_seeds =
                            Some(synth::seed_fmax_list(&t.seeds)).filter(|s| !s.is_empty());
                        row.critical_path = t.critical_path.clone();
                        if let Some(f) = t.fmax_mhz {
                            row.ns_per_result = Some(1000.0 / f);
                            row.latency_ns = Some(1000.0 / f * f64::from(latency));
                        }
                        if !t.note.is_empty() {
                            notes.push(t.note.clone());
                        }
                    }
                    None if gates => {}
                    None => notes.push("no place and route (--no-pnr): no Fmax".into()),
                }
            }
            if let Some(e) = &c.synth_error {
                notes.push(format!("synthesis: {e}"));
            }
        }
        None if !options.synth => notes.push("no --synth: hardware cost not measured".into()),
        None => notes.push("hardware cost missing: its job has not run (see --plan)".into()),
    }
    if let Some(s) = sim {
        if let Some(r) = &s.sim {
            row.verilator_build_s = Some(r.build_seconds);
            row.vectors_per_s = Some(r.vectors_per_second);
        }
        if let Some(e) = &s.sim_error {
            notes.push(format!("simulation: {e}"));
        }
    } else if options.synth && tools::find_tool("verilator").is_none() {
        notes.push("verilator not installed: no simulation rate".into());
    }
    row.note = notes.join("; ");
    row
}
