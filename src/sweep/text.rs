//! The number formatting of the report tables (`report.md` and [`crate::sweep::best`]'s
//! sections).

/// A table cell: the value with `digits` decimals, or a dash when missing.
pub(super) fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("–".into(), |x| format!("{x:.digits$}"))
}

/// A table cell: the count, or a dash when missing.
pub(super) fn fmt_count(v: Option<u64>) -> String {
    v.map_or("–".into(), |x| x.to_string())
}

/// A table cell: `yes`/`no`, or a dash when unknown.
pub(super) fn fmt_fits(v: Option<bool>) -> String {
    v.map_or("–".into(), |f| if f { "yes" } else { "no" }.to_string())
}

/// a / b when both are known and b is positive.
pub(super) fn ratio(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) if b > 0.0 => Some(a / b),
        _ => None,
    }
}
