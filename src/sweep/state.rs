//! What the cache holds and what is missing for a sweep's options ([`State`]): the
//! datapaths of every width and unit configuration, the accuracy jobs and the tool jobs.

use crate::datapath::Datapath;
use crate::eda::synth::{self, Design, Flow};
use crate::eda::target::Target;
use crate::eda::tools;
use crate::fsutil::write_atomic;
use crate::sweep::accuracy::{
    UnitAccuracy, WidthAccuracy, energy_plan, measure_accuracy, measure_unit_accuracy,
};
use crate::sweep::baselines::Baseline;
use crate::sweep::cache::{SCHEMA, hash_key, load_cached, usable};
use crate::sweep::cost::{Cost, SimCost};
use crate::sweep::designs::{baseline_choices, design_source, design_stem, for_target};
use crate::sweep::jobs::{CostTask, Done, DoneKey, Job, JobSpec};
use crate::sweep::options::{SweepOptions, UnitChoice};
use crate::sweep::row::DesignKind;
use std::collections::HashMap;
use std::path::PathBuf;

/// One unit configuration at one width: the datapaths it was built into, or why not.
pub(super) struct UnitBuild {
    pub(super) choice: UnitChoice,
    /// The datapath its accuracy is measured on: scheduled for the width's own target, like
    /// the default's, else for the first swept target where it builds; or why it built nowhere.
    pub(super) measured: Result<Datapath, String>,
    /// Per flow (the order of [`State::flows`]): scheduled for the flow's target, or why it was
    /// refused there (a table too large for that device's block RAM, say).
    pub(super) per_flow: Vec<Result<Datapath, String>>,
}

impl UnitBuild {
    fn new(options: &SweepOptions, base: &Datapath, choice: UnitChoice, flows: &[Flow]) -> Self {
        let build = |target: Target| -> Result<Datapath, String> {
            if choice.is_default() {
                return Ok(for_target(base, target));
            }
            let config = options
                .config(base.config.bits)
                .map_err(|e| e.to_string())?
                .scheduled(target, base.config.pipeline)
                .with_unit(choice.reciprocal, choice.output);
            Datapath::new(&config).map_err(|e| e.to_string())
        };
        let home = build(base.config.target);
        let per_flow: Vec<Result<Datapath, String>> = flows
            .iter()
            .map(|f| {
                if f.target == base.config.target {
                    home.clone()
                } else {
                    build(f.target)
                }
            })
            .collect();
        let measured = match home {
            Ok(dp) => Ok(dp),
            Err(e) => per_flow
                .iter()
                .find_map(|p| p.as_ref().ok().cloned())
                .ok_or(e),
        };
        UnitBuild {
            choice,
            measured,
            per_flow,
        }
    }
}

/// A measured accuracy: a width's (the default unit and the baselines), or one other unit
/// configuration's alone.
#[derive(Clone, Debug)]
pub(super) enum Measured {
    Width(Box<WidthAccuracy>),
    Unit(Box<UnitAccuracy>),
}

/// One accuracy job and what the cache holds for it.
pub(super) struct AccuracyJob {
    /// `None`: the width's job; `Some`: that unit configuration alone.
    pub(super) unit: Option<UnitChoice>,
    /// The datapath measured.
    pub(super) dp: Datapath,
    /// The cached result, or the path it goes to.
    pub(super) result: Result<Measured, PathBuf>,
    /// Computed in this run (its rows are not from the cache).
    pub(super) fresh: bool,
}

