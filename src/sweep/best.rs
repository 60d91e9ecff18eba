//! Choosing among the unit's configurations (reciprocal method × output format) from the
//! sweep's rows alone: per width and target the cheapest faithful one ([`best_per_target`]),
//! the ones no other beats on area, speed and latency at once ([`pareto_fronts`]), and the
//! ones that were not built ([`not_built`]).

use super::{fmt_count, fmt_fits, fmt_opt, ratio};
use crate::eda::target::{AreaRule, Target};
use crate::sweep::baselines::Baseline;
use crate::sweep::row::Row;

/// The row's area in LUT equivalents on its target: LUT4 sites (on ECP5 `luts` already counts
/// LUT4 + 2 × CCU2C); on iCE40 logic cells, max(LUT4, FF) of the design alone, since a logic
/// cell holds one LUT4 and one flip-flop (the count its fit check uses; the placed count
/// includes the wrapper and exists only where the design was placed); on `gates` the NAND2
/// equivalents. `None` without synthesis results.
pub fn area(row: &Row) -> Option<f64> {
    let rule = Target::parse(&row.target).ok()?.record().area;
    rule.of(row.luts, row.ffs, row.nand2_eq)
}

/// What [`area`] counts on `target`, for table headers.
pub fn area_measure(target: &str) -> &'static str {
    Target::parse(target)
        .map_or(AreaRule::LutSites, |t| t.record().area)
        .unit()
}

/// Whether a row is a unit configuration that was built and whose accuracy check passed
/// (every output faithful).
pub fn faithful(row: &Row) -> bool {
    row.design == "unit" && row.not_built.is_none() && row.failures == Some(0)
}

/// The unit's choice at one width on one target.
#[derive(Clone, Debug)]
pub struct Best<'a> {
    /// W.
    pub bits: u32,
    /// The flow (target and Yosys).
    pub flow: String,
    /// The cheapest faithful configuration with synthesis results, if any.
    pub best: Option<&'a Row>,
    /// The naive divide at the same width and flow.
    pub naive_divide: Option<&'a Row>,
    /// The pipelined divide at the same width and flow, in the best unit's output format.
    pub pipelined_divide: Option<&'a Row>,
    /// Unit configurations swept here.
    pub swept: usize,
    /// Of those, built.
    pub built: usize,
    /// Of those, faithful.
    pub faithful: usize,
}

/// The (width, flow) pairs of the unit rows, in sweep order, each with its unit rows.
fn groups(rows: &[Row]) -> Vec<((u32, &str), Vec<&Row>)> {
    let mut out: Vec<((u32, &str), Vec<&Row>)> = Vec::new();
    for r in rows.iter().filter(|r| r.design == "unit") {
        let key = (r.bits, r.flow.as_str());
        match out.iter_mut().find(|g| g.0 == key) {
            Some(g) => g.1.push(r),
            None => out.push((key, vec![r])),
        }
    }
    out
}

/// Per width and flow, the cheapest faithful unit configuration: the least [`area`], ties
/// broken by fewer DSPs, then fewer block RAMs, then sweep order. A configuration that was
/// not built, failed its accuracy check or has no synthesis result is never chosen.
pub fn best_per_target(rows: &[Row]) -> Vec<Best<'_>> {
    groups(rows)
        .into_iter()
        .map(|((bits, flow), units)| {
            let cost = |r: &Row| Some((area(r)?, r.dsps.unwrap_or(0), r.brams.unwrap_or(0)));
            let best = units
                .iter()
                .copied()
                .filter(|r| faithful(r))
                .filter_map(|r| Some((cost(r)?, r)))
                .min_by(|a, b| {
                    (a.0.0.total_cmp(&b.0.0))
                        .then(a.0.1.cmp(&b.0.1))
                        .then(a.0.2.cmp(&b.0.2))
                })
                .map(|(_, r)| r);
            // Both divides in the chosen unit's own output format (fixed point when none is
            // chosen).
            let output = best.and_then(|r| r.output.as_deref());
            let baseline = |design: &str| {
                let want = Baseline::parse(design).map_or("fixed", |b| b.output_name(output));
                rows.iter().find(|r| {
                    r.bits == bits
                        && r.flow == flow
                        && r.design == design
                        && r.output.as_deref().unwrap_or("fixed") == want
                })
            };
            Best {
                bits,
                flow: flow.to_string(),
                best,
                naive_divide: baseline("naive_divide"),
                pipelined_divide: baseline("pipelined_divide"),
                swept: units.len(),
                built: units.iter().filter(|r| r.not_built.is_none()).count(),
                faithful: units.iter().filter(|r| faithful(r)).count(),
            }
        })
        .collect()
}

