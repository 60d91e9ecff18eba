//! The synthesis flow on small designs, where the tools are installed (`make test` installs
//! them): Yosys cell counts, nextpnr Fmax inside the registered-I/O wrapper, Verilator
//! throughput, and a sweep with `--synth` end to end at W = 6. Skipped, with a message, when
//! Yosys is missing.

use crate::common;

use schlick_rtl::datapath::{Config, Datapath};
use schlick_rtl::eda::synth::{self, SynthOptions};
use schlick_rtl::eda::tools;
use schlick_rtl::math::reference::Form;
use schlick_rtl::sweep::baselines::{self, Baseline};
use schlick_rtl::sweep::{self, DesignKind, SweepOptions};
use std::time::Duration;

fn tools_or_skip() -> Option<tools::Tools> {
    if common::skip_without(&["yosys"], "synthesis tests") {
        return None;
    }
    Some(tools::tools())
}

#[test]
fn lone_multiplier_is_synthesized_placed_and_simulated() {
    let Some(tools) = tools_or_skip() else { return };
    let dp = Datapath::new(&Config::new(6, Form::Integral).unwrap()).unwrap();
    let design = baselines::design(&dp, Baseline::Multiplier);
    let dir = tempfile::tempdir().unwrap();
    // One placement seed: the seeds' spread is tests/suite/pnr_seeds.rs's subject.
    let one_seed = SynthOptions {
        pnr_seeds: 1,
        ..SynthOptions::default()
    };
    let report = synth::synthesize(&design, &dir.path().join("s"), &one_seed).unwrap();
    // A registered 6x6 multiplier: 12 input and 12 product flip-flops, some LUTs.
    assert_eq!(report.unit.ffs, 24, "{report:?}");
    assert!(report.unit.luts > 10);
    assert!(
        report.total.ffs > report.unit.ffs,
        "the wrapper registers the ports"
    );
    if tools.nextpnr {
        let t = report.timing.expect("nextpnr ran");
        assert!(t.fits, "{t:?}");
        assert!(t.fmax_mhz.unwrap() > 0.0);
        assert_eq!(t.seeds.len(), 1);
        assert_eq!(
            t.seeds[0].fmax_mhz, t.fmax_mhz,
            "one seed: its Fmax is the median"
        );
    }
    if tools.verilator {
        let ports = synth::ports(&design, &dir.path().join("p")).unwrap();
        assert_eq!(ports.len(), 4);
        let sim = synth::verilator_bench(
            &design,
            &ports,
            &dir.path().join("v"),
            5000,
            Duration::from_secs(600),
        )
        .unwrap();
        assert_eq!(sim.cycles, 5000);
        assert!(sim.vectors_per_second > 0.0);
    }
}

#[test]
fn a_design_too_big_for_the_hx8k_is_reported_not_failed() {
    let Some(tools) = tools_or_skip() else { return };
    if !tools.nextpnr {
        return;
    }
    // A 9000-stage shift register: more flip-flops than the HX8K's 7680 logic cells, yet
    // quick to synthesize.
    let text = "module big (input wire clk, input wire a, output wire p);\n\
                reg [8999:0] r;\nalways @(posedge clk) r <= {r[8998:0], a};\nassign p = r[8999];\nendmodule\n";
    let design = synth::Design {
        top: "big".into(),
        files: vec![("big.v".into(), text.into())],
    };
    let dir = tempfile::tempdir().unwrap();
    let report = synth::synthesize(&design, dir.path(), &SynthOptions::default()).unwrap();
    let t = report.timing.unwrap();
    assert!(!t.fits);
    assert!(t.fmax_mhz.is_none());
    assert!(t.note.contains("does not fit"), "{}", t.note);
}

#[test]
fn sweep_with_synthesis_end_to_end() {
    let Some(tools) = tools_or_skip() else { return };
    let dir = tempfile::tempdir().unwrap();
    let mut o = SweepOptions::new(vec![6], dir.path());
    o.synth = true;
    o.jobs = 2;
    // The generated unit and the multiplier (the naive designs take minutes even at W = 6);
    // the unit is only synthesized, the multiplier placed and routed too is covered above.
    o.designs = vec![DesignKind::Unit, DesignKind::Baseline(Baseline::Multiplier)];
    o.place_and_route = false;
    o.progress = false;
    o.sim_cycles = 5000;
    let summary = sweep::run(&o).unwrap();
    assert_eq!(summary.rows.len(), 2);
    for r in &summary.rows {
        assert!(r.luts.unwrap() > 0, "{r:?}");
        assert!(r.ffs.unwrap() > 0, "{r:?}");
        assert!(r.fmax_mhz.is_none() && r.note.contains("no place and route"));
        if tools.verilator {
            assert!(r.vectors_per_s.unwrap() > 0.0, "{r:?}");
        }
    }
    for f in ["sweep.csv", "sweep.json", "report.md"] {
        assert!(dir.path().join(f).exists());
    }
    if schlick_rtl::sweep::plots::ensure_font().is_ok() {
        for f in [
            "area-hx8k.png",
            "area-hx8k.svg",
            "pareto-hx8k.png",
            "pareto-hx8k.svg",
        ] {
            assert!(dir.path().join(f).exists(), "{f}");
        }
    }
    // Resuming: nothing is synthesized again.
    let again = sweep::run(&o).unwrap();
    assert_eq!(again.computed, 0);
    assert!(again.from_cache.iter().all(|&c| c));
}