/// What the cache holds and what is missing for a sweep's options.
pub(super) struct State {
    /// The width's own datapath (the default unit configuration): the baselines' formats.
    pub(super) datapaths: Vec<Datapath>,
    /// Per width (the order of `datapaths`): every unit configuration swept (none without the
    /// unit design).
    pub(super) units: Vec<Vec<UnitBuild>>,
    /// Per width: the datapath of each output format the pipelined divide is swept in
    /// ([`baseline_choices`]; the width's own for the default), or why it does not build.
    pub(super) baseline_dps: Vec<Vec<(UnitChoice, Result<Datapath, String>)>>,
    pub(super) flows: Vec<Flow>,
    pub(super) flow_versions: Vec<Vec<String>>,
    pub(super) verilator_version: String,
    /// Every accuracy job, cached or not.
    pub(super) accuracy: Vec<AccuracyJob>,
    /// Missing tool jobs.
    pub(super) tasks: Vec<CostTask>,
    /// Finished tool jobs: (result, loaded from the cache).
    pub(super) done: HashMap<DoneKey, (Done, bool)>,
}

impl State {
    /// Looks every result of `options` up in the cache.
    pub(super) fn load(options: &SweepOptions) -> Result<State, String> {
        let out = &options.out;
        let cache = options.cache_dir();
        let verilator = options.synth && tools::tool_works("verilator");
        let datapaths: Vec<Datapath> = options
            .bits
            .iter()
            .map(|&w| options.config(w).and_then(|c| Datapath::new(&c)))
            .collect::<Result<_, _>>()
            .map_err(|e| e.to_string())?;
        let flows = options.flows();
        let limit = options.tool_limit.as_secs();
        let flow_versions: Vec<Vec<String>> = if options.synth {
            flows
                .iter()
                .map(|f| f.tool_versions(options.place_and_route))
                .collect()
        } else {
            vec![Vec::new(); flows.len()]
        };
        let verilator_version = if verilator {
            tools::tool_version("verilator")
        } else {
            String::new()
        };
        let with_unit = options.selected_designs().any(|d| d == DesignKind::Unit);
        let units: Vec<Vec<UnitBuild>> = datapaths
            .iter()
            .map(|dp| {
                if !with_unit {
                    return Vec::new();
                }
                options
                    .units()
                    .into_iter()
                    .map(|c| UnitBuild::new(options, dp, c, &flows))
                    .collect()
            })
            .collect();
        let baseline_dps: Vec<Vec<(UnitChoice, Result<Datapath, String>)>> = datapaths
            .iter()
            .map(|dp| {
                baseline_choices(options, DesignKind::Baseline(Baseline::PipelinedDivide))
                    .into_iter()
                    .map(|c| {
                        let built = if c.is_default() {
                            Ok(dp.clone())
                        } else {
                            Datapath::new(&dp.config.clone().with_unit(c.reciprocal, c.output))
                                .map_err(|e| e.to_string())
                        };
                        (c, built)
                    })
                    .collect()
            })
            .collect();
        // The width's job holds the default unit and the baselines that compute the lobe.
        let width_job = (with_unit && options.units().contains(&UnitChoice::default()))
            || options
                .selected_designs()
                .any(|d| d != DesignKind::Unit && d.computes_lobe());
        let accuracy_key = |dp: &Datapath, tag: &str| {
            hash_key(&[
                SCHEMA,
                &dp.hash,
                tag,
                &options.exhaustive_max_bits.to_string(),
                &options.random_inputs.to_string(),
                &options.seed.to_string(),
                &format!(
                    "{:?}",
                    energy_plan(dp.config.bits, options.exhaustive_max_bits, dp.config.n_max)
                ),
            ])
        };
        let mut accuracy = Vec::new();
        for (dp, builds) in datapaths.iter().zip(&units) {
            let w = dp.config.bits;
            if width_job {
                let key = accuracy_key(dp, Baseline::NaiveDivide.version());
                let path = cache.join(format!("accuracy-w{w}-{key}.json"));
                accuracy.push(AccuracyJob {
                    unit: None,
                    dp: dp.clone(),
                    result: load_cached::<WidthAccuracy>(&path)
                        .map(|a| Measured::Width(Box::new(a)))
                        .ok_or(path),
                    fresh: false,
                });
            }
            for b in builds.iter().filter(|b| !b.choice.is_default()) {
                let Ok(m) = &b.measured else { continue };
                let key = accuracy_key(m, "unit alone");
                let stem = design_stem(DesignKind::Unit, b.choice);
                let path = cache.join(format!("accuracy-{stem}-w{w}-{key}.json"));
                accuracy.push(AccuracyJob {
                    unit: Some(b.choice),
                    dp: m.clone(),
                    result: load_cached::<UnitAccuracy>(&path)
                        .map(|a| Measured::Unit(Box::new(a)))
                        .ok_or(path),
                    fresh: false,
                });
            }
        }
        let mut tasks = Vec::new();
        let mut done = HashMap::new();
        if options.synth {
            for ((dp, builds), bdps) in datapaths.iter().zip(&units).zip(&baseline_dps) {
                let w = dp.config.bits;
                for design in options.selected_designs() {
                    // (configuration, datapath of the Verilator run, datapath per flow).
                    let variants: Vec<(UnitChoice, Datapath, Vec<Option<Datapath>>)> =
                        if design == DesignKind::Unit {
                            builds
                                .iter()
                                .filter_map(|b| {
                                    let m = b.measured.as_ref().ok()?.clone();
                                    let per = b.per_flow.iter().map(|p| p.clone().ok()).collect();
                                    Some((b.choice, m, per))
                                })
                                .collect()
                        } else {
                            // The baselines are not scheduled, but their sources are taken as
                            // before so that their cache keys stay; the pipelined divide once
                            // per output format swept.
                            baseline_choices(options, design)
                                .into_iter()
                                .filter_map(|c| {
                                    let bdp = bdps.iter().find(|b| b.0 == c)?.1.as_ref().ok()?;
                                    let per = flows
                                        .iter()
                                        .map(|f| Some(for_target(bdp, f.target)))
                                        .collect();
                                    Some((c, bdp.clone(), per))
                                })
                                .collect()
                        };
                    for (unit, sim_dp, per_flow) in variants {
                        let stem = design_stem(design, unit);
                        let mut jobs: Vec<(Job, String, PathBuf, Design)> = Vec::new();
                        for ((flow, versions), fdp) in
                            flows.iter().zip(&flow_versions).zip(&per_flow)
                        {
                            let Some(fdp) = fdp else { continue };
                            let source = design_source(fdp, design);
                            let key = hash_key(&[
                                SCHEMA,
                                synth::FLOW_VERSION,
                                &flow.recipe(),
                                &source.digest(),
                                &flow.name(),
                                &versions.join(" | "),
                                &options.placement_key(),
                            ]);
                            jobs.push((
                                Job::Synth(*flow),
                                format!("cost-{stem}-w{w}-{}-{key}.json", flow.name()),
                                out.join("work")
                                    .join(format!("{stem}-w{w}-{}", flow.name())),
                                source,
                            ));
                        }
                        if verilator {
                            let source = design_source(&sim_dp, design);
                            let key = hash_key(&[
                                SCHEMA,
                                &source.digest(),
                                &verilator_version,
                                &options.sim_cycles.to_string(),
                            ]);
                            jobs.push((
                                Job::Sim,
                                format!("sim-{stem}-w{w}-{key}.json"),
                                out.join("work").join(format!("{stem}-w{w}-sim")),
                                source,
                            ));
                        }
                        for (job, file, dir, source) in jobs {
                            let path = cache.join(file);
                            let cached = match job {
                                Job::Synth(_) => load_cached::<Cost>(&path)
                                    .filter(|c| {
                                        let pnr_timeout = c
                                            .synth
                                            .as_ref()
                                            .and_then(|s| s.timing.as_ref())
                                            .is_some_and(|t| t.note.contains(synth::TIMED_OUT));
                                        usable(&c.synth_error, pnr_timeout, c.tool_limit_s, limit)
                                    })
                                    .map(|c| Done::Synth(Box::new(c))),
                                Job::Sim => load_cached::<SimCost>(&path)
                                    .filter(|c| usable(&c.sim_error, false, c.tool_limit_s, limit))
                                    .map(Done::Sim),
                            };
                            match cached {
                                Some(d) => {
                                    done.insert((w, design, unit, job), (d, true));
                                }
                                None => tasks.push(CostTask {
                                    limit: options.tool_limit,
                                    bits: w,
                                    design,
                                    unit,
                                    job,
                                    source,
                                    path,
                                    dir,
                                }),
                            }
                        }
                    }
                }
            }
        }
        // The default width first (its headline comparisons are available earliest), then
        // the smaller widths.
        tasks.sort_by_key(|t| (t.bits != 16, t.bits));
        Ok(State {
            datapaths,
            units,
            baseline_dps,
            flows,
            flow_versions,
            verilator_version,
            accuracy,
            tasks,
            done,
        })
    }

