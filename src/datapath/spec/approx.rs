//! The table-and-arithmetic reciprocals of the literature (docs/math.md §8): a multipartite
//! table (de Dinechin & Tisserand: a table of initial values plus offset tables, summed) and
//! piecewise polynomials of degree 1 or 2 in Horner form (coefficients from one table indexed
//! by m's top bits). Each is chosen here for a relative error target, its tables filled and its
//! error bounded; the bound is a proof over the continuous input (every segment's extremes
//! found in closed form, every rounding of the evaluation bounded), and the contract check
//! verifies the outputs it implies.
//!
//! Both read m ∈ [1, 2) with F fraction bits as x = m − 1 (its fraction bits) and give
//! y ≈ 1/m in UQ1.Fy (y can reach 1 at m = 1).

use crate::datapath::format::Format;
use crate::error::InputError;
use serde::{Deserialize, Serialize};

/// Widest operand of the polynomial's products that still fits the common 18×18 DSP tile
/// (ECP5, Gowin, Nexus): the search prefers the smallest table whose products fit it.
pub const POLY_TILE_BITS: u32 = 18;
/// How many index bits more than the smallest table the polynomial may take to fit its products
/// into the 18×18 tile (a table up to 4× larger, instead of a second DSP tile per product).
pub const POLY_TILE_EXTRA_BITS: u32 = 2;
/// Widest index of the polynomial's coefficient table.
pub const MAX_POLY_INDEX_BITS: u32 = 12;
/// Widest index of the multipartite table of initial values (and of an offset table).
pub const MAX_MULTIPARTITE_INDEX_BITS: u32 = 16;

/// A piecewise polynomial reciprocal. On segment i of m (its top k fraction bits), with
/// τ ∈ [0, 1) the rest of m's fraction: y = c0 − τ·2^−k·(C1 − C2·τ'·2^−k) (degree 2, τ' the
/// top bits of τ) or y = c0 − τ·2^−k·C1 (degree 1), each product truncated.
#[derive(Clone, Debug, PartialEq, Serialize, schemars::JsonSchema, Deserialize)]
pub struct PolyReciprocal {
    /// Degree, 1 or 2.
    pub degree: u32,
    /// k: index bits (2^k segments).
    pub index_bits: u32,
    /// Bits of τ (m's fraction bits below the index).
    pub tau_bits: u32,
    /// Bits of τ' read by the degree-2 term (0 for degree 1).
    pub tau2_bits: u32,
    /// c0's format: y's (UQ1.Fy).
    pub c0: Format,
    /// C1 = slope·2^k: UQi.F1; for degree 2 also the format of s1 = C1 − C2·τ'·2^−k.
    pub c1: Format,
    /// C2 = curvature·2^2k (degree 2; UQ0.0 for degree 1).
    pub c2: Format,
    /// The table: c0 | C1 << w(c0) | C2 << (w(c0) + w(C1)) per segment.
    pub entries: Vec<u64>,
    /// The bound on |m·y − 1| over every m the segment's codes stand for.
    pub bound: f64,
}

impl PolyReciprocal {
    /// Bits of one packed table entry.
    pub fn entry_bits(&self) -> u32 {
        self.c0.width() + self.c1.width() + self.c2.width()
    }
}

/// One offset table of a multipartite reciprocal: indexed by C (the top γ bits of x) and B
/// (β bits of x from bit `b_lo`), holding round(s(C)·B·2^(b_lo − F)) at y's fraction bits.
#[derive(Clone, Debug, PartialEq, Serialize, schemars::JsonSchema, Deserialize)]
pub struct OffsetTable {
    /// γ: the top bits of x that pick the slope.
    pub c_bits: u32,
    /// β: the bits of x the offset is linear in.
    pub b_bits: u32,
    /// The lowest of B's bits within x's F bits.
    pub b_lo: u32,
    /// Entries at index C·2^β + B (y's fraction bits).
    pub entries: Vec<u64>,
    /// Bits of the widest entry.
    pub entry_bits: u32,
}

