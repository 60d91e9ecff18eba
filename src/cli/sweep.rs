//! `schlick-rtl sweep` (accuracy, area and time per width and target, beside the baselines;
//! `--plan` and `--collect` for farms) and `schlick-rtl sweep-job` (one result of a plan).

use super::common::{ConfigArgs, PnrArgs, YosysArgs, print_json};
use super::values::{Design, List, count, int_in, list_of, one_of, seconds, within};
use super::{Failure, Output};
use crate::datapath::{MAX_BITS, MIN_BITS};
use crate::error::InputError;
use crate::sweep::{self, SweepOptions};
use std::path::PathBuf;

/// The options a sweep and each of its jobs share (they are part of every cache key).
#[derive(clap::Args, Debug, Clone)]
pub struct SweepConfig {
    /// The shared configuration flags, applied at every width.
    #[command(flatten)]
    config: ConfigArgs,
    #[command(flatten)]
    yosys: YosysArgs,
    #[command(flatten)]
    pnr: PnrArgs,
    /// Yosys cell counts only, no nextpnr (much faster; no Fmax).
    #[arg(long)]
    no_pnr: bool,
    /// Widest W checked exhaustively (6..=16); sampled above.
    #[arg(long, value_name = "W", default_value_t = 16, value_parser = int_in(6u32, 16))]
    exhaustive_max_bits: u32,
    /// Random inputs per width above the exhaustive limit (besides the hard cases).
    #[arg(long, value_name = "K", default_value_t = 10_000_000, value_parser = count())]
    random: u64,
    /// Seed of the random inputs.
    #[arg(long, default_value_t = 1, value_parser = count())]
    seed: u64,
    /// Clock cycles of each Verilator throughput run (1000..=100000000).
    #[arg(
        long,
        value_name = "CYCLES",
        default_value_t = 200_000,
        value_parser = int_in(1000u64, 100_000_000)
    )]
    sim_cycles: u64,
    /// Time limit of each tool run in seconds (60..=86400); a run stopped there is reported.
    #[arg(long, value_name = "SECONDS", default_value_t = 900, value_parser = seconds())]
    tool_limit: u64,
    /// Cache directory (default OUT/cache); results are keyed by everything they depend on.
    #[arg(long, value_name = "DIR")]
    cache_dir: Option<PathBuf>,
}

impl SweepConfig {
    /// The validated options for `bits` into `out`, with every width's configuration checked.
    fn options(
        &self,
        bits: Vec<u32>,
        out: PathBuf,
        synth: bool,
    ) -> Result<SweepOptions, InputError> {
        let base = self.config.config(16)?;
        if base.n_frac != 0 {
            return Err(InputError::new(
                "--n-frac-bits",
                base.n_frac,
                "0 (the sweep checks integer exponents)",
            ));
        }
        let targets = self
            .config
            .targets()?
            .unwrap_or_else(|| vec![crate::eda::target::Target::Hx8k]);
        // The unit is measured in every (reciprocal, output) pair; a pair a width cannot build
        // becomes a "not built" row, so only the default configuration is checked below.
        let reciprocals = self
            .config
            .reciprocals()?
            .unwrap_or_else(|| vec![crate::datapath::output::Reciprocal::default()]);
        let outputs = self
            .config
            .outputs()?
            .unwrap_or_else(|| vec![crate::datapath::output::OutputFormat::default()]);
        let (yosys, booth) = self.yosys.choice()?;
        if self.no_pnr && !synth {
            return Err(InputError::new(
                "--no-pnr",
                "without --synth",
                "--no-pnr only with --synth",
            ));
        }
        let mut options = SweepOptions::new(bits, out);
        options.form = base.form;
        options.n_max = base.n_max;
        options.n_frac = base.n_frac;
        options.overrides = base.overrides;
        options.synth = synth;
        options.place_and_route = !self.no_pnr;
        options.pnr_seeds = self.pnr.pnr_seeds;
        options.exhaustive_max_bits = self.exhaustive_max_bits;
        options.random_inputs = self.random;
        options.seed = self.seed;
        options.sim_cycles = self.sim_cycles;
        options.tool_limit = std::time::Duration::from_secs(self.tool_limit);
        options.targets = targets;
        options.reciprocals = reciprocals;
        options.outputs = outputs;
        options.yosys = yosys;
        options.booth = booth;
        options.cache = self.cache_dir.clone();
        // The baselines take the default configuration's formats at every width.
        for &w in &options.bits {
            crate::datapath::Datapath::new(&options.config(w)?)?;
        }
        Ok(options)
    }
}