    /// Computes accuracy job `i` and caches it.
    pub(super) fn compute_accuracy(
        &mut self,
        i: usize,
        options: &SweepOptions,
    ) -> Result<(), String> {
        let job = &mut self.accuracy[i];
        if let Err(path) = &job.result {
            let (measured, text) = match job.unit {
                None => {
                    let a = measure_accuracy(&job.dp, options);
                    let text = serde_json::to_vec_pretty(&a);
                    (Measured::Width(Box::new(a)), text)
                }
                Some(_) => {
                    let a = measure_unit_accuracy(&job.dp, options);
                    let text = serde_json::to_vec_pretty(&a);
                    (Measured::Unit(Box::new(a)), text)
                }
            };
            let text = text.map_err(|e| e.to_string())?;
            write_atomic(path, &text).map_err(|e| format!("{}: {e}", path.display()))?;
            job.result = Ok(measured);
            job.fresh = true;
        }
        Ok(())
    }

    /// The width's accuracy job (the default unit and the baselines).
    pub(super) fn width_accuracy(&self, bits: u32) -> Option<(&WidthAccuracy, bool)> {
        self.accuracy.iter().find_map(|j| match &j.result {
            Ok(Measured::Width(a)) if j.dp.config.bits == bits => Some((&**a, j.fresh)),
            _ => None,
        })
    }

