//! The bit-accurate model's speed at W = 12, 16, 24 and 32, in one run: evaluations per
//! CPU-second of one thread on the batch path (`dp.fast.outputs` over 2^16 inputs) and on
//! `Plan::batches` over consecutive c codes, the f64 reference formula on the same inputs,
//! and Verilator's one-thread simulation rate of the same design's generated RTL (the
//! sweep's harness, `sweep::measure_sim`: one pseudo-random vector per clock, outputs folded,
//! no per-register checks). `cargo bench --bench model`; the summary table is printed last.
//!
//! The model's figures are thread CPU time (`CLOCK_THREAD_CPUTIME_ID`), with wall time
//! beside them, so they hold on a busy machine. Verilator's rate is the harness's own
//! wall-clock timing of its simulation loop (the build is not counted); it is skipped, with
//! a note, when Verilator or Yosys (which reads the ports) is not installed.
//! `BENCH_SIM_CYCLES` sets the clocks of each Verilator run (default 2,000,000).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use schlick_rtl::datapath::evaluate;
use schlick_rtl::datapath::{Config, Datapath};
use schlick_rtl::eda::tools::find_tool;
use schlick_rtl::math::reference::{self, Form};
use std::hint::black_box;
use std::time::{Duration, Instant};

const INPUTS: u64 = 1 << 16;
const WIDTHS: [u32; 4] = [12, 16, 24, 32];
/// Thread CPU time each direct measurement runs for, at least.
const MEASURE_CPU_S: f64 = 0.6;
/// The exponents the c-code runs cycle through.
const CODE_NS: [u64; 4] = [1, 7, 100, 1023];

fn inputs(dp: &Datapath) -> Vec<(u64, u64, u64)> {
    let one = 1u64 << dp.config.bits;
    let coef = 1u64 << dp.coef.frac_bits;
    (0..INPUTS)
        .map(|i| ((i * 40503) % (one + 1), 1 + (i * 7919) % 1023, coef))
        .collect()
}

/// The model over all inputs at once: the compiled plan evaluated column by column.
fn run_model(dp: &Datapath, xs: &[(u64, u64, u64)]) -> u128 {
    dp.fast.outputs(xs).into_iter().fold(0, u128::wrapping_add)
}

/// One input at a time (`model::evaluate`, the whole trace).
fn run_model_single(dp: &Datapath, xs: &[(u64, u64, u64)]) -> u128 {
    xs.iter()
        .map(|&(c, n, coef)| evaluate(dp, c, n, coef).out())
        .fold(0, u128::wrapping_add)
}

/// c codes in [0, min(2^W + 1, 2^16)) for each of [`CODE_NS`] (`Plan::batches`, the
/// exhaustive check's and the energy search's path); returns the evaluations and a fold.
fn run_model_codes(dp: &Datapath) -> (u64, u128) {
    let top = ((1u64 << dp.config.bits) + 1).min(INPUTS);
    let coef = 1u64 << dp.coef.frac_bits;
    let mut acc = 0u128;
    for n in CODE_NS {
        dp.fast.batches(0, top, n, coef, |_, b| {
            for i in 0..b.len() {
                acc = acc.wrapping_add(b.output(i));
            }
        });
    }
    (top * CODE_NS.len() as u64, acc)
}

/// The f64 formula coef·f(c, n) on the same inputs.
fn run_reference(dp: &Datapath, xs: &[(u64, u64, u64)]) -> f64 {
    let scale = (-(dp.config.bits as f64)).exp2();
    let coef_scale = (-(dp.coef.frac_bits as f64)).exp2();
    xs.iter()
        .map(|&(c, n, coef)| {
            coef as f64 * coef_scale * reference::lobe(Form::Integral, c as f64 * scale, n as f64)
        })
        .sum()
}

fn cpu_seconds() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid pointer to a timespec.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

/// Evaluations per second of `f` (which returns how many it did), by thread CPU time and
/// by wall time, over at least [`MEASURE_CPU_S`] of CPU time.
struct Rate {
    cpu: f64,
    wall: f64,
}

fn measure(mut f: impl FnMut() -> u64) -> Rate {
    black_box(f()); // warm-up
    let (cpu0, wall0) = (cpu_seconds(), Instant::now());
    let mut evals = 0u64;
    while cpu_seconds() - cpu0 < MEASURE_CPU_S {
        evals += f();
    }
    Rate {
        cpu: evals as f64 / (cpu_seconds() - cpu0),
        wall: evals as f64 / wall0.elapsed().as_secs_f64(),
    }
}

