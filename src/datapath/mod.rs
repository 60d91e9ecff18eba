//! The core: one description of the datapath, leaf first.
//!
//! * [`format`]: fixed-point formats and the named signals (the leaf);
//! * [`target`]: the devices by name (what a device *is* lives in [`crate::eda::target`]);
//! * [`output`]: output formats, float layouts and reciprocal methods as configuration;
//! * [`spec`]: the width rule, the error budget and the reciprocal table — a pure
//!   specification, with no graph, no plan and no device knowledge;
//! * [`graph`]: the typed operation graph built from a spec, and its scheduler, which reads a
//!   device's delays as data ([`graph::DelayModel`]);
//! * [`model`]: the graph compiled and evaluated bit for bit;
//! * [`design`]: spec + variant + schedule + graph + compiled model + hash ([`Datapath`]).
//!
//! Each module uses only those listed before it (`tests/suite/layering.rs` keeps it so).

pub mod design;
pub mod format;
pub mod graph;
pub mod model;
pub mod output;
pub mod spec;
pub mod target;

pub use design::{Datapath, evaluate, hex_prefix, short_hex};
pub use format::{Format, Signal, binade, pow2};
pub use spec::*;
