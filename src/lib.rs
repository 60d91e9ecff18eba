//! schlick-rtl: a bit-accurate fixed-point model of the normalized modified Schlick specular
//! lobe, its reference mathematics and contract checks, the Verilog generated from the same
//! datapath description, its co-simulation, the width sweep and the scenes.
//!
//! Layout: [`reference`](mod@reference) (exact f64 math) → [`datapath`] (the one description of stages,
//! formats, widths, table and latency) → [`model`] (bit-accurate evaluation) → [`energy`] and
//! [`contract`] (what the unit must guarantee) → [`rtl`], [`vectors`], [`cosim`] (hardware and
//! its proof) → [`synth`], [`baselines`], [`sweep`], [`plots`] (cost) → [`scene`] (pictures)
//! → `cli` (thin). Beside them, [`compare`](mod@compare) measures the lobe against Phong,
//! Schlick and Gauss.

#![warn(missing_docs)]

pub mod baseline_sim;
pub mod baselines;
pub mod cli;
pub mod compare;
pub mod contract;
pub mod cosim;
pub mod datapath;
pub mod energy;
pub mod error;
pub mod fsutil;
pub mod graph;
pub mod interrupt;
pub mod kit;
pub mod model;
pub mod plots;
pub mod quadrature;
pub mod reference;
pub mod rtl;
pub mod scene;
pub mod sweep;
pub mod synth;
pub mod target;
pub mod vectors;
