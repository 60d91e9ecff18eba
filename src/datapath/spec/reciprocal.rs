//! The reciprocal unit's specification: the seed table and its error, the Newton steps'
//! error bounds and offsets, and the choice of each method's widths for an error target.

use super::super::output::Reciprocal;
use super::approx::{TableReciprocal, choose_multipartite, choose_poly};
use super::config::{AUTO_TABLE_BITS, MAX_NEWTON_STEPS, MAX_TABLE_BITS, Overrides};
use crate::error::InputError;

/// Contents of the reciprocal table: for the interval [lo, hi) of m each entry is the code
/// nearest 2/(lo + hi), which minimizes the worst |m·y0 − 1| on the interval.
pub fn reciprocal_table(index_bits: u32, entry_frac: u32) -> Vec<u64> {
    let count = 1u64 << index_bits;
    (0..count)
        .map(|i| {
            let lo = 1.0 + i as f64 / count as f64;
            let hi = 1.0 + (i + 1) as f64 / count as f64;
            (2.0 / (lo + hi) * (entry_frac as f64).exp2()).round() as u64
        })
        .collect()
}

/// The table's worst relative error max |m·y0 − 1| over m ∈ [1, 2); the function is linear on
/// each interval, so the interval ends bound it.
pub fn table_rel_error(table: &[u64], index_bits: u32, entry_frac: u32) -> f64 {
    let count = 1u64 << index_bits;
    let scale = (-(entry_frac as f64)).exp2();
    table
        .iter()
        .enumerate()
        .map(|(i, &entry)| {
            let y = entry as f64 * scale;
            let lo = 1.0 + i as f64 / count as f64;
            let hi = 1.0 + (i + 1) as f64 / count as f64;
            (lo * y - 1.0).abs().max((hi * y - 1.0).abs())
        })
        .fold(0.0, f64::max)
}

/// Bound on the reciprocal's relative error after `steps` Newton steps at `frac` working bits:
/// each step squares the error and its two truncations add at most 3·2^−frac; truncating m adds
/// 2^−frac more.
pub(super) fn reciprocal_bound(table_error: f64, steps: u32, frac: u32) -> f64 {
    let ulp = (-(frac as f64)).exp2();
    let eps = newton_errors(table_error, frac)
        .nth(steps as usize)
        .expect("endless");
    // Two-ulp slack covers the f64 evaluation of the table error and second-order terms.
    eps + ulp + eps * ulp + 2.0 * ulp * ulp.sqrt()
}

/// ε_0, ε_1, …: bounds on |1 − m·y_k| after k Newton steps, from the table's error ε_0 with
/// ε ← ε² + 3 ulp (the model's two truncations per step).
pub(super) fn newton_errors(table_error: f64, frac: u32) -> impl Iterator<Item = f64> {
    let ulp = (-(frac as f64)).exp2();
    std::iter::successors(Some(table_error), move |eps| Some(eps * eps + 3.0 * ulp))
}

/// Offset widths of the Newton updates (see [`Spec::newton_offset_bits`]). Before step k,
/// |1 − m·y_(k−1)| ≤ ε_(k−1) ([`newton_errors`]) and truncating q_k adds less than one ulp, so
/// |2^p − Q_k| < ε_(k−1)·2^p + 1; 2^j is taken at twice that for the f64 evaluation's sake.
pub(super) fn newton_offsets(table_error: f64, steps: u32, frac: u32) -> Vec<Option<u32>> {
    newton_errors(table_error, frac)
        .take(steps as usize)
        .map(|eps| {
            let bound = 2.0 * (eps * (frac as f64).exp2() + 1.0);
            let j = bound.log2().ceil() as u32;
            // o has j + 1 bits (2 − q has frac + 2); reading o off q's low bits needs j < frac.
            (j < frac).then_some(j + 1)
        })
        .collect()
}

/// Widest table the `table` method may use alone (2^14 entries: 14 of an ECP5's 208 block
/// RAMs at 18 bits, more than an iCE40 has).
pub const MAX_TABLE_ALONE_BITS: u32 = 14;

/// The reciprocal's parameters as chosen for a method.
pub(super) struct Method {
    pub(super) table_bits: u32,
    pub(super) entry_frac: u32,
    pub(super) newton_steps: u32,
    /// Fraction bits of m (and of the Newton iterates).
    pub(super) newton_frac: u32,
    pub(super) digit_bits: u32,
    /// The multipartite or polynomial reciprocal, with its tables and bound.
    pub(super) approx: Option<TableReciprocal>,
}

impl Method {
    /// A method built from tables and arithmetic alone: m at its F bits, no seed table.
    fn approx(approx: TableReciprocal) -> Method {
        Method {
            table_bits: 0,
            entry_frac: 0,
            newton_steps: 0,
            newton_frac: approx.m_frac(),
            digit_bits: 0,
            approx: Some(approx),
        }
    }
}

