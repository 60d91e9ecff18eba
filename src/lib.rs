//! schlick-rtl: a bit-accurate fixed-point model of the normalized modified Schlick specular
//! lobe, its reference mathematics and contract checks, the Verilog generated from the same
//! datapath description, its co-simulation, the width sweep and the scenes.
//!
//! Layout, each layer using only those before it:
//! * [`math`]: exact f64 mathematics ([`math::reference`], [`math::quadrature`]);
//! * [`datapath`]: the core, leaf first — formats and signals, the specification (width
//!   rule, error budget, table), the operation graph and its scheduler, the compiled
//!   bit-accurate model, and the design that ties them together;
//! * [`rtl`]: the Verilog generated from the graph;
//! * [`verify`]: what the unit must guarantee and its proof ([`verify::contract`],
//!   [`verify::energy`], [`verify::vectors`], [`verify::cosim`], [`verify::kit`]);
//! * [`eda`]: targets, synthesis and place-and-route flows, tool lookup and versions, and
//!   the process groups the tools run in ([`eda::target`], [`eda::synth`], [`eda::tools`],
//!   [`eda::interrupt`]);
//! * [`sweep`]: the width sweep and its cost, with the naive baselines
//!   ([`sweep::baselines`], [`sweep::baseline_sim`]) and the plots ([`sweep::plots`]);
//! * [`scene`]: pictures; [`compare`](mod@compare) measures the lobe against Phong, Schlick
//!   and Gauss;
//! * `cli`: thin commands over the above; [`error`], [`fsutil`] and [`formats`] (the public
//!   formats' versions and schemas) are shared by all.

#![warn(missing_docs)]

pub mod cli;
pub mod compare;
pub mod datapath;
pub mod eda;
pub mod error;
pub mod formats;
pub mod fsutil;
pub mod math;
pub mod rtl;
pub mod scene;
pub mod sweep;
pub mod verify;