/// Arguments of `sweep`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Widths: a range LO..HI (both ends included), LO..=HI, one width, or a list 8,12,16.
    #[arg(long, value_name = "RANGE", default_value = "8..12")]
    bits: String,
    #[command(flatten)]
    config: SweepConfig,
    /// Also synthesize (Yosys), place and route (nextpnr) and simulate (Verilator).
    #[arg(long)]
    synth: bool,
    /// Synthesis runs in parallel (1..=64).
    #[arg(long, value_name = "J", default_value_t = 1, value_parser = int_in(1usize, 64))]
    jobs: usize,
    /// Designs to include, comma-separated: unit, naive_divide, naive_square, multiplier,
    /// pipelined_divide.
    #[arg(
        long,
        value_name = "LIST",
        default_value = "unit,naive_divide,naive_square,multiplier,pipelined_divide",
        value_parser = list_of::<Design>()
    )]
    designs: List<Design>,
    /// Write the missing jobs to FILE, one `schlick-rtl sweep-job …` command a line (for GNU
    /// Parallel, Slurm or any job engine); compute nothing.
    #[arg(long, value_name = "FILE", conflicts_with = "collect")]
    plan: Option<PathBuf>,
    /// With --plan: the number of machines (one job slot each) to estimate the wall time for.
    #[arg(
        long,
        value_name = "M",
        default_value_t = 100,
        requires = "plan",
        value_parser = within(1usize.., "1 or more")
    )]
    machines: usize,
    /// Assemble the outputs from the cache alone and list the jobs still missing.
    #[arg(long)]
    collect: bool,
    /// Output directory (sweep.csv, sweep.json, report.md, plots, cache/).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

fn check_tools(options: &SweepOptions) -> Result<(), InputError> {
    if options.synth {
        for flow in options.flows() {
            crate::eda::synth::check_flow_tools(&flow, options.place_and_route).map_err(|e| {
                InputError::new(
                    "--target",
                    flow.target.name(),
                    format!("its tools installed: {e}"),
                )
            })?;
        }
    }
    Ok(())
}

/// Runs `sweep`.
pub fn run(args: Args, print: Output) -> Result<i32, Failure> {
    let bits = sweep::parse_bits(&args.bits)?;
    let mut options = args.config.options(bits, args.out.clone(), args.synth)?;
    options.designs = args.designs.0.iter().map(|d| d.0).collect();
    sweep::check_output_paths(&options, args.plan.as_deref())?;
    options.jobs = args.jobs;
    options.progress = !print.json;
    if let Some(file) = &args.plan {
        check_tools(&options)?;
        let jobs = sweep::plan(&options).map_err(Failure::Other)?;
        let exe = std::env::current_exe()
            .map(|p| p.display().to_string())
            .unwrap_or_else(|_| "schlick-rtl".into());
        let text: String = jobs
            .iter()
            .map(|j| {
                std::iter::once(exe.clone())
                    .chain(j.command_args(&options))
                    .map(|w| sweep::shell_quote(&w))
                    .collect::<Vec<_>>()
                    .join(" ")
                    + "\n"
            })
            .collect();
        if let Some(parent) = file.parent().filter(|p| !p.as_os_str().is_empty()) {
            crate::fsutil::create_dir_all(parent)?;
        }
        crate::fsutil::write_atomic(file, text.as_bytes())?;
        let estimate = sweep::estimate_plan(&options).map_err(Failure::Other)?;
        let wall = estimate.wall_seconds(args.machines);
        if print.json {
            print_json(&PlanReport {
                plan: file.display().to_string(),
                jobs: jobs.iter().map(|j| j.describe()).collect(),
                estimate,
                machines: args.machines,
                wall_seconds: wall,
            })?;
        } else {
            outln!(
                "sweep: {} jobs missing from {} -> {}",
                jobs.len(),
                options.cache_dir().display(),
                file.display()
            )?;
            outln!(
                "{}",
                estimate.line(
                    args.machines,
                    options.tool_limit,
                    options.tool_runs(),
                    jobs.len()
                )
            )?;
        }
        return Ok(0);
    }
    if args.collect {
        let (summary, missing) = sweep::collect(&options).map_err(Failure::Other)?;
        if print.json {
            print_json(&CollectReport {
                rows: summary.rows.len(),
                report: options.out.join("report.md").display().to_string(),
                missing: missing.iter().map(|j| j.describe()).collect(),
            })?;
        } else {
            for j in &missing {
                outln!("missing: {}", j.describe())?;
            }
            outln!(
                "sweep: {} rows assembled from the cache, {} jobs missing -> {}",
                summary.rows.len(),
                missing.len(),
                options.out.join("report.md").display()
            )?;
        }
        // Jobs still missing fail the collection (exit 1), the report written all the same.
        return match missing.len() {
            0 => Ok(0),
            _ => Err(Failure::Other(sweep::missing_line(&missing))),
        };
    }
    check_tools(&options)?;
    let summary = sweep::run(&options).map_err(Failure::Other)?;
    if print.json {
        print_json(&RunReport {
            rows: summary.rows,
            computed: summary.computed,
            cached: summary.cached,
            longest_runs: summary.longest,
            report: options.out.join("report.md").display().to_string(),
        })?;
    } else {
        outln!(
            "sweep: {} rows over {} widths ({} results computed, {} from cache) -> {}",
            summary.rows.len(),
            summary.widths.len(),
            summary.computed,
            summary.cached,
            options.out.join("report.md").display()
        )?;
    }
    Ok(0)
}