/// A multipartite reciprocal: y = TIV(A) − Σ TO_i(C_i, B_i), with A the top α bits of x.
#[derive(Clone, Debug, PartialEq, Serialize, schemars::JsonSchema, Deserialize)]
pub struct MultipartiteReciprocal {
    /// α: index bits of the table of initial values.
    pub tiv_bits: u32,
    /// The table of initial values, in y's format.
    pub tiv: Vec<u64>,
    /// y's format (UQ1.Fy); the offsets are at its fraction bits.
    pub y: Format,
    /// The offset tables, most significant B first.
    pub offsets: Vec<OffsetTable>,
    /// The bound on |m·y − 1| over every m the codes stand for.
    pub bound: f64,
}

/// A table-and-arithmetic reciprocal.
#[derive(Clone, Debug, PartialEq, Serialize, schemars::JsonSchema, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TableReciprocal {
    /// Piecewise polynomial.
    Poly(PolyReciprocal),
    /// Multipartite table.
    Multipartite(MultipartiteReciprocal),
}

impl TableReciprocal {
    /// y's format.
    pub fn y(&self) -> Format {
        match self {
            TableReciprocal::Poly(p) => p.c0,
            TableReciprocal::Multipartite(t) => t.y,
        }
    }

    /// F: the fraction bits of m it reads.
    pub fn m_frac(&self) -> u32 {
        match self {
            TableReciprocal::Poly(p) => p.index_bits + p.tau_bits,
            TableReciprocal::Multipartite(t) => {
                t.tiv_bits + t.offsets.iter().map(|o| o.b_bits).sum::<u32>()
            }
        }
    }

    /// The proven bound on |m·y − 1| (m's truncation to its F bits included).
    pub fn bound(&self) -> f64 {
        match self {
            TableReciprocal::Poly(p) => p.bound,
            TableReciprocal::Multipartite(t) => t.bound,
        }
    }

    /// Every table as (name, index bits, entries, entry bits).
    pub fn tables(&self) -> Vec<(String, u32, usize, u32)> {
        match self {
            TableReciprocal::Poly(p) => vec![(
                "coeffs".into(),
                p.index_bits,
                p.entries.len(),
                p.entry_bits(),
            )],
            TableReciprocal::Multipartite(t) => {
                let mut list = vec![("tiv".into(), t.tiv_bits, t.tiv.len(), t.y.width())];
                for (i, o) in t.offsets.iter().enumerate() {
                    list.push((
                        format!("to{}", i + 1),
                        o.c_bits + o.b_bits,
                        o.entries.len(),
                        o.entry_bits,
                    ));
                }
                list
            }
        }
    }

    /// Total table bits.
    pub fn table_bits_total(&self) -> u64 {
        self.tables()
            .iter()
            .map(|(_, _, n, w)| *n as u64 * u64::from(*w))
            .sum()
    }

    /// One line for headers and reports.
    pub fn describe(&self) -> String {
        match self {
            TableReciprocal::Poly(p) => format!(
                "piecewise polynomial of degree {}, {} segments (coefficients {} | {} | {}), y {}",
                p.degree,
                p.entries.len(),
                p.c0.notation(),
                p.c1.notation(),
                p.c2.notation(),
                p.c0.notation()
            ),
            TableReciprocal::Multipartite(t) => format!(
                "multipartite table: {}-entry TIV and {} offset table(s) of {} entries, y {}",
                t.tiv.len(),
                t.offsets.len(),
                t.offsets
                    .iter()
                    .map(|o| o.entries.len().to_string())
                    .collect::<Vec<_>>()
                    .join("+"),
                t.y.notation()
            ),
        }
    }
}

/// Bits of a value's raw code: the smallest w with max < 2^w (at least 1).
fn bits_for(max: u64) -> u32 {
    (64 - max.leading_zeros()).max(1)
}

/// −log2 of the target, rounded up: the bits of precision asked for.
fn target_bits(target: f64) -> u32 {
    (-target.log2()).ceil().max(1.0) as u32
}

/// Extremes of the polynomial a0 + a1·t + a2·t² + a3·t³ on [0, 1]: (min, max).
fn cubic_extremes(a: [f64; 4]) -> (f64, f64) {
    let value = |t: f64| a[0] + t * (a[1] + t * (a[2] + t * a[3]));
    let mut points = vec![0.0, 1.0];
    // Roots of the derivative a1 + 2·a2·t + 3·a3·t².
    let (qa, qb, qc) = (3.0 * a[3], 2.0 * a[2], a[1]);
    if qa.abs() > 1e-300 {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let root = disc.sqrt();
            points.push((-qb + root) / (2.0 * qa));
            points.push((-qb - root) / (2.0 * qa));
        }
    } else if qb.abs() > 1e-300 {
        points.push(-qc / qb);
    }
    points
        .into_iter()
        .filter(|t| (0.0..=1.0).contains(t))
        .map(value)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        })
}

