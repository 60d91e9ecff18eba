//! The jobs of a sweep: tool jobs (a synthesis on one target, a Verilator run) and how one
//! runs, and the plan's description of a job ([`JobSpec`]) with its `sweep-job` command.

use crate::eda::synth::{Design, Flow, Yosys};
use crate::fsutil::write_atomic;
use crate::sweep::cost::{Cost, SimCost, measure_cost, measure_sim};
use crate::sweep::options::{SweepOptions, UnitChoice};
use crate::sweep::row::DesignKind;
use std::path::PathBuf;
use std::time::Duration;

/// One tool job: synthesis on one target, or the Verilator run (target-independent).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(super) enum Job {
    Synth(Flow),
    Sim,
}

/// What a tool job's result is filed under: width, design, the unit's configuration (the
/// default for the baselines) and the job.
pub(super) type DoneKey = (u32, DesignKind, UnitChoice, Job);

pub(super) struct CostTask {
    pub(super) limit: Duration,
    pub(super) bits: u32,
    pub(super) design: DesignKind,
    /// The unit's configuration (the default for a baseline).
    pub(super) unit: UnitChoice,
    pub(super) job: Job,
    pub(super) source: Design,
    pub(super) path: PathBuf,
    pub(super) dir: PathBuf,
}

/// A finished tool job.
#[derive(Clone, Debug)]
pub(super) enum Done {
    Synth(Box<Cost>),
    Sim(SimCost),
}

/// One job of a plan: an accuracy (`job` empty: the width's with `design` empty, or one unit
/// configuration's alone with `design` = unit), a synthesis on one target, or a Verilator run;
/// `file` is its cache entry's name (its key).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct JobSpec {
    /// W.
    pub bits: u32,
    /// The design (tool jobs, and the accuracy of a unit configuration alone).
    pub design: Option<DesignKind>,
    /// The tool job.
    pub(super) job: Option<Job>,
    /// The unit's configuration (the default for the baselines and the width's accuracy).
    pub unit: UnitChoice,
    /// The cache entry's file name.
    pub file: String,
}

impl JobSpec {
    /// A short description: `accuracy W=16`, `synth unit W=16 ecp5`, `sim unit W=16`, with
    /// the unit's configuration after `unit` when it is not the default
    /// (`synth unit table/fixed W=16 ecp5`).
    pub fn describe(&self) -> String {
        let what = match self.design {
            Some(DesignKind::Unit) if !self.unit.is_default() => {
                format!(" unit {}", self.unit.name())
            }
            Some(d) => format!(" {d}"),
            None => String::new(),
        };
        match self.job {
            Some(Job::Synth(f)) => format!("synth{what} W={} {}", self.bits, f.name()),
            Some(Job::Sim) => format!("sim{what} W={}", self.bits),
            None => format!("accuracy{what} W={}", self.bits),
        }
    }

    /// The `sweep-job` arguments that compute exactly this job under `options`.
    pub fn command_args(&self, options: &SweepOptions) -> Vec<String> {
        let mut a: Vec<String> = vec![
            "sweep-job".into(),
            "--bits".into(),
            self.bits.to_string(),
            "--form".into(),
            options.form.name().into(),
            "--n-max".into(),
            options.n_max.to_string(),
            "--n-frac-bits".into(),
            options.n_frac.to_string(),
        ];
        for o in options.overrides.specs() {
            a.extend(["--override".into(), o]);
        }
        if !self.unit.is_default() {
            a.extend([
                "--reciprocal".into(),
                self.unit.reciprocal.name().into(),
                "--output".into(),
                self.unit.output.name().into(),
            ]);
        }
        match (self.design, self.job) {
            (Some(d), Some(job)) => {
                a.extend(["--design".into(), d.name().into()]);
                match job {
                    Job::Synth(flow) => {
                        a.extend([
                            "--job".into(),
                            "synth".into(),
                            "--target".into(),
                            flow.target.name().into(),
                            "--yosys".into(),
                            match flow.yosys {
                                Yosys::System => "system".into(),
                                Yosys::Current => "current".into(),
                            },
                        ]);
                        if flow.booth {
                            a.push("--booth".into());
                        }
                        if options.place_and_route {
                            a.extend(["--pnr-seeds".into(), options.pnr_seeds.to_string()]);
                        } else {
                            a.push("--no-pnr".into());
                        }
                    }
                    Job::Sim => {
                        a.extend(["--job".into(), "sim".into()]);
                        a.extend(["--sim-cycles".into(), options.sim_cycles.to_string()]);
                    }
                }
                a.extend([
                    "--tool-limit".into(),
                    options.tool_limit.as_secs().to_string(),
                ]);
            }
            (design, _) => {
                if let Some(d) = design {
                    a.extend(["--design".into(), d.name().into()]);
                }
                a.extend(["--job".into(), "accuracy".into()]);
                a.extend([
                    "--exhaustive-max-bits".into(),
                    options.exhaustive_max_bits.to_string(),
                    "--random".into(),
                    options.random_inputs.to_string(),
                    "--seed".into(),
                    options.seed.to_string(),
                ]);
            }
        }
        a.extend([
            "--cache-dir".into(),
            options.cache_dir().display().to_string(),
            "--key".into(),
            self.file.clone(),
        ]);
        a
    }
}

