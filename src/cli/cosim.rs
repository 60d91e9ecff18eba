//! `schlick-rtl cosim`: generate, build, run the RTL against the model's vectors.

use super::Failure;
use super::common::DatapathArgs;
use super::rtlargs::{CoefArgs, SelectionArgs};
use crate::cosim::{self, CosimError, CosimOptions, Simulator};
use crate::error::InputError;
use crate::vectors;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `cosim`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    datapath: DatapathArgs,
    #[command(flatten)]
    coef: CoefArgs,
    #[command(flatten)]
    selection: SelectionArgs,
    /// verilator (default) or icarus.
    #[arg(long, value_name = "SIM", default_value = "verilator")]
    sim: String,
    /// Run this vectors file instead of generating vectors (e.g. a hand-edited one).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["exhaustive", "random", "hard"])]
    vectors: Option<PathBuf>,
    /// Probability of a bubble (in_valid low) per cycle.
    #[arg(long, default_value_t = 0.05)]
    bubbles: f64,
    /// Probability of a stall (ce low) per cycle.
    #[arg(long, default_value_t = 0.05)]
    stalls: f64,
    /// Verilator: write a VCD of the cycles before the first mismatch to FILE.
    #[arg(long, value_name = "FILE")]
    trace: Option<PathBuf>,
    /// Verilator: independent simulation threads, each on a contiguous share of the vectors
    /// (default 0: automatic, one per million vectors up to the number of cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Do not stop at the first mismatch.
    #[arg(long)]
    keep_going: bool,
    /// Root of the cached builds (default build/cosim).
    #[arg(long, value_name = "DIR")]
    build_dir: Option<PathBuf>,
    /// C++ optimization flag of the Verilator build.
    #[arg(long, default_value = "-O3", allow_hyphen_values = true)]
    cxx_opt: String,
}

fn failure(e: CosimError) -> Failure {
    match e {
        CosimError::MissingSimulator(e) | CosimError::Input(e) => Failure::Input(e),
        other => Failure::Other(other.to_string()),
    }
}

/// Runs `cosim`.
pub fn run(args: Args) -> Result<i32, Failure> {
    let sim: Simulator = args
        .sim
        .parse()
        .map_err(|_| InputError::new("--sim", &args.sim, "verilator or icarus"))?;
    cosim::require(sim).map_err(failure)?;
    let dp = args.datapath.datapath()?;
    let options = args.coef.options(&dp)?;
    if !["-O0", "-O1", "-O2", "-O3", "-Os"].contains(&args.cxx_opt.as_str()) {
        return Err(
            InputError::new("--cxx-opt", &args.cxx_opt, "-O0, -O1, -O2, -O3 or -Os").into(),
        );
    }
    if args.trace.is_some() && sim != Simulator::Verilator {
        return Err(InputError::new("--trace", "given", "only with --sim verilator").into());
    }
    let jobs = args.jobs.unwrap_or(0);
    if jobs > 64 {
        return Err(InputError::new("--jobs", jobs, "0..=64 (0: automatic)").into());
    }
    let copts = CosimOptions {
        simulator: sim,
        seed: args.selection.seed,
        bubbles: args.bubbles,
        stalls: args.stalls,
        trace: args.trace.clone(),
        jobs,
        keep_going: args.keep_going,
        build_dir: args
            .build_dir
            .clone()
            .unwrap_or_else(cosim::default_build_dir),
        cxx_opt: args.cxx_opt.clone(),
    };
    println!(
        "cosim W={} form={} hash={} latency={} sim={} {}",
        dp.config.bits,
        dp.config.form.name(),
        dp.hash,
        dp.latency(),
        sim.name(),
        options.describe()
    );
    let start = Instant::now();
    let report = match &args.vectors {
        Some(path) => cosim::cosim_file(&dp, &options, path, &copts, true),
        None => {
            let selection = args.selection.selection(&dp)?;
            if let vectors::Selection::Exhaustive { ns } = &selection {
                let shown: Vec<String> = ns
                    .iter()
                    .map(|&n| format!("{}", dp.n.value(n as u128)))
                    .collect();
                println!(
                    "vectors: every c code ({}) for n in {{{}}}",
                    (1u64 << dp.config.bits) + 1,
                    shown.join(",")
                );
            }
            let inputs = vectors::inputs(&dp, &selection)?;
            println!(
                "vectors: {} {} (model evaluated in {:.2} s so far)",
                inputs.len(),
                args.selection.label(),
                start.elapsed().as_secs_f64()
            );
            cosim::cosim_inputs(&dp, &options, &inputs, &copts, true)
        }
    }
    .map_err(failure)?;
    let summary = report.lines.pop_last_summary();
    println!(
        "{}: build {} ({:.2} s), {} vectors in {:.3} s of simulation: {:.3e} vectors/s, {} cycles; wall {:.2} s",
        sim.name(),
        if report.cached { "cached" } else { "fresh" },
        report.build_seconds,
        report.passed + report.failed,
        report.sim_seconds,
        report.vectors_per_second,
        report.cycles,
        start.elapsed().as_secs_f64()
    );
    println!("{summary}");
    Ok(if report.ok() { 0 } else { 1 })
}

trait PopSummary {
    fn pop_last_summary(&self) -> String;
}

impl PopSummary for Vec<String> {
    fn pop_last_summary(&self) -> String {
        self.iter()
            .rev()
            .find(|l| l.contains(" passed, ") && l.ends_with(" failed"))
            .cloned()
            .unwrap_or_else(|| "0 passed, 0 failed".into())
    }
}