/// The polynomial of degree `degree` in τ ∈ [0, 1] interpolating 1/(m0 + h·τ) at the Chebyshev
/// nodes (near-minimax): (a0, a1, a2).
fn chebyshev_fit(m0: f64, h: f64, degree: u32) -> [f64; 3] {
    let count = degree as usize + 1;
    let nodes: Vec<f64> = (0..count)
        .map(|j| {
            let angle = std::f64::consts::PI * (2 * j + 1) as f64 / (2 * count) as f64;
            0.5 * (1.0 - angle.cos())
        })
        .collect();
    let values: Vec<f64> = nodes.iter().map(|t| 1.0 / (m0 + h * t)).collect();
    // Newton's divided differences, then expanded into powers of τ.
    let mut diff = values.clone();
    for level in 1..count {
        for i in (level..count).rev() {
            diff[i] = (diff[i] - diff[i - 1]) / (nodes[i] - nodes[i - level]);
        }
    }
    let mut coef = [0.0; 3];
    // p(τ) = d0 + d1(τ − t0) + d2(τ − t0)(τ − t1)
    coef[0] = diff[0];
    if count > 1 {
        coef[0] -= diff[1] * nodes[0];
        coef[1] += diff[1];
    }
    if count > 2 {
        coef[0] += diff[2] * nodes[0] * nodes[1];
        coef[1] -= diff[2] * (nodes[0] + nodes[1]);
        coef[2] += diff[2];
    }
    coef
}

/// The widths of a polynomial candidate: index bits k, guard bits g over the target's bits.
struct PolyShape {
    /// Whether m is exact at its F bits (the reciprocal alone) rather than truncated to them.
    m_exact: bool,
    degree: u32,
    k: u32,
    f: u32,
    fy: u32,
    f1: u32,
    f2: u32,
    t2: u32,
}

impl PolyShape {
    fn new(degree: u32, k: u32, bits: u32, g: u32, m_bits: Option<u32>) -> Option<PolyShape> {
        let f = m_bits.unwrap_or(bits + g);
        // Degree 2 needs C2 and τ' of at least one bit: 2k ≤ the precision.
        if f <= k || (degree == 2 && bits + g < 2 * k) {
            return None;
        }
        let fy = bits + g + 1;
        let f1 = (bits + g + 2).checked_sub(k)?.max(1);
        let (f2, t2) = if degree == 2 {
            (bits + g + 1 - 2 * k, (bits + g + 2 - 2 * k).min(f - k))
        } else {
            (0, 0)
        };
        Some(PolyShape {
            m_exact: m_bits.is_some(),
            degree,
            k,
            f,
            fy,
            f1,
            f2,
            t2,
        })
    }
}

