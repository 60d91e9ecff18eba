//! The compiled model's specializations and evaluation paths against the one definition of
//! each operation (`model::op`) and against each other: the fast u64 forms of leading zeros
//! and of products, the fast, tiled and natural-width plans over many configurations, the
//! batch path against one input at a time, and the frozen coefficient search against a full
//! evaluation. The last tests show the comparisons can fail: a deliberately different design
//! and a deliberately wrong operation are caught by the same checks.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use schlick_rtl::datapath::model::{BATCH, Plan, Trace, evaluate_plan, op};
use schlick_rtl::datapath::output::{OutputFormat, Reciprocal};
use schlick_rtl::datapath::target::Target;
use schlick_rtl::datapath::{Config, Datapath, Pipeline, Signal};
use schlick_rtl::math::reference::Form;
use schlick_rtl::verify::contract::{hard_cases, random_inputs};

fn mask(bits: u32) -> u64 {
    if bits >= 64 {
        u64::MAX
    } else {
        (1u64 << bits) - 1
    }
}

/// A value below 2^bits, often at an extreme: 0, 1, all ones or a random width.
fn operand(rng: &mut ChaCha8Rng, bits: u32) -> u64 {
    match rng.random_range(0..8u32) {
        0 => 0,
        1 => 1.min(mask(bits)),
        2 => mask(bits),
        3 => mask(bits) - rng.random_range(0..=mask(bits).min(15)),
        4 => rng.random::<u64>() & mask(rng.random_range(1..=bits)),
        _ => rng.random::<u64>() & mask(bits),
    }
}

/// The (frac, int_bits) pairs of the leading-zero checks: within a u64, int_bits ≤ 52.
const LZ_SHAPES: [(u32, u32); 9] = [
    (0, 1),
    (0, 16),
    (3, 17),
    (8, 24),
    (12, 40),
    (0, 52),
    (11, 52),
    (20, 33),
    (31, 20),
];

/// The first x (with its frac and int_bits) where `lz` differs from `op::leading_zeros`: every
/// integer part below 2^16 (and below 2^int_bits), then random ones up to 2^int_bits.
fn lz_difference(lz: impl Fn(u64, u32, u32) -> u64) -> Option<(u64, u32, u32)> {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for (frac, int_bits) in LZ_SHAPES {
        let exhaustive = 0..1u64 << int_bits.min(16);
        let random: Vec<u64> = (0..100_000).map(|_| operand(&mut rng, int_bits)).collect();
        for int in exhaustive.chain(random) {
            // Any fraction bits below the integer part.
            let x = (int << frac) | (rng.random::<u64>() & mask(frac));
            if lz(x, frac, int_bits) != op::leading_zeros::<u64>(x, frac, int_bits) {
                return Some((x, frac, int_bits));
            }
        }
    }
    None
}

#[test]
fn leading_zeros_small_is_leading_zeros() {
    assert_eq!(lz_difference(op::leading_zeros_small), None);
}

/// Whether `mul_shr_split` applies to these operands: each below 2^63, a product of at most
/// 96 bits, 32 ≤ k < 96, half's low 32 bits zero (so k > 32 when rounding) and p + half
/// below 2^96 (the limb sum p_hi + half_hi then fits a u64). The word.rs doc states only
/// the first three; each of the others has a counter-example (see `a_wrong_operation_is_caught`
/// and the report with this file): at k = 32 a rounding's half is dropped, at k ≥ 96 the u64
/// shift is out of range, and near 2^96 the sum wraps. No compiled plan of W = 6..32 meets
/// them (the k = 32 splits are truncations, the largest k is 62; the configuration test
/// below finds no difference), but the plan's guard does not exclude them.
fn split_applies(a: u64, b: u64, k: u32, half: u128) -> bool {
    let p = u128::from(a) * u128::from(b);
    a < 1 << 63
        && b < 1 << 63
        && p < 1 << 96
        && (32..96).contains(&k)
        && half & 0xffff_ffff == 0
        && p + half < 1 << 96
}

