//! Running a sweep: all of it here ([`run`]), or for a farm the plan of the missing jobs
//! ([`plan`]), one job at a time ([`run_job`]) and the outputs from the cache ([`collect`]).

use crate::sweep::designs::design_stem;
use crate::sweep::estimate::estimate_seconds;
use crate::sweep::jobs::{Done, DoneKey, Job, JobSpec, execute};
use crate::sweep::options::SweepOptions;
use crate::sweep::reports::SweepSummary;
use crate::sweep::state::State;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Checks before any work that the output folder, the cache folder and the `--plan` file
/// can be written (a file where a folder is wanted, a folder that takes no file, …); the
/// error names the path.
pub fn check_output_paths(options: &SweepOptions, plan: Option<&Path>) -> std::io::Result<()> {
    crate::fsutil::check_output_dir(&options.out)?;
    crate::fsutil::check_output_dir(&options.cache_dir())?;
    if let Some(file) = plan {
        match file.parent().filter(|p| !p.as_os_str().is_empty()) {
            // A missing folder of the plan is created, as for the outputs.
            Some(dir) if !dir.exists() => crate::fsutil::check_output_dir(dir)?,
            _ => crate::fsutil::check_output_file(file)?,
        }
    }
    Ok(())
}

/// The jobs whose results are missing from the cache (accuracy first, then the tool jobs,
/// W = 16 first), without running anything.
pub fn plan(options: &SweepOptions) -> Result<Vec<JobSpec>, String> {
    Ok(State::load(options)?.missing())
}

/// The one line `sweep --collect` fails with when jobs are missing: how many, and which
/// (the first eight, then how many more).
pub fn missing_line(missing: &[JobSpec]) -> String {
    let n = missing.len();
    let shown: Vec<String> = missing.iter().take(8).map(JobSpec::describe).collect();
    let more = if n > shown.len() {
        format!(" and {} more", n - shown.len())
    } else {
        String::new()
    };
    format!(
        "{n} job{} missing from the cache: {}{more} (run them, e.g. from `--plan`, then collect again)",
        if n == 1 { "" } else { "s" },
        shown.join(", ")
    )
}

/// Assembles the outputs from the cache alone; returns the summary and the jobs still
/// missing (their rows say so).
pub fn collect(options: &SweepOptions) -> Result<(SweepSummary, Vec<JobSpec>), String> {
    let state = State::load(options)?;
    let missing = state.missing();
    Ok((state.assemble(options, 0)?, missing))
}

/// Computes exactly one job of `options` (one width; for tool jobs one design and one
/// flow, given by `job`: `accuracy`, `synth` or `sim`) into the cache, atomically. `key`,
/// when given, must be the job's cache entry name (the plan's line was made by the same
/// configuration and tools). Returns the entry's path.
pub fn run_job(options: &SweepOptions, job: &str, key: Option<&str>) -> Result<PathBuf, String> {
    let mut state = State::load(options)?;
    let cache = options.cache_dir();
    std::fs::create_dir_all(&cache).map_err(|e| format!("{}: {e}", cache.display()))?;
    let mut want = state
        .missing()
        .into_iter()
        .filter(|j| job_is(job, j.job))
        .collect::<Vec<_>>();
    if want.is_empty() {
        // Already computed (by another machine, or an earlier run): nothing to do.
        let all = State::load(&SweepOptions {
            cache: Some(PathBuf::from("/nonexistent-schlick-rtl-cache")),
            ..options.clone()
        })?
        .missing();
        let file = all
            .iter()
            .find(|j| key.is_none_or(|k| j.file == k) && job_is(job, j.job))
            .map(|j| j.file.clone())
            .ok_or_else(|| format!("the job does not match key {}", key.unwrap_or("(none)")))?;
        return Ok(cache.join(file));
    }
    if let Some(k) = key {
        want.retain(|j| j.file == k);
        if want.is_empty() {
            return Err(format!(
                "key {k} is not this job's (another configuration or other tool versions: re-plan)"
            ));
        }
    }
    if want.len() != 1 {
        return Err(format!(
            "{} jobs match; give one width, one design and one target",
            want.len()
        ));
    }
    let spec = want.remove(0);
    match spec.job {
        None => {
            let i = state
                .accuracy
                .iter()
                .position(|j| {
                    j.result
                        .as_ref()
                        .is_err_and(|p| p.file_name().is_some_and(|f| f == spec.file.as_str()))
                })
                .expect("planned accuracy job");
            state.compute_accuracy(i, options)?;
        }
        Some(_) => {
            let task = state
                .tasks
                .iter()
                .find(|t| t.path.file_name().is_some_and(|f| f == spec.file.as_str()))
                .expect("planned task");
            execute(task, options);
        }
    }
    let path = cache.join(&spec.file);
    if !path.exists() {
        return Err(format!("{}: not written", path.display()));
    }
    Ok(path)
}

/// Whether a planned job is of the kind `job` names (`accuracy`, `synth` or `sim`).
fn job_is(job: &str, planned: Option<Job>) -> bool {
    matches!(
        (job, planned),
        ("accuracy", None) | ("synth", Some(Job::Synth(_))) | ("sim", Some(Job::Sim))
    )
}

