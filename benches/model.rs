//! Model evaluations per second against the f64 reference formula on the same inputs.
//! `cargo bench --bench model`; the ratio is printed at the end.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use schlick_rtl::datapath::evaluate;
use schlick_rtl::datapath::{Config, Datapath};
use schlick_rtl::math::reference::{self, Form};
use std::hint::black_box;
use std::time::Instant;

const INPUTS: u64 = 1 << 16;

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

fn run_reference(dp: &Datapath, xs: &[(u64, u64, u64)]) -> f64 {
    let scale = (-(dp.config.bits as f64)).exp2();
    xs.iter()
        .map(|&(c, n, _)| reference::lobe(Form::Integral, c as f64 * scale, n as f64))
        .sum()
}

fn bench(c: &mut Criterion) {
    let mut ratios = Vec::new();
    for bits in [12u32, 16, 24, 32] {
        let dp = Datapath::new(&Config::new(bits, Form::Integral).unwrap()).unwrap();
        let xs = inputs(&dp);
        let mut group = c.benchmark_group(format!("W{bits}"));
        group.throughput(Throughput::Elements(INPUTS));
        group.bench_function("model", |b| b.iter(|| run_model(&dp, black_box(&xs))));
        group.bench_function("model_single", |b| {
            b.iter(|| run_model_single(&dp, black_box(&xs)))
        });
        group.bench_function("f64_reference", |b| {
            b.iter(|| run_reference(&dp, black_box(&xs)))
        });
        group.finish();
        // A direct measurement for the summary line (criterion keeps its own statistics).
        let rate = |f: &dyn Fn()| {
            let reps = 200;
            let t = Instant::now();
            for _ in 0..reps {
                f();
            }
            (reps as f64 * INPUTS as f64) / t.elapsed().as_secs_f64()
        };
        let model = rate(&|| {
            black_box(run_model(&dp, black_box(&xs)));
        });
        let reference = rate(&|| {
            black_box(run_reference(&dp, black_box(&xs)));
        });
        ratios.push((bits, model, reference));
    }
    for (bits, model, reference) in ratios {
        println!(
            "W={bits}: model {:.1} M evals/s, f64 formula {:.1} M evals/s, model/f64 = {:.2} (one core)",
            model / 1e6,
            reference / 1e6,
            model / reference
        );
    }
}

criterion_group! {
    name = benches;
    // Plots off: the numbers are what this bench is for (and the plot fonts are not needed).
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