/// The non-dominated unit configurations at one width on one flow.
#[derive(Clone, Debug)]
pub struct Front<'a> {
    /// W.
    pub bits: u32,
    /// The flow.
    pub flow: String,
    /// The configurations no other one beats on every objective, in sweep order.
    pub members: Vec<&'a Row>,
    /// Configurations compared (built, with synthesis results).
    pub compared: usize,
    /// Whether latency was compared in ns (something was placed) rather than in cycles.
    pub timed: bool,
}

/// The objectives of a row, each to be minimized: area; DSP blocks; block RAMs; speed as −Fmax
/// (on `gates` the logic depth); latency in ns when `timed`, else in cycles. A missing figure
/// (not placed) counts as the worst; a device without DSPs or BRAMs counts zero of them.
fn objectives(r: &Row, timed: bool) -> Option<[f64; 5]> {
    let worst = f64::INFINITY;
    let gates = Target::parse(&r.target).is_ok_and(|t| t.is_gates());
    let speed = if gates {
        r.depth.map_or(worst, f64::from)
    } else {
        r.fmax_mhz.map_or(worst, |f| -f)
    };
    let latency = if timed {
        r.latency_ns.unwrap_or(worst)
    } else {
        f64::from(r.latency_cycles)
    };
    let count = |n: Option<u64>| n.unwrap_or(0) as f64;
    Some([area(r)?, count(r.dsps), count(r.brams), speed, latency])
}

/// Whether `a` is no worse than `b` everywhere and better somewhere.
fn dominates(a: &[f64; 5], b: &[f64; 5]) -> bool {
    a.iter().zip(b).all(|(x, y)| x <= y) && a.iter().zip(b).any(|(x, y)| x < y)
}

/// Per width and flow, the Pareto front of every built unit configuration (faithful or not;
/// the report marks which) over (area, DSPs, BRAMs, Fmax, latency): area as [`area`]; on `gates` the
/// logic depth stands for Fmax; latency in ns where any configuration there was placed, else
/// in cycles; a missing Fmax or latency (not placed) counts as the worst.
pub fn pareto_fronts(rows: &[Row]) -> Vec<Front<'_>> {
    groups(rows)
        .into_iter()
        .map(|((bits, flow), units)| {
            let built: Vec<&Row> = units
                .into_iter()
                .filter(|r| r.not_built.is_none() && area(r).is_some())
                .collect();
            let timed = built.iter().any(|r| r.latency_ns.is_some());
            let points: Vec<(&Row, [f64; 5])> = built
                .iter()
                .filter_map(|&r| Some((r, objectives(r, timed)?)))
                .collect();
            let members = points
                .iter()
                .filter(|(_, p)| !points.iter().any(|(_, q)| dominates(q, p)))
                .map(|(r, _)| *r)
                .collect();
            Front {
                bits,
                flow: flow.to_string(),
                members,
                compared: points.len(),
                timed,
            }
        })
        .collect()
}

/// The unit rows that were not built, with their reasons.
pub fn not_built(rows: &[Row]) -> Vec<&Row> {
    rows.iter()
        .filter(|r| r.design == "unit" && r.not_built.is_some())
        .collect()
}