/// Verilator's simulation rate of the design, or why there is none.
fn verilator_rate(dp: &Datapath, cycles: u64) -> Result<(f64, f64), String> {
    for tool in ["verilator", "yosys"] {
        if find_tool(tool).is_none() {
            return Err(format!("{tool} not installed"));
        }
    }
    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    let design = schlick_rtl::sweep::unit_design(dp);
    let cost =
        schlick_rtl::sweep::measure_sim(&design, dir.path(), cycles, Duration::from_secs(900));
    match (cost.sim, cost.sim_error) {
        (Some(s), _) => Ok((s.vectors_per_second, s.build_seconds)),
        (None, Some(e)) => Err(e),
        (None, None) => Err("no result".into()),
    }
}

struct Row {
    bits: u32,
    model: Rate,
    codes: Rate,
    reference: Rate,
    verilator: Result<(f64, f64), String>,
}

fn bench(c: &mut Criterion) {
    let cycles: u64 = std::env::var("BENCH_SIM_CYCLES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2_000_000);
    let mut rows = Vec::new();
    for bits in WIDTHS {
        let dp = Datapath::new(&Config::new(bits, Form::Integral).unwrap()).unwrap();
        let xs = inputs(&dp);
        let mut group = c.benchmark_group(format!("W{bits}"));
        group
            .sample_size(10)
            .warm_up_time(Duration::from_millis(300))
            .measurement_time(Duration::from_secs(1));
        group.throughput(Throughput::Elements(INPUTS));
        group.bench_function("model", |b| b.iter(|| run_model(&dp, black_box(&xs))));
        group.bench_function("model_single", |b| {
            b.iter(|| run_model_single(&dp, black_box(&xs)))
        });
        group.bench_function("f64_reference", |b| {
            b.iter(|| run_reference(&dp, black_box(&xs)))
        });
        group.finish();
        // The direct measurements for the summary (criterion keeps its own statistics).
        let model = measure(|| {
            black_box(run_model(&dp, black_box(&xs)));
            INPUTS
        });
        let codes = measure(|| {
            let (evals, acc) = run_model_codes(black_box(&dp));
            black_box(acc);
            evals
        });
        let reference = measure(|| {
            black_box(run_reference(&dp, black_box(&xs)));
            INPUTS
        });
        eprintln!("W={bits}: building the RTL with Verilator ...");
        let verilator = verilator_rate(&dp, cycles);
        match &verilator {
            Ok((rate, build)) => eprintln!(
                "W={bits}: Verilator {:.3} M vectors/s (built in {build:.0} s)",
                rate / 1e6
            ),
            Err(e) => eprintln!("W={bits}: Verilator skipped: {e}"),
        }
        rows.push(Row {
            bits,
            model,
            codes,
            reference,
            verilator,
        });
    }
    println!();
    println!(
        "Summary, one core: model and f64 in M evaluations per thread-CPU-second (wall-time rate in brackets)"
    );
    println!(
        "Verilator: the sweep's harness (sweep::measure_sim -> eda::synth::verilator_bench), one thread,"
    );
    println!(
        "  one pseudo-random vector per clock, outputs folded, WITHOUT per-register checks; {cycles} clocks,"
    );
    println!("  timed by the harness's wall clock over the simulation loop (build not counted).");
    println!(
        "{:>3} | {:>17} | {:>17} | {:>17} | {:>7} | {:>12} | {:>11}",
        "W",
        "model outputs()",
        "model batches(c)",
        "f64 formula",
        "mod/f64",
        "Verilator M/s",
        "model/Veril"
    );
    for r in &rows {
        let cell = |x: &Rate| format!("{:6.1} [{:6.1}]", x.cpu / 1e6, x.wall / 1e6);
        let (sim, ratio) = match &r.verilator {
            Ok((v, _)) => (format!("{:.3}", v / 1e6), format!("{:.0}", r.model.cpu / v)),
            Err(_) => ("skipped".to_string(), "-".to_string()),
        };
        println!(
            "{:>3} | {:>17} | {:>17} | {:>17} | {:>7.2} | {:>12} | {:>11}",
            r.bits,
            cell(&r.model),
            cell(&r.codes),
            cell(&r.reference),
            r.model.cpu / r.reference.cpu,
            sim,
            ratio
        );
    }
    for r in &rows {
        if let Err(e) = &r.verilator {
            println!("W={}: Verilator skipped: {e}", r.bits);
        }
    }
}

criterion_group! {
    name = benches;
    // Plots off: the numbers are what this bench is for (and the plot fonts are not needed).
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