/// Runs the sweep and writes `sweep.csv`, `sweep.json`, `report.md` and the plots into
/// `options.out`.
pub fn run(options: &SweepOptions) -> Result<SweepSummary, String> {
    let cache = options.cache_dir();
    std::fs::create_dir_all(&cache).map_err(|e| format!("{}: {e}", cache.display()))?;
    let mut state = State::load(options)?;
    if options.progress {
        let accuracy = state.accuracy.iter().filter(|j| j.result.is_err()).count();
        let targets = if options.synth {
            format!(" x {} targets", state.flows.len())
        } else {
            String::new()
        };
        eprintln!(
            "sweep: {} widths x {} designs ({} unit configurations){targets}: {} results to compute ({accuracy} accuracy, {} tool runs), {} from the cache{}",
            state.datapaths.len(),
            options.selected_designs().count(),
            options.units().len(),
            accuracy + state.tasks.len(),
            state.tasks.len(),
            state.cached_count(),
            match estimate_seconds(&cache, &state.tasks, options.tool_runs()) {
                Some((s, n)) => format!(
                    "; about {:.0} min of tool time (scaled from {n} earlier runs in the cache)",
                    s / 60.0
                ),
                None if state.tasks.is_empty() => String::new(),
                None => "; no earlier runs in the cache to estimate the time from".into(),
            }
        );
    }
    let started = Instant::now();
    let terminal = options.progress && std::io::stderr().is_terminal();
    let bar = if terminal {
        let bar = indicatif::ProgressBar::new((state.accuracy.len() + state.tasks.len()) as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos}/{len} {msg}",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        bar
    } else {
        indicatif::ProgressBar::hidden()
    };
    let mut computed = 0usize;

    // Accuracy, one job at a time (each uses every core).
    for i in 0..state.accuracy.len() {
        let job = &state.accuracy[i];
        bar.set_message(match job.unit {
            Some(u) => format!("accuracy unit {} W={}", u.name(), job.dp.config.bits),
            None => format!("accuracy W={}", job.dp.config.bits),
        });
        if job.result.is_err() {
            state.compute_accuracy(i, options)?;
            computed += 1;
        }
        bar.inc(1);
    }

    // Synthesis, place and route, simulation: `jobs` at a time.
    let tasks = std::mem::take(&mut state.tasks);
    let results: Mutex<Vec<(DoneKey, Done)>> = Mutex::new(Vec::new());
    let next = AtomicUsize::new(0);
    let finished = AtomicUsize::new(0);
    let jobs = options.jobs.max(1).min(tasks.len().max(1));
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(task) = tasks.get(i) else { break };
                    let design = design_stem(task.design, task.unit);
                    let what = match task.job {
                        Job::Synth(f) => format!("{design} W={} {}", task.bits, f.name()),
                        Job::Sim => format!("{design} W={} verilator", task.bits),
                    };
                    bar.set_message(what.clone());
                    let result = execute(task, options);
                    results
                        .lock()
                        .expect("no panic while holding the lock")
                        .push(((task.bits, task.design, task.unit, task.job), result));
                    bar.inc(1);
                    let n = finished.fetch_add(1, Ordering::SeqCst) + 1;
                    if !terminal && options.progress {
                        let elapsed = started.elapsed().as_secs_f64();
                        let left = elapsed / n as f64 * (tasks.len() - n) as f64;
                        eprintln!(
                            "sweep: {n}/{} done ({what}), {:.0} s elapsed, about {:.0} s left",
                            tasks.len(),
                            elapsed,
                            left
                        );
                    }
                }
            });
        }
    });
    computed += tasks.len();
    for (key, result) in results.into_inner().expect("threads joined") {
        state.done.insert(key, (result, false));
    }
    bar.finish_and_clear();
    state.assemble(options, computed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::datapath::Datapath;
    use crate::datapath::output::{OutputFormat, Reciprocal};

    #[test]
    fn the_default_unit_keeps_the_cache_keys_of_before() {
        // The multi-hour sweep caches hold entries under these keys: the default configuration
        // (newton/fixed) must keep its datapath hash, so the configuration may not serialize
        // its default reciprocal and output. (This file name is the W = 8 accuracy entry of
        // the HX8K default unit, the schedule of `auto` at the modeled ceiling; it moves only
        // with the design.)
        let before = "accuracy-w8-b5d313e24bf46e28.json";
        let dir = tempfile::tempdir().unwrap();
        let mut o = SweepOptions::new(vec![8], dir.path());
        o.progress = false;
        let files = |o: &SweepOptions| -> Vec<String> {
            plan(o).unwrap().into_iter().map(|j| j.file).collect()
        };
        assert_eq!(files(&o), [before]);
        o.reciprocals = vec![Reciprocal::Newton];
        o.outputs = vec![OutputFormat::Fixed];
        assert_eq!(files(&o), [before], "the defaults given explicitly");
        o.reciprocals = vec![Reciprocal::Newton, Reciprocal::Table];
        o.outputs = vec![OutputFormat::Fixed, OutputFormat::Float];
        let all = files(&o);
        assert_eq!(
            all[0], before,
            "other configurations leave the default's key"
        );
        assert!(
            all[1..].iter().all(|f| f.starts_with("accuracy-unit-")),
            "{all:?}"
        );

        let config = o.config(8).unwrap();
        let text = serde_json::to_string(&config).unwrap();
        assert!(
            !text.contains("\"reciprocal\"") && !text.contains("\"output\""),
            "{text}"
        );
        let explicit = config
            .clone()
            .with_unit(Reciprocal::Newton, OutputFormat::Fixed);
        assert_eq!(
            Datapath::new(&explicit).unwrap().hash,
            Datapath::new(&config).unwrap().hash
        );
        let other =
            serde_json::to_string(&config.with_unit(Reciprocal::Table, OutputFormat::Float))
                .unwrap();
        assert!(
            other.contains("\"reciprocal\":\"table\"") && other.contains("\"output\":\"float\"")
        );
    }
}
