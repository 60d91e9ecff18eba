//! The coefficient's product: coef·x with the coefficient from the variant's source (the
//! `coef_in` port, a constant, or no multiplier at all).

use super::builder::Builder;
use super::ir::{CoefSource, NodeId, Op, Port, Variant};
use crate::datapath::spec::Spec;

/// coef·x, exact, with the coefficient from the variant's source (x itself when there is no
/// coefficient multiplier).
pub(super) fn times_coef(
    b: &mut Builder,
    dp: &Spec,
    variant: Variant,
    x: NodeId,
    name: &str,
    note: &str,
) -> NodeId {
    let coef = match variant.coef {
        CoefSource::One => return x,
        CoefSource::Constant(raw) => b.konst("coef_const", raw as u128, dp.coef),
        CoefSource::Port => b.push("coef", Op::Input(Port::Coef), dp.coef, "input coef"),
    };
    let format = dp.coef.product(b.format(x));
    b.mul(name, coef, x, format, note)
}