/// Fits, quantizes and bounds one candidate; `None` when an entry does not fit 64 bits.
fn poly_candidate(s: &PolyShape) -> Option<(PolyReciprocal, u32)> {
    let segments = 1u64 << s.k;
    let h = (-(s.k as f64)).exp2();
    let tau_bits = s.f - s.k;
    let scale = |bits: u32| (bits as f64).exp2();
    let mut raw = Vec::with_capacity(segments as usize);
    for i in 0..segments {
        let m0 = 1.0 + i as f64 * h;
        let a = chebyshev_fit(m0, h, s.degree);
        let c1 = (-a[1] / h * scale(s.f1)).round().max(0.0) as u64;
        let c2 = if s.degree == 2 {
            (a[2] / (h * h) * scale(s.f2)).round().max(0.0) as u64
        } else {
            0
        };
        raw.push((m0, a[0], c1, c2));
    }
    let c1_max = raw.iter().map(|r| r.2).max().unwrap_or(0);
    let c2_max = raw.iter().map(|r| r.3).max().unwrap_or(0);
    let c1_format = Format::new(bits_for(c1_max).saturating_sub(s.f1), s.f1);
    let c2_format = if s.degree == 2 {
        Format::new(bits_for(c2_max).saturating_sub(s.f2), s.f2)
    } else {
        Format::new(0, 0)
    };
    let c0_format = Format::new(1, s.fy);
    if c0_format.width() + c1_format.width() + c2_format.width() > 64 {
        return None;
    }
    let ulp_y = (-(s.fy as f64)).exp2();
    // m's truncation to F bits moves m by less than 2^−F (none when m is exact).
    let ulp_f = if s.m_exact {
        0.0
    } else {
        (-(s.f as f64)).exp2()
    };
    let mut entries = Vec::with_capacity(segments as usize);
    let mut bound: f64 = 0.0;
    for &(m0, a0, c1, c2) in &raw {
        let c1v = c1 as f64 / scale(s.f1);
        let c2v = c2 as f64 / scale(s.f2);
        // The evaluation's deviation y − P(τ) lies in (−e_lo, e_hi]: truncating τ' and C2·τ'
        // raise s1, truncating the last product raises y.
        let e_lo = if s.degree == 2 {
            h * (c2v * h * (-(s.t2 as f64)).exp2() + (-(s.f1 as f64)).exp2())
        } else {
            0.0
        };
        let e_hi = ulp_y;
        // r(τ) = m(τ)·P(τ) − 1 with P(τ) = c0 − C1·h·τ + C2·h²·τ², m(τ) = m0 + h·τ.
        let rel = |c0: f64| {
            [
                m0 * c0 - 1.0,
                h * c0 - m0 * c1v * h,
                m0 * c2v * h * h - c1v * h * h,
                c2v * h * h * h,
            ]
        };
        let m_max = m0 + h;
        let span = |c0: f64| {
            let (lo, hi) = cubic_extremes(rel(c0));
            // y ≤ 1 + 2^−8 (c0 of the first segment) multiplies m's truncation.
            (lo - m_max * e_lo, hi + m_max * e_hi + ulp_f * 1.004)
        };
        let (lo, hi) = span(a0);
        let centred = a0 - 0.5 * (lo + hi) / (m0 + 0.5 * h);
        let c0 = (centred * scale(s.fy)).round() as u64;
        if c0 >= 1u64 << c0_format.width() {
            return None;
        }
        let (lo, hi) = span(c0 as f64 / scale(s.fy));
        bound = bound.max(lo.abs()).max(hi.abs());
        entries.push(c0 | c1 << c0_format.width() | c2 << (c0_format.width() + c1_format.width()));
    }
    // Two ulps of f64 slack on the closed-form extremes.
    bound += 4.0 * f64::EPSILON;
    // The widest product operand: τ against C1 (degree 1) or s1 (degree 2).
    let widest = tau_bits.max(c1_format.width());
    Some((
        PolyReciprocal {
            degree: s.degree,
            index_bits: s.k,
            tau_bits,
            tau2_bits: s.t2,
            c0: c0_format,
            c1: c1_format,
            c2: c2_format,
            entries,
            bound,
        },
        widest,
    ))
}

/// Picks a piecewise polynomial for `target`: the smallest table that meets it, or one with up
/// to [`POLY_TILE_EXTRA_BITS`] more index bits if that makes its products fit the 18×18 tile
/// ([`POLY_TILE_BITS`]); within a table size, the fewest guard bits. `index_bits` fixes k.
pub fn choose_poly(
    degree: u32,
    index_bits: Option<u32>,
    target: f64,
    m_bits: Option<u32>,
) -> Result<PolyReciprocal, InputError> {
    let bits = target_bits(target);
    let ks: Vec<u32> = match index_bits {
        Some(k) => vec![k],
        None => (1..=MAX_POLY_INDEX_BITS).collect(),
    };
    let mut first: Option<PolyReciprocal> = None;
    for &k in &ks {
        if first
            .as_ref()
            .is_some_and(|p| k > p.index_bits + POLY_TILE_EXTRA_BITS)
        {
            break;
        }
        let passing = (1..=4).find_map(|g| {
            let shape = PolyShape::new(degree, k, bits, g, m_bits)?;
            poly_candidate(&shape).filter(|(poly, _)| poly.bound <= target)
        });
        if let Some((poly, widest)) = passing {
            if widest <= POLY_TILE_BITS {
                return Ok(poly);
            }
            first.get_or_insert(poly);
        }
    }
    first.ok_or_else(|| {
        InputError::new(
            "--reciprocal",
            "poly",
            format!(
                "newton, table or digit: a degree-{degree} polynomial needs more than \
                 2^{MAX_POLY_INDEX_BITS} segments for a relative error of 2^-{bits}"
            ),
        )
    })
}

