//! How long the missing tool jobs of a plan will take, scaled from the runs the cache holds.

use crate::sweep::cache::load_cached;
use crate::sweep::cost::Cost;
use crate::sweep::designs::design_stem;
use crate::sweep::jobs::{CostTask, Job};
use crate::sweep::options::SweepOptions;
use crate::sweep::state::State;
use serde::Serialize;
use std::path::Path;
use std::time::Duration;

/// Tool seconds of one cached synthesis result: (design, width, flow, seconds).
fn cached_times(cache: &Path) -> Vec<(String, u32, String, f64)> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(cache) else {
        return out;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(rest) = name.strip_prefix("cost-") else {
            continue;
        };
        let Some(cost) = load_cached::<Cost>(&e.path()) else {
            continue;
        };
        let Some(s) = cost.synth else { continue };
        let seconds = s.yosys_seconds + s.timing.as_ref().map_or(0.0, |t| t.seconds);
        // cost-{design}-w{W}-{flow}-{key}.json: the design may hold '_' but not "-w".
        let Some((design, after)) = rest.split_once("-w") else {
            continue;
        };
        let mut parts = after.splitn(2, '-');
        let (Some(w), Some(flow_key)) = (parts.next(), parts.next()) else {
            continue;
        };
        let Some((flow, _)) = flow_key.rsplit_once('-') else {
            continue;
        };
        if let Ok(w) = w.parse() {
            out.push((design.to_string(), w, flow.to_string(), seconds));
        }
    }
    out
}

/// An estimate of the tool seconds each synthesis job of `tasks` will take: from the nearest
/// width of the same design and flow in the cache, scaled by (W / W')² (products grow with the
/// square of the width); `None` for a job with no such reference.
fn estimate_each(cache: &Path, tasks: &[CostTask], tool_runs: u32) -> Vec<Option<f64>> {
    let known = cached_times(cache);
    tasks
        .iter()
        .map(|t| {
            let Job::Synth(flow) = t.job else {
                return None;
            };
            let name = flow.name();
            let design = design_stem(t.design, t.unit);
            known
                .iter()
                .filter(|k| k.0 == design && k.2 == name)
                .min_by_key(|k| k.1.abs_diff(t.bits))
                .map(|(_, w, _, s)| {
                    // A job stops at the time limit of each of its tool runs.
                    let cap = f64::from(tool_runs) * t.limit.as_secs_f64();
                    (s * (f64::from(t.bits) / f64::from(*w)).powi(2)).min(cap)
                })
        })
        .collect()
}

/// The estimated tool seconds of `tasks` in all and how many jobs had a reference.
pub(super) fn estimate_seconds(
    cache: &Path,
    tasks: &[CostTask],
    tool_runs: u32,
) -> Option<(f64, usize)> {
    let each: Vec<f64> = estimate_each(cache, tasks, tool_runs)
        .into_iter()
        .flatten()
        .collect();
    (!each.is_empty()).then(|| (each.iter().sum(), each.len()))
}

/// What a plan is expected to cost, from the cache's own measured runs (see
/// [`SweepOptions::cache_dir`]).
#[derive(Clone, Debug, Serialize, schemars::JsonSchema)]
pub struct PlanEstimate {
    /// Synthesis jobs in the plan.
    pub synth_jobs: usize,
    /// Of those, the ones with a measured reference (same design and flow, another width).
    pub estimated_jobs: usize,
    /// Their estimated tool seconds in all.
    pub total_seconds: f64,
    /// The longest single job's estimate, seconds (no farm finishes sooner).
    pub longest_seconds: f64,
    /// The longest job.
    pub longest_job: String,
}

impl PlanEstimate {
    /// The plan's estimate line for `machines` machines (docs/farm.md): the jobs scaled from
    /// measured runs, and for the jobs with no measured reference the bound the tool limit
    /// sets (each stops at `tool_runs` × `tool_limit`: Yosys, and nextpnr once per seed);
    /// never a guess.
    pub fn line(
        &self,
        machines: usize,
        tool_limit: Duration,
        tool_runs: u32,
        jobs: usize,
    ) -> String {
        if self.synth_jobs == 0 {
            return format!(
                "estimate: no synthesis jobs; the {jobs} accuracy and Verilator jobs take seconds to minutes each (not estimated)"
            );
        }
        let hours = |s: f64| s / 3600.0;
        let bound = f64::from(tool_runs) * tool_limit.as_secs_f64();
        let unknown = self.synth_jobs - self.estimated_jobs;
        if self.estimated_jobs == 0 {
            let total = bound * unknown as f64;
            let wall = (total / machines.max(1) as f64).max(bound);
            return format!(
                "estimate (0 of {} synthesis jobs have a measured run in the cache to scale from): at most {:.1} h of tool time (each job stops at {tool_runs} × --tool-limit, {:.0} min); on {machines} machines at most {:.1} h of wall time",
                self.synth_jobs,
                hours(total),
                bound / 60.0,
                hours(wall)
            );
        }
        let mut text = format!(
            "estimate ({} of {} synthesis jobs scaled from measured runs in the cache): {:.1} h of tool time; longest job {:.0} min ({}); on {machines} machines about {:.1} h of wall time",
            self.estimated_jobs,
            self.synth_jobs,
            hours(self.total_seconds),
            self.longest_seconds / 60.0,
            self.longest_job,
            hours(self.wall_seconds(machines))
        );
        if unknown > 0 {
            text += &format!(
                "; the other {unknown} at most {:.1} h more (each stops at twice --tool-limit)",
                hours(bound * unknown as f64)
            );
        }
        text
    }

    /// Wall seconds on `machines` machines of one job slot each: the total spread over them,
    /// but never less than the longest job.
    pub fn wall_seconds(&self, machines: usize) -> f64 {
        (self.total_seconds / machines.max(1) as f64).max(self.longest_seconds)
    }
}

/// The estimate of the jobs missing for `options`.
pub fn estimate_plan(options: &SweepOptions) -> Result<PlanEstimate, String> {
    let state = State::load(options)?;
    let each = estimate_each(&options.cache_dir(), &state.tasks, options.tool_runs());
    let mut e = PlanEstimate {
        synth_jobs: state
            .tasks
            .iter()
            .filter(|t| matches!(t.job, Job::Synth(_)))
            .count(),
        estimated_jobs: 0,
        total_seconds: 0.0,
        longest_seconds: 0.0,
        longest_job: String::new(),
    };
    for (t, s) in state.tasks.iter().zip(each) {
        let Some(s) = s else { continue };
        e.estimated_jobs += 1;
        e.total_seconds += s;
        if s > e.longest_seconds {
            e.longest_seconds = s;
            if let Job::Synth(f) = t.job {
                e.longest_job = format!(
                    "{} W={} {}",
                    design_stem(t.design, t.unit),
                    t.bits,
                    f.name()
                );
            }
        }
    }
    Ok(e)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wall_time_is_the_total_spread_but_never_below_the_longest_job() {
        let e = PlanEstimate {
            synth_jobs: 10,
            estimated_jobs: 10,
            total_seconds: 10_000.0,
            longest_seconds: 900.0,
            longest_job: "x".into(),
        };
        assert_eq!(e.wall_seconds(1), 10_000.0);
        assert_eq!(e.wall_seconds(4), 2_500.0);
        assert_eq!(e.wall_seconds(100), 900.0);
        assert_eq!(e.wall_seconds(0), 10_000.0);
    }
}