#[test]
fn mul_shr_split_is_mul_shr() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let (mut checked, mut rounded) = (0u32, 0u32);
    while checked < 400_000 {
        // Operands of at most 63 held bits, a product of at most 96, a shift of at least 32,
        // the product mask the whole product, as the plan fuses them.
        let ha = rng.random_range(1..=63u32);
        let hb = rng.random_range(1..=63u32);
        if ha + hb > 96 || ha + hb < 33 {
            continue;
        }
        let k = rng.random_range(32..=(ha + hb).min(95));
        let (a, b) = (operand(&mut rng, ha), operand(&mut rng, hb));
        let pm = (1u128 << (ha + hb)) - 1;
        let m = if rng.random::<bool>() {
            u64::MAX
        } else {
            mask(ha + hb + 1 - k)
        };
        for half in [0, 1u128 << (k - 1)] {
            if !split_applies(a, b, k, half) {
                continue;
            }
            let split = op::mul_shr_split(a, b, k, (half >> 32) as u64, m);
            let fused = op::mul_shr(a, b, pm, k, half, m);
            assert_eq!(
                split, fused,
                "a={a:#x} ({ha} bits) b={b:#x} ({hb} bits) k={k} half={half:#x} m={m:#x}"
            );
            // And the unfused pair from the one definition.
            let p = op::mul::<u128>(a.into(), b.into(), pm);
            let unfused = if half == 0 {
                op::shr::<u128>(p, k, m.into())
            } else {
                op::round_nearest::<u128>(p, k, half, m.into())
            };
            assert_eq!(fused as u128, unfused);
            rounded += u32::from(half != 0);
        }
        checked += 1;
    }
    assert!(rounded > 100_000, "{rounded} roundings checked");
}

#[test]
fn narrow_products_are_mul() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..500_000 {
        let a = operand(&mut rng, 32);
        let b = operand(&mut rng, 64);
        let m = mask(rng.random_range(1..=64));
        assert_eq!(
            op::mul_narrow(a, b, m),
            op::mul::<u64>(a, b, m),
            "a={a:#x} b={b:#x} m={m:#x}"
        );
        let b32 = b & mask(32);
        assert_eq!(
            op::mul32(a, b32, m),
            op::mul::<u64>(a, b32, m),
            "a={a:#x} b={b32:#x} m={m:#x}"
        );
    }
}

/// The configurations the plans are compared on; `None` where the design does not build
/// (only a reciprocal table too large for its width is allowed to fail).
fn configurations() -> Vec<(String, Option<Datapath>)> {
    let mut out = Vec::new();
    for (i, bits) in [8u32, 12, 16, 24, 32].into_iter().enumerate() {
        let form = if i % 2 == 0 {
            Form::Integral
        } else {
            Form::Printed
        };
        for output in [
            OutputFormat::Fixed,
            OutputFormat::Float,
            OutputFormat::Binary16,
            OutputFormat::Binary32,
        ] {
            for reciprocal in [Reciprocal::Newton, Reciprocal::Digit, Reciprocal::Table] {
                for target in [Target::Hx8k, Target::Ecp5] {
                    let config = Config::new(bits, form)
                        .unwrap()
                        .with_unit(reciprocal, output)
                        .scheduled(target, Pipeline::Auto);
                    let name = format!("W={bits} {form:?} {output:?} {reciprocal:?} {target:?}");
                    match Datapath::new(&config) {
                        Ok(dp) => out.push((name, Some(dp))),
                        Err(e) => {
                            assert_eq!(reciprocal, Reciprocal::Table, "{name}: {e}");
                            out.push((name, None));
                        }
                    }
                }
            }
        }
    }
    out
}

/// Hard cases kept per configuration, at most (some have 10^5: table boundaries at every n).
const HARD_CASES: usize = 2500;

/// The hard cases (every one, or an even sample of [`HARD_CASES`] with the first and last)
/// and random legal inputs, as (c, n, coef).
fn inputs(dp: &Datapath, random: u64, seed: u64) -> Vec<(u64, u64, u64)> {
    let hard = hard_cases(dp);
    let step = hard.len().div_ceil(HARD_CASES).max(1);
    let sample = hard.iter().step_by(step).chain(hard.last()).copied();
    sample
        .chain(random_inputs(dp, random, seed))
        .map(|i| (i.c, i.n, i.coef))
        .collect()
}