/// The slope of 1/m used across [lo, hi): the secant's, 1/(lo·hi).
fn secant_slope(lo: f64, hi: f64) -> f64 {
    1.0 / (lo * hi)
}

/// The spread of 1/(mA + Σ b_i) + Σ s_i·b_i over the box b_i ∈ [0, bmax_i]: (min, max). The
/// function is convex, so its maximum is at a vertex, and its minimum fills the b_i of the
/// smallest slopes first until 1/(mA + δ)² meets the next slope.
fn offset_spread(m_a: f64, slopes: &[(f64, f64)]) -> (f64, f64) {
    let phi = |b: &[f64]| {
        let delta: f64 = b.iter().sum();
        1.0 / (m_a + delta) + slopes.iter().zip(b).map(|((s, _), x)| s * x).sum::<f64>()
    };
    let count = slopes.len();
    let mut max = f64::NEG_INFINITY;
    for mask in 0..1u32 << count {
        let b: Vec<f64> = (0..count)
            .map(|i| if mask >> i & 1 == 1 { slopes[i].1 } else { 0.0 })
            .collect();
        max = max.max(phi(&b));
    }
    let mut order: Vec<usize> = (0..count).collect();
    order.sort_by(|&i, &j| slopes[i].0.total_cmp(&slopes[j].0));
    let mut b = vec![0.0; count];
    let mut delta = 0.0;
    for i in order {
        let (s, bmax) = slopes[i];
        let full = m_a + delta + bmax;
        if s < 1.0 / (full * full) {
            b[i] = bmax;
            delta += bmax;
        } else {
            b[i] = (1.0 / s.sqrt() - m_a - delta).clamp(0.0, bmax);
            break;
        }
    }
    (phi(&b), max)
}

/// The widths of a multipartite candidate.
struct MultipartiteShape {
    /// Whether m is exact at its F bits.
    m_exact: bool,
    f: u32,
    fy: u32,
    alpha: u32,
    /// (γ, β, b_lo) per offset table.
    tables: Vec<(u32, u32, u32)>,
}

/// Fills and bounds one candidate.
fn multipartite_candidate(s: &MultipartiteShape) -> MultipartiteReciprocal {
    let scale_y = (s.fy as f64).exp2();
    let x_ulp = (-(s.f as f64)).exp2();
    let seg = (-(s.alpha as f64)).exp2();
    let slope_of = |c_bits: u32, c: u64| {
        let lo = 1.0 + c as f64 * (-(c_bits as f64)).exp2();
        secant_slope(lo, lo + (-(c_bits as f64)).exp2())
    };
    let offsets: Vec<OffsetTable> = s
        .tables
        .iter()
        .map(|&(gamma, beta, b_lo)| {
            let entries: Vec<u64> = (0..1u64 << (gamma + beta))
                .map(|index| {
                    let (c, b) = (index >> beta, index & ((1 << beta) - 1));
                    let value = slope_of(gamma, c) * b as f64 * (b_lo as f64).exp2() * x_ulp;
                    (value * scale_y).round() as u64
                })
                .collect();
            let entry_bits = bits_for(entries.iter().copied().max().unwrap_or(0));
            OffsetTable {
                c_bits: gamma,
                b_bits: beta,
                b_lo,
                entries,
                entry_bits,
            }
        })
        .collect();
    let rounding = (s.tables.len() + 1) as f64 * 0.5 / scale_y;
    let mut bound: f64 = 0.0;
    let mut tiv = Vec::with_capacity(1 << s.alpha);
    for a in 0..1u64 << s.alpha {
        let m_a = 1.0 + a as f64 * seg;
        let slopes: Vec<(f64, f64)> = s
            .tables
            .iter()
            .map(|&(gamma, beta, b_lo)| {
                let c = a >> (s.alpha - gamma);
                let bmax = ((1u64 << beta) - 1) as f64 * (b_lo as f64).exp2() * x_ulp;
                (slope_of(gamma, c), bmax)
            })
            .collect();
        let (lo, hi) = offset_spread(m_a, &slopes);
        tiv.push((0.5 * (lo + hi) * scale_y).round() as u64);
        let half = 0.5 * (hi - lo);
        let truncation = if s.m_exact { 0.0 } else { x_ulp };
        bound = bound.max((half + rounding) * (m_a + seg) + truncation);
    }
    MultipartiteReciprocal {
        tiv_bits: s.alpha,
        tiv,
        y: Format::new(1, s.fy),
        offsets,
        bound: bound + 4.0 * f64::EPSILON,
    }
}

