//! The integration tests, in one binary: one build and one link instead of one per file, and
//! the test harness runs the tests of every file side by side (`cargo test --release --test
//! suite <file>::` runs one file's tests).

mod cli;
mod cli_io;
mod common;
mod compare;
mod contract_exhaustive;
mod cosim_ghdl;
mod cosim_icarus;
mod cosim_verilator;
mod energy_check;
mod fair_ratios;
mod farm;
mod float_baselines;
mod formats;
mod hard_cases;
mod interrupt;
mod kit;
mod kit_exit;
mod layering;
mod model_paths;
mod netlist_cosim;
mod newton_offsets;
mod plots;
mod pnr_seeds;
mod properties;
mod readme_tour;
mod reference_math;
mod robust_paths;
mod robust_vectors;
mod robustness;
mod rtl_cli;
mod rtl_lint;
mod scene_parse;
mod scene_render;
mod scene_rtl;
mod schedule_ceiling;
mod slurm;
mod specialize_synth;
mod sweep_outputs;
mod synth_flow;
mod table_reciprocals;
mod targets;
mod unit_choices;