/// Picks the reciprocal's widths for `method` to meet `target` (relative error).
pub(super) fn choose_method(
    method: Reciprocal,
    ov: &Overrides,
    newton_frac_base: u32,
    target: f64,
    w: u32,
    p: u32,
    m_bits: Option<u32>,
) -> Result<Method, InputError> {
    match method {
        Reciprocal::Newton => {
            let (table_bits, entry_frac, newton_steps, newton_frac) =
                choose_reciprocal(ov, newton_frac_base, target)?;
            Ok(Method {
                table_bits,
                entry_frac,
                newton_steps,
                newton_frac,
                digit_bits: 0,
                approx: None,
            })
        }
        Reciprocal::Multipartite => Ok(Method::approx(TableReciprocal::Multipartite(
            choose_multipartite(target, m_bits)?,
        ))),
        Reciprocal::Poly => Ok(Method::approx(TableReciprocal::Poly(choose_poly(
            ov.poly_degree.unwrap_or(2),
            ov.table_bits,
            target,
            m_bits,
        )?))),
        Reciprocal::Table => {
            // m needs only the index bits: its truncation picks the same interval, whose
            // worst error the table's bound already covers.
            for t in 3..=MAX_TABLE_ALONE_BITS {
                for extra in [3, 4, 5] {
                    let entry = t + extra;
                    let err = table_rel_error(&reciprocal_table(t, entry), t, entry);
                    if err * (1.0 + 1e-9) <= target {
                        return Ok(Method {
                            table_bits: t,
                            entry_frac: entry,
                            newton_steps: 0,
                            newton_frac: t,
                            digit_bits: 0,
                            approx: None,
                        });
                    }
                }
            }
            Err(InputError::new(
                "--reciprocal",
                "table",
                format!(
                    "newton or digit at W = {w} with {p} output fraction bits: a table alone \
                     would need more than 2^{MAX_TABLE_ALONE_BITS} entries"
                ),
            ))
        }
        Reciprocal::Digit => {
            let bits = (-target.log2()).ceil() as u32 + 2;
            Ok(Method {
                table_bits: 0,
                entry_frac: 0,
                newton_steps: 0,
                newton_frac: bits,
                digit_bits: bits,
                approx: None,
            })
        }
    }
}

/// Bound on the digit recurrence's relative error: the quotient truncated at `bits` fraction
/// bits (y ≥ 1/2) and m truncated at `m_frac`.
pub(super) fn digit_bound(bits: u32, m_frac: u32) -> f64 {
    (1.0 - (bits as f64)).exp2() + (-(m_frac as f64)).exp2()
}

/// Picks (table index bits, entry fraction bits, Newton steps, working fraction bits): the
/// fewest steps for which a table of at most 2^[`AUTO_TABLE_BITS`] entries meets the target;
/// within that, the base working precision before one more bit, entries of t + 3 bits before
/// t + 4, and the smallest table. (At W = 16 one step from 2^12 entries needs the extra
/// working bit.)
pub(super) fn choose_reciprocal(
    ov: &Overrides,
    newton_frac_base: u32,
    target: f64,
) -> Result<(u32, u32, u32, u32), InputError> {
    if let Some(steps) = ov.newton_steps
        && steps > MAX_NEWTON_STEPS
    {
        return Err(InputError::new(
            "--override newton_steps",
            steps,
            format!("0..={MAX_NEWTON_STEPS}"),
        ));
    }
    if let Some(t) = ov.table_bits
        && !(1..=MAX_TABLE_BITS).contains(&t)
    {
        return Err(InputError::new(
            "--override table_bits",
            t,
            format!("1..={MAX_TABLE_BITS}"),
        ));
    }
    let steps_range: Vec<u32> = match ov.newton_steps {
        Some(s) => vec![s],
        None => (1..=MAX_NEWTON_STEPS).collect(),
    };
    let table_range: Vec<u32> = match ov.table_bits {
        Some(t) => vec![t],
        None => (3..=AUTO_TABLE_BITS).collect(),
    };
    let frac_range: Vec<u32> = match ov.newton_frac {
        Some(f) => vec![f],
        None => vec![newton_frac_base, newton_frac_base + 1],
    };
    let entry_extra: &[u32] = if ov.table_entry_frac.is_some() {
        &[3]
    } else {
        &[3, 4]
    };
    let entry_of = |t: u32, extra: u32| ov.table_entry_frac.unwrap_or(t + extra);
    for &steps in &steps_range {
        for &frac in &frac_range {
            for &extra in entry_extra {
                for &t in &table_range {
                    let entry = entry_of(t, extra);
                    let table = reciprocal_table(t, entry);
                    let err = table_rel_error(&table, t, entry);
                    if reciprocal_bound(err, steps, frac) <= target {
                        return Ok((t, entry, steps, frac));
                    }
                }
            }
        }
    }
    // Overrides that cannot meet the budget are still built, for exploration; the contract
    // check will show what they cost.
    let last_t = *table_range.last().expect("non-empty");
    match (ov.newton_steps, ov.table_bits) {
        (Some(_), _) | (_, Some(_)) => Ok((
            last_t,
            entry_of(last_t, 3),
            *steps_range.last().expect("non-empty"),
            frac_range[0],
        )),
        _ => Err(InputError::new(
            "--override newton_frac",
            frac_range[0],
            "enough working bits for the reciprocal to meet the error budget",
        )),
    }
}