/// Picks a multipartite table for `target`: over 1 to 3 offset tables, every split of the
/// input and the fewest slope bits each table's share of the error allows, the candidate of
/// fewest table bits that meets the target.
pub fn choose_multipartite(
    target: f64,
    m_bits: Option<u32>,
) -> Result<MultipartiteReciprocal, InputError> {
    // The search takes up to a few tenths of a second; a process asks for few targets.
    type Memo = std::collections::HashMap<(u64, Option<u32>), MultipartiteReciprocal>;
    static CHOSEN: std::sync::OnceLock<std::sync::Mutex<Memo>> = std::sync::OnceLock::new();
    let memo = CHOSEN.get_or_init(Default::default);
    let key = (target.to_bits(), m_bits);
    if let Some(found) = memo.lock().expect("memo").get(&key) {
        return Ok(found.clone());
    }
    let chosen = search_multipartite(target, m_bits)?;
    memo.lock().expect("memo").insert(key, chosen.clone());
    Ok(chosen)
}

/// The search behind [`choose_multipartite`].
fn search_multipartite(
    target: f64,
    m_bits: Option<u32>,
) -> Result<MultipartiteReciprocal, InputError> {
    let bits = target_bits(target);
    let mut best: Option<(u64, MultipartiteReciprocal)> = None;
    for g in 1..=3u32 {
        let f = m_bits.unwrap_or(bits + g);
        for count in 1..=3u32 {
            let fy = bits + g + 1 + u32::BITS - count.leading_zeros();
            for (alpha, slack) in (f.div_ceil(2)..=(f - count).min(MAX_MULTIPARTITE_INDEX_BITS))
                .flat_map(|alpha| [(alpha, 0i64), (alpha, 1)])
            {
                let rest = f - alpha;
                // β split as evenly as possible, the wider parts lowest (their offsets are the
                // smallest, so their slopes need the fewest bits).
                let mut tables = Vec::new();
                let mut hi = rest;
                for i in 0..count {
                    let beta = rest / count + u32::from(i >= count - rest % count);
                    let b_lo = hi - beta;
                    // Offset range below 2^(b_lo + β − F); a slope from γ bits is off by at most
                    // 2·2^−γ, so the share 2^−(bits + 2)/count asks for γ as below.
                    let range_log2 = (b_lo + beta) as i64 - f as i64;
                    let need = bits as i64 + 2 + log2_ceil(count) + range_log2 + slack;
                    let gamma = need.clamp(1, alpha as i64) as u32;
                    tables.push((gamma, beta, b_lo));
                    hi = b_lo;
                }
                if tables.iter().any(|&(gamma, beta, _)| {
                    beta == 0 || gamma + beta > MAX_MULTIPARTITE_INDEX_BITS
                }) {
                    continue;
                }
                let shape = MultipartiteShape {
                    m_exact: m_bits.is_some(),
                    f,
                    fy,
                    alpha,
                    tables,
                };
                let candidate = multipartite_candidate(&shape);
                if candidate.bound > target {
                    continue;
                }
                let cost = TableReciprocal::Multipartite(candidate.clone()).table_bits_total();
                if best.as_ref().is_none_or(|(c, _)| cost < *c) {
                    best = Some((cost, candidate));
                }
            }
        }
        if best.is_some() {
            break;
        }
    }
    best.map(|(_, t)| t).ok_or_else(|| {
        InputError::new(
            "--reciprocal",
            "multipartite",
            format!(
                "newton, poly or digit: a multipartite table for a relative error of 2^-{bits} \
                 needs an index of more than {MAX_MULTIPARTITE_INDEX_BITS} bits"
            ),
        )
    })
}