/// The inputs on which two plans give different named signals, output or saturation.
fn trace_mismatches(p: &Plan, q: &Plan, xs: &[(u64, u64, u64)]) -> Vec<(u64, u64, u64)> {
    xs.iter()
        .copied()
        .filter(|&(c, n, k)| evaluate_plan(p, c, n, k) != evaluate_plan(q, c, n, k))
        .collect()
}

/// The inputs on which two plans' batch path gives different outputs.
fn output_mismatches(p: &Plan, q: &Plan, xs: &[(u64, u64, u64)]) -> usize {
    let (a, b) = (p.outputs(xs), q.outputs(xs));
    assert_eq!(a.len(), xs.len());
    a.iter().zip(&b).filter(|(x, y)| x != y).count()
}

#[test]
fn fast_tiled_and_natural_plans_agree_on_every_configuration() {
    let configs = configurations();
    let mut built = 0;
    for (seed, (name, dp)) in configs.iter().enumerate() {
        let Some(dp) = dp else { continue };
        built += 1;
        let xs = inputs(dp, 600, seed as u64);
        let natural = Plan::compile_natural(&dp.graph);
        let bad = trace_mismatches(&dp.fast, &dp.plan, &xs);
        assert!(
            bad.is_empty(),
            "{name}: fast ≠ tiled at {:?}",
            &bad[..bad.len().min(4)]
        );
        let bad = trace_mismatches(&dp.fast, &natural, &xs);
        assert!(
            bad.is_empty(),
            "{name}: fast ≠ natural at {:?}",
            &bad[..bad.len().min(4)]
        );
        // The batch path equals the single path, on every plan.
        let single: Vec<Trace> = xs
            .iter()
            .map(|&(c, n, k)| evaluate_plan(&dp.fast, c, n, k))
            .collect();
        for plan in [&dp.fast, &dp.plan, &natural] {
            let batch = plan.outputs(&xs);
            for (i, (t, out)) in single.iter().zip(&batch).enumerate() {
                assert_eq!(t.out(), *out, "{name}: batch ≠ single at {:?}", xs[i]);
            }
            let mut k = 0;
            plan.batches_of(&xs, |first, b| {
                assert_eq!(first, k);
                for i in 0..b.len() {
                    assert_eq!(b.trace(i), single[first + i], "{name}: {:?}", xs[first + i]);
                    assert_eq!(b.saturated(i), single[first + i].saturated);
                }
                k += b.len();
            });
            assert_eq!(k, xs.len());
        }
        // Consecutive c codes over batch boundaries, against one input at a time.
        let one = 1u64 << dp.config.bits;
        let (_, n, coef) = xs[xs.len() / 2];
        let (lo, hi) = (one.saturating_sub(2 * BATCH as u64 + 7), one + 1);
        let mut next = lo;
        dp.fast.batches(lo, hi, n, coef, |start, b| {
            assert_eq!(start, next);
            for i in 0..b.len() {
                let c = start + i as u64;
                assert_eq!(
                    b.trace(i),
                    evaluate_plan(&dp.plan, c, n, coef),
                    "{name}: c={c}"
                );
            }
            next += b.len() as u64;
        });
        assert_eq!(next, hi);
    }
    // Every configuration without a table builds (asserted above), and some tables do.
    let tables = configs
        .iter()
        .filter(|(name, _)| name.contains("Table"))
        .count();
    assert!(
        built > configs.len() - tables,
        "{built} of {} built",
        configs.len()
    );
}

/// Outputs, saturation flags and F over [lo, hi) for one n and coefficient.
type Column = Vec<(u128, bool, u128)>;

fn full_run(dp: &Datapath, lo: u64, hi: u64, n: u64, coef: u64) -> Column {
    let mut out = Vec::new();
    dp.fast.batches(lo, hi, n, coef, |_, b| {
        out.extend((0..b.len()).map(|i| (b.output(i), b.saturated(i), b.signal(Signal::F, i))));
    });
    out
}

