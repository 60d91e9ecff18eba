//! Fmax as a distribution over placement seeds: `synth --json` lists each seed's Fmax beside
//! the median, min and max (a real place and route of the lone multiplier, W = 6 on the HX8K); the sweep's cache
//! serves a result only to a run with the same seeds; and a cached report from which a seed
//! was removed is reported in its row, not averaged over the seeds that remain. Skipped,
//! with a message, without Yosys and nextpnr-ice40.

use crate::common;

use common::{bin, skip_without};
use schlick_rtl::sweep::baselines::Baseline;
use schlick_rtl::sweep::{self, DesignKind, SweepOptions};
use serde_json::Value;

#[test]
fn synth_json_lists_each_seed_and_their_median() {
    if skip_without(&["yosys", "nextpnr-ice40"], "the two-seed place and route") {
        return;
    }
    let out = bin()
        .args([
            "synth",
            "--design",
            "multiplier",
            "--bits",
            "6",
            "--target",
            "hx8k",
            "--pnr-seeds",
            "2",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["seeds"], serde_json::json!([1, 2]), "{v}");
    let runs = v["seed_timings"].as_array().unwrap();
    assert_eq!(runs.len(), 2, "{v}");
    let mut each = Vec::new();
    for (run, seed) in runs.iter().zip([1, 2]) {
        assert_eq!(run["seed"], seed, "{run}");
        assert_eq!(run["fits"], true, "{run}");
        let f = run["fmax_mhz"].as_f64().unwrap_or_else(|| panic!("{run}"));
        assert!(f > 5.0, "{run}");
        each.push(f);
    }
    let (lo, mid, hi) = (
        v["fmax_min_mhz"].as_f64().unwrap(),
        v["fmax_mhz"].as_f64().unwrap(),
        v["fmax_max_mhz"].as_f64().unwrap(),
    );
    assert!(lo <= mid && mid <= hi, "{lo} {mid} {hi}");
    assert_eq!(lo, each[0].min(each[1]));
    assert_eq!(hi, each[0].max(each[1]));
    assert!((mid - (each[0] + each[1]) / 2.0).abs() < 1e-9, "{v}");
    // Latency in ns follows the median.
    let cycles = v["latency_cycles"].as_f64().unwrap();
    assert!((v["latency_ns"].as_f64().unwrap() - cycles * 1000.0 / mid).abs() < 1e-6);
    assert!(v["note"].as_str().unwrap().is_empty(), "{v}");
}

/// A sweep of the lone multiplier at W = 6 on the HX8K with `seeds` placement seeds.
fn multiplier_sweep(out: &std::path::Path, seeds: u32) -> SweepOptions {
    let mut o = SweepOptions::new(vec![6], out);
    o.synth = true;
    o.designs = vec![DesignKind::Baseline(Baseline::Multiplier)];
    o.progress = false;
    o.sim_cycles = 1000;
    o.pnr_seeds = seeds;
    o
}

#[test]
fn the_cache_serves_only_the_same_seeds_and_names_a_missing_one() {
    if skip_without(&["yosys", "nextpnr-ice40"], "the seeds' cache keys") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let one = sweep::run(&multiplier_sweep(dir.path(), 1)).unwrap();
    assert_eq!(one.rows.len(), 1);
    let r = &one.rows[0];
    assert_eq!(
        r.fmax_seeds.as_deref().map(|s| s.split(' ').count()),
        Some(1)
    );
    assert_eq!(r.fmax_mhz, r.fmax_min_mhz, "{r:?}");
    // Two seeds: the placement is not served from the one-seed entry.
    let two = sweep::run(&multiplier_sweep(dir.path(), 2)).unwrap();
    let r = &two.rows[0];
    assert!(
        !two.from_cache[0],
        "a run with other seeds is measured again"
    );
    let seeds: Vec<&str> = r.fmax_seeds.as_deref().unwrap().split(' ').collect();
    assert!(seeds.len() == 2 && seeds[0].starts_with("1:") && seeds[1].starts_with("2:"));
    let (lo, mid, hi) = (
        r.fmax_min_mhz.unwrap(),
        r.fmax_mhz.unwrap(),
        r.fmax_max_mhz.unwrap(),
    );
    assert!(lo <= mid && mid <= hi, "{r:?}");
    // The same seeds again: all from the cache.
    let again = sweep::run(&multiplier_sweep(dir.path(), 2)).unwrap();
    assert_eq!(again.computed, 0);
    assert_eq!(again.rows[0].fmax_mhz, r.fmax_mhz);
    // Seed 2 removed from the two-seed entry: the row says so and gives no Fmax, rather
    // than the median of seed 1 alone.
    let cache = dir.path().join("cache");
    let mut corrupted = 0;
    for e in std::fs::read_dir(&cache).unwrap().flatten() {
        let path = e.path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if !name.starts_with("cost-multiplier-w6-hx8k-") {
            continue;
        }
        let mut v: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let seeds = v["synth"]["timing"]["seeds"].as_array_mut().unwrap();
        if seeds.len() == 2 {
            seeds.remove(1);
            std::fs::write(&path, serde_json::to_vec_pretty(&v).unwrap()).unwrap();
            corrupted += 1;
        }
    }
    assert_eq!(corrupted, 1, "one two-seed entry in {}", cache.display());
    let read = sweep::run(&multiplier_sweep(dir.path(), 2)).unwrap();
    let r = &read.rows[0];
    assert!(read.from_cache[0]);
    assert!(r.fmax_mhz.is_none() && r.fmax_min_mhz.is_none(), "{r:?}");
    assert_eq!(r.fits, Some(false), "{r:?}");
    assert!(r.note.contains("seed 2: not run"), "{}", r.note);
}