/// ⌈log2 count⌉ for a count of at least 1.
fn log2_ceil(count: u32) -> i64 {
    i64::from(u32::BITS - (count - 1).leading_zeros())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bits y = table(m) would give for the m code `x` (m's F fraction bits): the integer
    /// evaluation the graph performs, for tests and the reciprocal-alone check.
    fn evaluate(recip: &TableReciprocal, x: u64, f: u32) -> u64 {
        match recip {
            TableReciprocal::Poly(p) => {
                let entry = p.entries[(x >> p.tau_bits) as usize];
                let field = |lo: u32, w: u32| (entry >> lo) & ((1u64 << w) - 1);
                let (w0, w1, w2) = (p.c0.width(), p.c1.width(), p.c2.width());
                let c0 = field(0, w0) as u128;
                let c1 = field(w0, w1) as u128;
                let c2 = field(w0 + w1, w2) as u128;
                let tau = (x & ((1u64 << p.tau_bits) - 1)) as u128;
                let fy = p.c0.frac_bits;
                let k = p.index_bits;
                let s1 = if p.degree == 2 {
                    let tau2 = tau >> (p.tau_bits - p.tau2_bits);
                    // C2·τ'·2^−k at F2 + T2 + k fraction bits, truncated to s1's F1.
                    let shift = p.c2.frac_bits + p.tau2_bits + k - p.c1.frac_bits;
                    c1 - ((c2 * tau2) >> shift)
                } else {
                    c1
                };
                // s1·τ·2^−k at F1 + T + k fraction bits, truncated to Fy.
                let shift = p.c1.frac_bits + p.tau_bits + k - fy;
                (c0 - ((s1 * tau) >> shift)) as u64
            }
            TableReciprocal::Multipartite(t) => {
                let a = x >> (f - t.tiv_bits);
                let sum: u64 = t
                    .offsets
                    .iter()
                    .map(|o| {
                        let c = x >> (f - o.c_bits);
                        let b = (x >> o.b_lo) & ((1 << o.b_bits) - 1);
                        o.entries[((c << o.b_bits) | b) as usize]
                    })
                    .sum();
                t.tiv[a as usize] - sum
            }
        }
    }

    /// The worst |m·y − 1| over every m code and both ends of the interval it stands for.
    fn measured(recip: &TableReciprocal, f: u32) -> f64 {
        let y_ulp = (-(recip.y().frac_bits as f64)).exp2();
        let x_ulp = (-(f as f64)).exp2();
        (0..1u64 << f)
            .map(|x| {
                let y = evaluate(recip, x, f) as f64 * y_ulp;
                let m = 1.0 + x as f64 * x_ulp;
                (m * y - 1.0).abs().max(((m + x_ulp) * y - 1.0).abs())
            })
            .fold(0.0, f64::max)
    }

    fn m_bits(recip: &TableReciprocal) -> u32 {
        recip.m_frac()
    }

    /// The bound holds over every m code, and is not loose by more than 4×.
    #[test]
    fn bounds_hold_exhaustively() {
        for bits in [10, 14, 17] {
            let target = (-(bits as f64)).exp2();
            let choices = [
                TableReciprocal::Poly(choose_poly(1, None, target, None).unwrap()),
                TableReciprocal::Poly(choose_poly(2, None, target, None).unwrap()),
                TableReciprocal::Multipartite(choose_multipartite(target, None).unwrap()),
            ];
            for recip in choices {
                let f = m_bits(&recip);
                let worst = measured(&recip, f);
                assert!(
                    worst <= recip.bound() && recip.bound() <= target,
                    "{bits}: {} measured {worst:e} bound {:e}",
                    recip.describe(),
                    recip.bound()
                );
                assert!(worst * 4.0 > recip.bound(), "{}: loose", recip.describe());
            }
        }
    }

    /// A corrupted table entry breaks the measured error past the bound: the check can fail.
    #[test]
    fn a_corrupted_entry_breaks_the_bound() {
        let target = (-14f64).exp2();
        let mut poly = choose_poly(2, None, target, None).unwrap();
        poly.entries[3] += 1 << 4;
        let recip = TableReciprocal::Poly(poly);
        assert!(measured(&recip, m_bits(&recip)) > recip.bound());
    }
}