/// Arguments of `sweep-job`.
#[derive(clap::Args, Debug)]
pub struct JobArgs {
    /// W: the one width of this job.
    #[arg(long, value_name = "W", value_parser = int_in(MIN_BITS, MAX_BITS))]
    bits: u32,
    /// What to compute: accuracy (one width, or with --design unit one --reciprocal/--output
    /// pair other than the default), synth (one design on one target) or sim (one design's
    /// Verilator run).
    #[arg(long, value_name = "JOB", value_parser = one_of(&["accuracy", "synth", "sim"]))]
    job: String,
    /// The design (synth and sim jobs; `unit` for the accuracy of one unit configuration).
    #[arg(long, value_name = "DESIGN", required_if_eq_any = [("job", "synth"), ("job", "sim")])]
    design: Option<Design>,
    #[command(flatten)]
    config: SweepConfig,
    /// The cache entry this job must produce (from the plan); refused when the configuration
    /// or the tools here give another.
    #[arg(long, value_name = "KEY")]
    key: Option<String>,
}

/// Runs `sweep-job`.
pub fn run_job(args: JobArgs, print: Output) -> Result<i32, Failure> {
    let Some(cache) = args.config.cache_dir.clone() else {
        return Err(InputError::new(
            "--cache-dir",
            "(missing)",
            "the cache directory shared by the sweep's jobs",
        )
        .into());
    };
    let work = crate::fsutil::TempDir::in_system_temp()?;
    let synth = args.job != "accuracy";
    let mut options = args
        .config
        .options(vec![args.bits], work.path().to_path_buf(), synth)?;
    options.cache = Some(cache);
    options.progress = false;
    if let Some(d) = args.design {
        options.designs = vec![d.0];
    }
    if synth && options.targets.len() != 1 {
        return Err(InputError::new(
            "--target",
            options
                .targets
                .iter()
                .map(|t| t.name())
                .collect::<Vec<_>>()
                .join(","),
            "one target",
        )
        .into());
    }
    if args.job == "synth" {
        check_tools(&options)?;
    }
    sweep::check_output_paths(&options, None)?;
    let path = sweep::run_job(&options, &args.job, args.key.as_deref()).map_err(Failure::Other)?;
    if print.json {
        print_json(&JobReport {
            entry: path.display().to_string(),
        })?;
    } else {
        outln!("sweep-job: {}", path.display())?;
    }
    Ok(0)
}

/// What `sweep --plan --json` prints.
#[derive(serde::Serialize, schemars::JsonSchema)]
pub struct PlanReport {
    /// The plan file written.
    plan: String,
    /// The jobs missing from the cache, one line each.
    jobs: Vec<String>,
    /// The estimate of their tool time.
    estimate: sweep::PlanEstimate,
    /// The machines the wall time is estimated for.
    machines: usize,
    /// The estimated wall time on those machines, seconds.
    wall_seconds: f64,
}

impl crate::formats::PublicFormat for PlanReport {
    const NAME: &'static str = "sweep-plan";
    const VERSION: u32 = 1;
}

/// What `sweep --collect --json` prints.
#[derive(serde::Serialize, schemars::JsonSchema)]
pub struct CollectReport {
    /// Rows assembled from the cache.
    rows: usize,
    /// The report written.
    report: String,
    /// The jobs whose results are missing, one line each.
    missing: Vec<String>,
}

impl crate::formats::PublicFormat for CollectReport {
    const NAME: &'static str = "sweep-collect";
    const VERSION: u32 = 1;
}

/// What `sweep --json` prints.
#[derive(serde::Serialize, schemars::JsonSchema)]
pub struct RunReport {
    /// The rows of `sweep.csv`.
    rows: Vec<sweep::row::Row>,
    /// Results computed by this run.
    computed: usize,
    /// Results taken from the cache.
    cached: usize,
    /// The longest tool runs: seconds and what ran.
    longest_runs: Vec<(f64, String)>,
    /// The report written.
    report: String,
}

impl crate::formats::PublicFormat for RunReport {
    const NAME: &'static str = "sweep-run";
    // Version 2: rows with the Fmax spread over the placement seeds and the pipelined divide in
    // each float output format swept; the configurations' `reciprocal` takes multipartite and
    // poly.
    const VERSION: u32 = 2;
}

/// What `sweep-job --json` prints.
#[derive(serde::Serialize, schemars::JsonSchema)]
pub struct JobReport {
    /// The cache entry written.
    entry: String,
}

impl crate::formats::PublicFormat for JobReport {
    const NAME: &'static str = "sweep-job";
    const VERSION: u32 = 1;
}
