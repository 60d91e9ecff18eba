//! The datapath as one typed graph (docs/architecture.md): every operation of the unit is a
//! [`Node`] with its inputs, its output format and, where bits are dropped, its rounding. The
//! graph is built once from a [`Spec`](crate::datapath::spec::Spec)'s widths (the width rule
//! and error budget stay in [`crate::datapath`]), for one [`Variant`] of the design and one
//! clock budget:
//!
//! * the bit-accurate model ([`crate::datapath::model`]) compiles it into a plan and interprets it;
//! * the Verilog ([`crate::rtl`]) is emitted from it by one walk, one snippet per [`Op`] kind;
//! * the vectors' columns and the co-simulation's register checks are listed from its
//!   [`Schedule`].
//!
//! Values are raw unsigned codes. Every operation is defined on raw codes ([`Op`]); a node's
//! [`Format`](crate::datapath::format::Format) gives its width and where its binary point
//! sits, which is what [`Op::Round`] reads. The builder ([`build`]) aligns operands before it
//! adds them, so a node never computes anything the hardware does not.
//!
//! The children, each one job, leaf first: `ir` (the types), `builder` (adding nodes),
//! `tiling` (products and adder trees), `coef` (the coefficient's product), `reciprocal`
//! (y ≈ 1/m), `float_output` (the float word), `unit` (the unit's quantities in order:
//! [`build`]) and [`schedule`] (the stages).

mod builder;
mod coef;
mod float_output;
mod ir;
mod reciprocal;
pub mod schedule;
mod tiling;
mod unit;

pub use crate::datapath::spec::Pipeline;
pub use builder::Builder;
pub use ir::{CoefSource, Graph, Node, NodeId, Op, Port, RoundMode, Variant};
pub use schedule::{DelayModel, Schedule};
pub use tiling::THIN_TILE_BITS;
pub use unit::{build, build_reciprocal, build_untiled};