#[test]
fn frozen_coefficient_runs_equal_full_runs() {
    for (bits, output) in [
        (12, OutputFormat::Fixed),
        (16, OutputFormat::Float),
        (16, OutputFormat::Fixed),
        (24, OutputFormat::Binary16),
        (32, OutputFormat::Fixed),
        (32, OutputFormat::Binary32),
    ] {
        let config = Config::new(bits, Form::Integral)
            .unwrap()
            .with_unit(Reciprocal::Newton, output);
        let dp = Datapath::new(&config).unwrap();
        let one = 1u64 << bits;
        let max_coef = dp.coef.max_raw() as u64;
        let coef_one = 1u64 << dp.coef.frac_bits;
        let mut rng = ChaCha8Rng::seed_from_u64(u64::from(bits));
        for (lo, hi) in [
            (0, (3 * BATCH as u64 + 11).min(one + 1)),
            (one - 2 * BATCH as u64 - 5, one + 1),
        ] {
            for n in [1u64, 2, 37, 1023].map(|n| n << dp.config.n_frac) {
                let frozen = dp.fast.freeze(lo, hi, n, &[Signal::F]);
                let coefs = [
                    0,
                    1,
                    coef_one,
                    max_coef,
                    rng.random_range(0..=max_coef),
                    rng.random_range(0..=max_coef),
                ];
                for coef in coefs {
                    let mut got: Column = Vec::new();
                    let mut next = lo;
                    frozen.batches(coef, |start, b| {
                        assert_eq!(start, next);
                        got.extend(
                            (0..b.len())
                                .map(|i| (b.output(i), b.saturated(i), b.signal(Signal::F, i))),
                        );
                        next += b.len() as u64;
                    });
                    let want = full_run(&dp, lo, hi, n, coef);
                    assert_eq!(got.len(), want.len());
                    for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                        assert_eq!(
                            g,
                            w,
                            "W={bits} {output:?} n={n} coef={coef} c={}",
                            lo + i as u64
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn a_different_design_is_caught() {
    // One fraction bit fewer in a = n·u: the same input and output formats, a different
    // rounding inside. The comparisons above must see it.
    let dp = Datapath::new(&Config::new(16, Form::Integral).unwrap()).unwrap();
    let mut config = dp.config.clone();
    config.overrides.scale_frac = Some(dp.a.frac_bits - 2);
    let other = Datapath::new(&config).unwrap();
    assert_eq!(
        (dp.c, dp.n, dp.coef, dp.out),
        (other.c, other.n, other.coef, other.out)
    );
    let xs = inputs(&dp, 4000, 9);
    assert!(!trace_mismatches(&dp.fast, &other.fast, &xs).is_empty());
    assert!(!trace_mismatches(&dp.plan, &other.plan, &xs).is_empty());
    assert!(output_mismatches(&dp.fast, &other.fast, &xs) > 0);
    // And the same design is not flagged.
    assert_eq!(output_mismatches(&dp.fast, &dp.plan, &xs), 0);
}

#[test]
fn a_wrong_operation_is_caught() {
    // One integer part (3) counted wrong, and the narrow product without its high half.
    let off_at_three = |x: u64, frac: u32, int_bits: u32| {
        let lz = op::leading_zeros_small(x, frac, int_bits);
        if x >> frac == 3 { lz + 1 } else { lz }
    };
    assert!(lz_difference(off_at_three).is_some());
    let low_half_only = |a: u64, b: u64, m: u64| (a & mask(32)).wrapping_mul(b & mask(32)) & m;
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let caught = (0..1000).any(|_| {
        let (a, b) = (operand(&mut rng, 32), operand(&mut rng, 64));
        low_half_only(a, b, u64::MAX) != op::mul::<u64>(a, b, u64::MAX)
    });
    assert!(caught);
    // The split product outside its exact preconditions (see `split_applies`): a rounding
    // at k = 32, a shift of 96, a sum past 2^96. The same comparison sees each.
    let full = (1u128 << 96) - 1;
    for (a, b, k, half) in [
        (0x39862f4u64, 0x860du64, 32u32, 1u128 << 31),
        (0xffffffffffff8, 0x3c80c2f63b4, 96, 0),
        (0x7fffffffffff, 0x1fffffffffff6, 55, 1 << 54),
    ] {
        assert!(!split_applies(a, b, k, half));
        let split = op::mul_shr_split(a, b, k, (half >> 32) as u64, u64::MAX);
        assert_ne!(
            split,
            op::mul_shr(a, b, full, k, half, u64::MAX),
            "a={a:#x} k={k}"
        );
    }
}
