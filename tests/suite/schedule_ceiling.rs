//! `--pipeline auto` fills stages up to the design's modeled ceiling: on every target, for
//! every reciprocal method and output format that builds, no stage is slower than the budget,
//! the budget is at least the slowest operation the schedule cannot cut (so no stage is left
//! slower than the rest by itself), and a clock given by `--target-mhz` is kept. The last test
//! shows the check can fail: a budget under the ceiling leaves a stage over it.

use schlick_rtl::datapath::graph::Op;
use schlick_rtl::datapath::output::{OutputFormat, Reciprocal};
use schlick_rtl::datapath::target::Target;
use schlick_rtl::datapath::{Config, Datapath, Pipeline};
use schlick_rtl::math::reference::Form;

/// Every unit that builds at `bits` on `target` under `pipeline`.
fn units(bits: u32, target: Target, pipeline: Pipeline) -> Vec<(String, Datapath)> {
    let mut out = Vec::new();
    for r in Reciprocal::ALL {
        for o in OutputFormat::ALL {
            let config = Config::new(bits, Form::Integral)
                .unwrap()
                .scheduled(target, pipeline)
                .with_unit(r, o);
            if let Ok(dp) = Datapath::new(&config) {
                out.push((
                    format!("W{bits} {} {}/{}", target.name(), r.name(), o.name()),
                    dp,
                ));
            }
        }
    }
    out
}

/// Whether every stage fits the budget and the budget holds every operation the schedule
/// cannot cut (every one but the product tiles, which the builder cut to fit).
fn stages_fit(dp: &Datapath) -> Result<(), String> {
    let budget = dp.graph.schedule.budget().expect("a budget");
    let critical = dp.graph.schedule.critical();
    if critical > budget + 1e-3 {
        return Err(format!("a stage of {critical} over the budget {budget}"));
    }
    let slowest = (0..dp.graph.nodes.len())
        .filter(|&id| !matches!(dp.graph.nodes[id].op, Op::Mul(..)))
        .map(|id| dp.delays.delay(&dp.graph, id))
        .fold(0.0, f64::max);
    if slowest > budget + 1e-3 {
        return Err(format!(
            "an operation of {slowest} over the budget {budget}"
        ));
    }
    Ok(())
}

#[test]
fn auto_stages_reach_the_modeled_ceiling_and_never_pass_it() {
    let mut checked = 0;
    for bits in [8, 12, 16] {
        for target in Target::ALL {
            for (what, dp) in units(bits, target, Pipeline::Auto) {
                stages_fit(&dp).unwrap_or_else(|e| panic!("{what}: {e}"));
                let budget = dp.graph.schedule.budget().unwrap();
                // Aimed at, not only kept: the slowest stage is the ceiling itself.
                let critical = dp.graph.schedule.critical();
                assert!(
                    critical >= budget - 1e-3,
                    "{what}: {critical} under {budget}"
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 200, "{checked}");
}

#[test]
fn a_clock_given_is_the_budget() {
    for target in [Target::Hx8k, Target::Ecp5] {
        for (what, dp) in units(12, target, Pipeline::Clock { khz: 50_000 }) {
            let budget = dp.graph.schedule.budget().unwrap();
            let want = 20.0 - dp.delays.register;
            assert!(
                (budget - want).abs() < 1e-3,
                "{what}: {budget} against {want}"
            );
        }
    }
}

#[test]
fn a_budget_under_the_ceiling_fails_the_check() {
    // The lone multiplier's 9 ns on the UP5K (the budget auto used to have) is under the
    // W = 16 unit's 74-bit rounding adder: that stage is slower than the rest by itself.
    let config = Config::new(16, Form::Integral)
        .unwrap()
        .scheduled(Target::Up5k, Pipeline::Clock { khz: 100_000 });
    let dp = Datapath::new(&config).unwrap();
    let err = stages_fit(&dp).expect_err("a stage over 10 ns");
    assert!(err.contains("over the budget"), "{err}");
    let auto = Datapath::new(&config.clone().scheduled(Target::Up5k, Pipeline::Auto)).unwrap();
    stages_fit(&auto).unwrap();
    assert!(
        auto.latency() < dp.latency(),
        "fuller stages, fewer of them"
    );
}