/// `reciprocal/output` of a row.
pub fn config_name(r: &Row) -> String {
    format!(
        "{}/{}",
        r.reciprocal.as_deref().unwrap_or("–"),
        r.output.as_deref().unwrap_or("–")
    )
}

/// The report's sections on the unit's configurations: best per target, the Pareto fronts and
/// the configurations not built.
pub fn markdown(rows: &[Row]) -> String {
    let mut md = String::from("## Best per target\n\n");
    md += "For each width and target, the cheapest faithful unit configuration among the (reciprocal, output) pairs swept. Area is in LUT equivalents: LUT4 sites (on ECP5 LUT4 + 2 × CCU2C), on iCE40 logic cells = max(LUT4, FF) of the design alone (a logic cell holds one LUT4 and one flip-flop), on `gates` NAND2 equivalents; ties go to fewer DSPs, then fewer block RAMs. Faithful: the configuration's accuracy check found no output outside its format's faithful bound. A configuration not built, not faithful or without synthesis results is never chosen. Fmax is the median over the placement seeds, for the unit and the divides alike. Beside it, at the same width and target in the same area measure, the naive and the pipelined divide in the chosen unit's own output format (fixed, float, binary16 or binary32: the same exact quotient, correctly rounded in that format), and the unit's area over that pipelined divide's.\n\n";
    md += "| W | target | reciprocal | output | area | DSPs | BRAMs | fits | median Fmax MHz | latency | latency ns | naive divide area | naive divide Fmax | pipelined divide area | pipelined divide Fmax | unit / pipelined divide | faithful / built / swept |\n";
    md += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for b in best_per_target(rows) {
        let counts = format!("{} / {} / {}", b.faithful, b.built, b.swept);
        let base_area = |r: Option<&Row>| r.and_then(area);
        let base_fmax = |r: Option<&Row>| r.and_then(|r| r.fmax_mhz);
        let divides = format!(
            "{} | {} | {} | {}",
            fmt_opt(base_area(b.naive_divide), 0),
            fmt_opt(base_fmax(b.naive_divide), 1),
            fmt_opt(base_area(b.pipelined_divide), 0),
            fmt_opt(base_fmax(b.pipelined_divide), 1),
        );
        match b.best {
            Some(r) => {
                md += &format!(
                    "| {} | {} | {} | {} | {} {} | {} | {} | {} | {} | {} | {} | {divides} | {} | {counts} |\n",
                    b.bits,
                    b.flow,
                    r.reciprocal.as_deref().unwrap_or("–"),
                    r.output.as_deref().unwrap_or("–"),
                    fmt_opt(area(r), 0),
                    area_measure(&r.target),
                    fmt_count(r.dsps),
                    fmt_count(r.brams),
                    fmt_fits(r.fits),
                    fmt_opt(r.fmax_mhz, 1),
                    r.latency_cycles,
                    fmt_opt(r.latency_ns, 1),
                    fmt_opt(ratio(area(r), base_area(b.pipelined_divide)), 2),
                );
            }
            None => {
                let why = if b.faithful == 0 {
                    "no faithful configuration"
                } else {
                    "no synthesis results (--synth)"
                };
                md += &format!(
                    "| {} | {} | {why} | | | | | | | | | {divides} | – | {counts} |\n",
                    b.bits, b.flow
                );
            }
        }
    }
    md += "\n## Pareto front of the unit configurations\n\n";
    md += "Per width and target, the built configurations that no other beats on area, DSP blocks, block RAMs, Fmax (on `gates` the logic depth) and latency at once — latency in ns where anything was placed, else in cycles; a missing Fmax (not placed) counts as the worst. Configurations that are not faithful are compared too and marked.\n\n";
    for f in pareto_fronts(rows) {
        if f.compared == 0 {
            md += &format!(
                "* W = {}, `{}`: no configuration with synthesis results.\n",
                f.bits, f.flow
            );
            continue;
        }
        let members: Vec<String> = f
            .members
            .iter()
            .map(|r| {
                let speed = if Target::parse(&r.target).is_ok_and(|t| t.is_gates()) {
                    format!("depth {}", fmt_count(r.depth.map(u64::from)))
                } else {
                    format!("{} MHz", fmt_opt(r.fmax_mhz, 1))
                };
                let latency = if f.timed {
                    format!("{} ns", fmt_opt(r.latency_ns, 1))
                } else {
                    format!("{} cycles", r.latency_cycles)
                };
                format!(
                    "{} ({} {}, {} DSPs, {} BRAMs, {speed}, {latency}{})",
                    config_name(r),
                    fmt_opt(area(r), 0),
                    area_measure(&r.target),
                    fmt_count(r.dsps),
                    fmt_count(r.brams),
                    if faithful(r) { "" } else { ", not faithful" }
                )
            })
            .collect();
        md += &format!(
            "* W = {}, `{}`: {} — {} of {} compared.\n",
            f.bits,
            f.flow,
            members.join("; "),
            f.members.len(),
            f.compared
        );
    }
    let refused = not_built(rows);
    md += "\n## Unit configurations not built\n\n";
    if refused.is_empty() {
        md += "Every configuration swept was built.\n\n";
    } else {
        md += "| W | target | reciprocal | output | reason |\n|---|---|---|---|---|\n";
        for r in refused {
            md += &format!(
                "| {} | {} | {} | {} | {} |\n",
                r.bits,
                r.flow,
                r.reciprocal.as_deref().unwrap_or("–"),
                r.output.as_deref().unwrap_or("–"),
                r.not_built.as_deref().unwrap_or("").replace('|', "/"),
            );
        }
        md += "\n";
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit row on hx8k at W = 8 with the given configuration and figures.
    fn unit(reciprocal: &str, output: &str, luts: u64, fmax: f64, cycles: u32) -> Row {
        Row {
            bits: 8,
            design: "unit".into(),
            target: "hx8k".into(),
            flow: "hx8k".into(),
            reciprocal: Some(reciprocal.into()),
            output: Some(output.into()),
            failures: Some(0),
            luts: Some(luts),
            ffs: Some(luts / 4),
            dsps: Some(0),
            brams: Some(1),
            fits: Some(true),
            fmax_mhz: Some(fmax),
            latency_cycles: cycles,
            latency_ns: Some(1000.0 / fmax * f64::from(cycles)),
            ..Row::default()
        }
    }

    fn baseline(design: &str, luts: u64, ffs: u64) -> Row {
        Row {
            bits: 8,
            design: design.into(),
            target: "hx8k".into(),
            flow: "hx8k".into(),
            output: Some("fixed".into()),
            failures: Some(0),
            luts: Some(luts),
            ffs: Some(ffs),
            ..Row::default()
        }
    }

    fn refused(reciprocal: &str) -> Row {
        Row {
            bits: 8,
            design: "unit".into(),
            target: "hx8k".into(),
            flow: "hx8k".into(),
            reciprocal: Some(reciprocal.into()),
            output: Some("fixed".into()),
            not_built: Some("the table would need 40 block RAMs".into()),
            note: "not built: the table would need 40 block RAMs".into(),
            ..Row::default()
        }
    }

    #[test]
    fn a_float_unit_is_compared_with_the_divide_of_its_own_format() {
        let mut float_divide = baseline("pipelined_divide", 1500, 700);
        float_divide.output = Some("binary16".into());
        let mut float_naive = baseline("naive_divide", 2900, 60);
        float_naive.output = Some("binary16".into());
        let rows = vec![
            unit("newton", "fixed", 4000, 60.0, 11),
            unit("table", "binary16", 3000, 70.0, 6),
            baseline("naive_divide", 3100, 60),
            baseline("pipelined_divide", 3200, 900),
            float_divide,
            float_naive,
        ];
        let b = &best_per_target(&rows)[0];
        assert_eq!(b.best.unwrap().output.as_deref(), Some("binary16"));
        let d = b.pipelined_divide.unwrap();
        assert_eq!(
            (d.output.as_deref(), area(d)),
            (Some("binary16"), Some(1500.0))
        );
        let naive = b.naive_divide.unwrap();
        assert_eq!(
            (naive.output.as_deref(), area(naive)),
            (Some("binary16"), Some(2900.0))
        );
        // The ratio in the report is over the binary16 divide: 3000 / 1500.
        assert!(markdown(&rows).contains("| 2.00 |"), "{}", markdown(&rows));
    }

    #[test]
    fn the_cheapest_faithful_configuration_is_best_and_an_unfaithful_one_never() {
        let mut cheap_but_wrong = unit("digit", "fixed", 500, 90.0, 20);
        cheap_but_wrong.failures = Some(3);
        let mut rows = vec![
            unit("newton", "fixed", 4000, 60.0, 11),
            cheap_but_wrong,
            unit("table", "fixed", 3000, 70.0, 6),
            refused("table"),
            baseline("naive_divide", 3100, 60),
            baseline("pipelined_divide", 3200, 900),
        ];
        let b = &best_per_target(&rows)[0];
        let best = b.best.expect("a faithful configuration");
        assert_eq!(best.reciprocal.as_deref(), Some("table"));
        assert_eq!((b.swept, b.built, b.faithful), (4, 3, 2));
        assert_eq!(b.pipelined_divide.unwrap().design, "pipelined_divide");
        assert_eq!(area(b.pipelined_divide.unwrap()), Some(3200.0));
        // iCE40 area is logic cells: a flip-flop-heavy design costs its flip-flops.
        assert_eq!(area(&baseline("pipelined_divide", 100, 900)), Some(900.0));

        // Equal area: fewer DSPs win, then fewer block RAMs.
        let mut dsp = unit("newton", "float", 3000, 70.0, 6);
        dsp.dsps = Some(2);
        let mut ram = unit("newton", "binary16", 3000, 70.0, 6);
        ram.brams = Some(0);
        rows.extend([dsp, ram]);
        let best = best_per_target(&rows)[0].best.unwrap();
        assert_eq!(best.output.as_deref(), Some("binary16"));

        // Nothing faithful: no best at all, however cheap.
        for r in rows.iter_mut().filter(|r| r.design == "unit") {
            r.failures = r.failures.map(|_| 1);
        }
        let b = &best_per_target(&rows)[0];
        assert!(b.best.is_none());
        assert!(markdown(&rows).contains("| 8 | hx8k | no faithful configuration |"));
    }

    #[test]
    fn the_pareto_front_drops_dominated_configurations() {
        let rows = vec![
            unit("newton", "fixed", 4000, 60.0, 11), // dominated by table/fixed
            unit("table", "fixed", 3000, 70.0, 6),
            unit("digit", "fixed", 2500, 40.0, 30), // smaller, slower: stays
            unit("table", "float", 3000, 70.0, 6),  // equal to table/fixed: both stay
            refused("digit"),
        ];
        let f = &pareto_fronts(&rows)[0];
        let names: Vec<String> = f.members.iter().map(|r| config_name(r)).collect();
        assert_eq!(names, ["table/fixed", "digit/fixed", "table/float"]);
        assert_eq!(f.compared, 4, "the refused row is not compared");
        assert!(f.timed);
    }

    #[test]
    fn a_refused_configuration_is_listed_as_not_built() {
        let rows = vec![unit("newton", "fixed", 4000, 60.0, 11), refused("table")];
        let list = not_built(&rows);
        assert_eq!(list.len(), 1);
        assert_eq!(list[0].reciprocal.as_deref(), Some("table"));
        let md = markdown(&rows);
        assert!(
            md.contains("| 8 | hx8k | table | fixed | the table would need 40 block RAMs |"),
            "{md}"
        );
        assert!(
            md.contains("| 8 | hx8k | newton | fixed | 4000 logic cells |"),
            "{md}"
        );
    }
}
