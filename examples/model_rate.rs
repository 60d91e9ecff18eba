//! Model evaluations per CPU-second of one thread (development aid: thread CPU time, so the
//! figure holds on a busy machine). `cargo run --release --example model_rate [W ...]`.
use schlick_rtl::datapath::{Config, Datapath};
use schlick_rtl::math::reference::Form;

fn cpu_seconds() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid pointer to a timespec.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

fn main() {
    let widths: Vec<u32> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("a width"))
        .collect();
    let widths = if widths.is_empty() {
        vec![12, 16, 24, 32]
    } else {
        widths
    };
    for bits in widths {
        let dp = Datapath::new(&Config::new(bits, Form::Integral).unwrap()).unwrap();
        let one = 1u64 << bits;
        let coef = 1u64 << dp.coef.frac_bits;
        let xs: Vec<(u64, u64, u64)> = (0..1u64 << 16)
            .map(|i| ((i * 40503) % (one + 1), 1 + (i * 7919) % 1023, coef))
            .collect();
        let t = cpu_seconds();
        let mut acc = 0u128;
        let reps = 50;
        for _ in 0..reps {
            acc = acc.wrapping_add(dp.fast.outputs(&xs).into_iter().fold(0, u128::wrapping_add));
        }
        let r = (reps * xs.len()) as f64 / (cpu_seconds() - t);
        let t = cpu_seconds();
        let top = (one + 1).min(1 << 16);
        for _ in 0..50 {
            dp.fast.batches(0, top, 100, coef, |_, b| {
                for i in 0..b.len() {
                    acc = acc.wrapping_add(b.output(i));
                }
            });
        }
        let r2 = (top * 50) as f64 / (cpu_seconds() - t);
        let t = cpu_seconds();
        for _ in 0..50 {
            dp.fast.batches(0, top, 100, coef, |_, b| {
                acc = acc.wrapping_add(b.len() as u128);
            });
        }
        let r3 = (top * 50) as f64 / (cpu_seconds() - t);
        if std::env::var("PROFILE").is_ok() {
            let times = schlick_rtl::datapath::model::profile(&dp.fast, 20000);
            for (line, t) in dp.fast.describe().lines().zip(&times) {
                println!(
                    "{:8.3} ns/elem  {line}",
                    t * 1e9 / (20000.0 * schlick_rtl::datapath::model::BATCH as f64)
                );
            }
        }
        println!("W={bits}: execution alone {:.1} M/s", r3 / 1e6);
        println!(
            "W={bits}: inputs {:.1} M/s, c codes {:.1} M/s per CPU-second; {} steps ({acc})",
            r / 1e6,
            r2 / 1e6,
            dp.fast.steps_len()
        );
    }
}