/// Quotes a word for a POSIX shell when it needs it.
pub fn shell_quote(word: &str) -> String {
    if !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c))
    {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

/// The host name, recorded in every computed result.
fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|_| "unknown".into())
}

/// Runs one tool job and writes its cache entry atomically.
pub(super) fn execute(task: &CostTask, options: &SweepOptions) -> Done {
    // The job's work folder goes when the job ends, and on an interruption too.
    let _work = crate::eda::interrupt::remove_on_signal(&task.dir);
    let result = match task.job {
        Job::Synth(flow) => Done::Synth(Box::new(Cost {
            host: host_name(),
            ..measure_cost(&task.source, &task.dir, &options.synth_options(flow))
        })),
        Job::Sim => Done::Sim(SimCost {
            host: host_name(),
            ..measure_sim(
                &task.source,
                &task.dir,
                options.sim_cycles,
                options.tool_limit,
            )
        }),
    };
    let text = match &result {
        Done::Synth(c) => serde_json::to_vec_pretty(c),
        Done::Sim(c) => serde_json::to_vec_pretty(c),
    };
    if let Ok(text) = text {
        let _ = write_atomic(&task.path, &text);
    }
    let _ = std::fs::remove_dir_all(&task.dir);
    result
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::datapath::output::{OutputFormat, Reciprocal};
    use crate::eda::target::Target;

    #[test]
    fn shell_words_are_quoted_only_when_needed() {
        assert_eq!(shell_quote("--bits"), "--bits");
        assert_eq!(shell_quote("/a/b-c_d.json"), "/a/b-c_d.json");
        assert_eq!(shell_quote("a b"), "'a b'");
        assert_eq!(shell_quote("it's"), "'it'\\''s'");
        assert_eq!(shell_quote(""), "''");
    }

    #[test]
    fn plan_lines_carry_the_configuration_and_the_key() {
        let mut o = SweepOptions::new(vec![8], "/tmp/out");
        o.overrides.set("table_bits=6").unwrap();
        let spec = JobSpec {
            bits: 8,
            design: Some(DesignKind::Unit),
            job: Some(Job::Synth(Flow::new(Target::Ecp5))),
            unit: UnitChoice::default(),
            file: "cost-unit-w8-ecp5-0123.json".into(),
        };
        let a = spec.command_args(&o).join(" ");
        for part in [
            "sweep-job --bits 8",
            "--override table_bits=6",
            "--design unit --job synth --target ecp5 --yosys system",
            "--tool-limit 900",
            "--cache-dir /tmp/out/cache --key cost-unit-w8-ecp5-0123.json",
        ] {
            assert!(a.contains(part), "{part}: {a}");
        }
        assert_eq!(spec.describe(), "synth unit W=8 ecp5");
        assert!(!a.contains("--reciprocal") && !a.contains("--output"));

        // Another unit configuration says so, and its accuracy job names the unit.
        let table = UnitChoice {
            reciprocal: Reciprocal::Table,
            output: OutputFormat::Float,
        };
        let spec = JobSpec {
            bits: 8,
            design: Some(DesignKind::Unit),
            job: None,
            unit: table,
            file: "accuracy-unit-table-float-w8-0123.json".into(),
        };
        let a = spec.command_args(&o).join(" ");
        assert!(
            a.contains("--reciprocal table --output float --design unit --job accuracy"),
            "{a}"
        );
        assert_eq!(spec.describe(), "accuracy unit table/float W=8");
    }
}
