//! The exact mathematics the unit is measured against: the lobe in `f64`
//! ([`reference`](mod@reference)) and the quadrature its integrals use ([`quadrature`]).

pub mod quadrature;
pub mod reference;