    /// The accuracy of one unit configuration other than the default.
    pub(super) fn unit_accuracy(
        &self,
        bits: u32,
        unit: UnitChoice,
    ) -> Option<(&UnitAccuracy, bool)> {
        self.accuracy.iter().find_map(|j| match &j.result {
            Ok(Measured::Unit(a)) if j.dp.config.bits == bits && j.unit == Some(unit) => {
                Some((&**a, j.fresh))
            }
            _ => None,
        })
    }

    /// Every job still missing, accuracy first.
    pub(super) fn missing(&self) -> Vec<JobSpec> {
        let mut jobs: Vec<JobSpec> = self
            .accuracy
            .iter()
            .filter_map(|j| {
                let path = j.result.as_ref().err()?;
                Some(JobSpec {
                    bits: j.dp.config.bits,
                    design: j.unit.map(|_| DesignKind::Unit),
                    job: None,
                    unit: j.unit.unwrap_or_default(),
                    file: path.file_name()?.to_string_lossy().into_owned(),
                })
            })
            .collect();
        jobs.extend(self.tasks.iter().map(|t| {
            JobSpec {
                bits: t.bits,
                design: Some(t.design),
                job: Some(t.job),
                unit: t.unit,
                file: t
                    .path
                    .file_name()
                    .unwrap_or_default()
                    .to_string_lossy()
                    .into_owned(),
            }
        }));
        jobs
    }

    /// Results loaded from the cache: accuracy jobs and tool jobs (synthesis and Verilator
    /// runs) alike, so that the count before a run and the count after it agree.
    pub(super) fn cached_count(&self) -> usize {
        let accuracy = self
            .accuracy
            .iter()
            .filter(|j| j.result.is_ok() && !j.fresh)
            .count();
        accuracy + self.done.values().filter(|(_, cached)| *cached).count()
    }
}
