//! Instruction count per model evaluation (run under `valgrind --tool=callgrind`).
use schlick_rtl::datapath::evaluate;
use schlick_rtl::datapath::{Config, Datapath};
use schlick_rtl::math::reference::Form;
use std::hint::black_box;
fn main() {
    let bits: u32 = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(16);
    let count: u64 = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(1_000_000);
    let dp = Datapath::new(&Config::new(bits, Form::Integral).unwrap()).unwrap();
    let one = 1u64 << bits;
    let coef = 1u64 << dp.coef.frac_bits;
    let mut acc = 0u128;
    for i in 0..count {
        let c = (i * 40503) % (one + 1);
        let n = 1 + (i * 7919) % 1023;
        acc = acc.wrapping_add(evaluate(black_box(&dp), c, n, coef).out());
    }
    println!("{acc}");
}
