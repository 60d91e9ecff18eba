//! Reading the tools' reports: Yosys' `stat` (cells counted as the target's record says,
//! [`parse_stat`]), its `ltp` depth, and nextpnr's Fmax, utilisation and critical path.

use crate::eda::target::{self, CellKind, Target};
use serde::{Deserialize, Serialize};

/// Cell counts of one module after synthesis for a target.
#[derive(Clone, Debug, Default, PartialEq, Serialize, schemars::JsonSchema, Deserialize)]
pub struct Resources {
    /// LUT4 sites: SB_LUT4 on iCE40; on ECP5 LUT4 + 2 × CCU2C (an adder cell takes two LUT4
    /// sites); 0 for gates.
    pub luts: u64,
    /// LUT4 cells alone (on iCE40 the same as `luts`).
    pub lut4: u64,
    /// Flip-flops (SB_DFF*, TRELLIS_FF, or generic flip-flop cells).
    pub ffs: u64,
    /// Carry cells: SB_CARRY on iCE40, CCU2C (two bits each) on ECP5.
    pub carries: u64,
    /// Hard multiplier blocks: SB_MAC16 or MULT18X18D.
    pub dsps: u64,
    /// Block RAMs: SB_RAM40_4K or DP16KD.
    pub ram_blocks: u64,
    /// Block RAM bits used (blocks × bits per block).
    pub ram_bits: u64,
    /// Every cell.
    pub cells: u64,
    /// Gates (gate-level proxy): logic gates, flip-flops not included.
    pub gates: Option<u64>,
    /// NAND2-equivalent area (gate-level proxy), flip-flops included; see
    /// [`crate::eda::target::NAND2_WEIGHTS`].
    pub nand2_eq: Option<f64>,
    /// Gate levels of the longest register-to-register (or port) path (gate-level proxy).
    pub depth: Option<u32>,
}

/// Parses the `stat` section of `module` (or, when absent, the design total) for `target`.
/// Reads both Yosys layouts: `NAME COUNT` (0.23) and `COUNT NAME` (current releases).
pub fn parse_stat(text: &str, module: &str, target: Target) -> Option<Resources> {
    let section = stat_section(text, module)?;
    let mut r = Resources::default();
    let (mut gates, mut area) = (0u64, 0.0f64);
    for line in &section {
        if let Some(n) = line.strip_prefix("Number of cells:") {
            r.cells = n.trim().parse().ok()?;
            continue;
        }
        let Some((cell, count)) = cell_count(line) else {
            continue;
        };
        if cell == "cells" {
            r.cells = count;
            continue;
        }
        let record = target.record();
        if record.gate_weights.is_some() {
            if let Some(w) = target::nand2_weight(cell) {
                area += w * count as f64;
                if cell.contains("DFF") {
                    r.ffs += count;
                } else {
                    gates += count;
                }
            }
            continue;
        }
        if let Some(rule) = record.cells.iter().find(|rule| rule.matches(cell)) {
            let n = count * rule.each;
            match rule.kind {
                CellKind::Lut => r.lut4 += n,
                CellKind::Carry => r.carries += n,
                CellKind::Ff => r.ffs += n,
                CellKind::Dsp => r.dsps += n,
                CellKind::Bram => r.ram_blocks += n,
            }
        }
    }
    let record = target.record();
    r.luts = r.lut4 + record.lut_sites_per_carry * r.carries;
    r.ram_bits = r.ram_blocks * record.capacity.bram_bits;
    if record.gate_weights.is_some() {
        r.gates = Some(gates);
        r.nand2_eq = Some(area);
    }
    Some(r)
}

/// The lines of `stat`'s section for `module` (an exact name, else the first name containing
/// it, else the design hierarchy's), trimmed.
fn stat_section<'a>(text: &'a str, module: &str) -> Option<Vec<&'a str>> {
    let mut sections: Vec<(&str, Vec<&str>)> = Vec::new();
    for line in text.lines() {
        let t = line.trim();
        if let Some(name) = t.strip_prefix("=== ").and_then(|r| r.strip_suffix(" ===")) {
            sections.push((name, Vec::new()));
        } else if let Some(last) = sections.last_mut() {
            last.1.push(t);
        }
    }
    let at = sections
        .iter()
        .position(|(name, _)| *name == module)
        .or_else(|| sections.iter().position(|(name, _)| name.contains(module)))
        .or_else(|| {
            sections
                .iter()
                .position(|(name, _)| *name == "design hierarchy")
        })?;
    Some(sections.swap_remove(at).1)
}

/// A `stat` line naming a cell and its count, in either order (Yosys 0.23 writes the name
/// first, current releases the count).
fn cell_count(line: &str) -> Option<(&str, u64)> {
    let words: Vec<&str> = line.split_whitespace().collect();
    match words.as_slice() {
        [a, b] => match (a.parse::<u64>(), b.parse::<u64>()) {
            (Ok(n), Err(_)) => Some((b, n)),
            (Err(_), Ok(n)) => Some((a, n)),
            _ => None,
        },
        _ => None,
    }
}

/// Every cell type of `module` in Yosys' `stat` with its count, as Yosys lists them (the
/// totals left out).
pub fn stat_cells(text: &str, module: &str) -> Option<Vec<(String, u64)>> {
    let section = stat_section(text, module)?;
    Some(
        section
            .iter()
            .filter_map(|l| cell_count(l))
            // Current releases list their counters (`wires`, `ports`) in the same layout;
            // no cell type is a lowercase word.
            .filter(|(cell, _)| !cell.chars().all(|c| c.is_ascii_lowercase()))
            .map(|(cell, n)| (cell.to_string(), n))
            .collect(),
    )
}

/// The length of the longest path of Yosys `ltp -noff` (gate levels; flip-flops cut paths).
pub fn parse_ltp(text: &str) -> Option<u32> {
    text.lines().rev().find_map(|l| {
        let rest = l.split("(length=").nth(1)?;
        rest.split(')').next()?.trim().parse().ok()
    })
}

/// The post-route Fmax (MHz): the last "Max frequency for clock" line of a nextpnr log.
pub fn parse_fmax(log: &str) -> Option<f64> {
    log.lines().rev().find_map(|l| {
        let at = l.find("Max frequency for clock")?;
        let rest = &l[at..];
        let colon = rest.find("': ")?;
        rest[colon + 3..].split_whitespace().next()?.parse().ok()
    })
}

/// Logic cells used on the device, from nextpnr's utilisation table (`ICESTORM_LC:` or
/// `TRELLIS_COMB:`).
pub fn parse_logic_cells(log: &str, target: Target) -> Option<u64> {
    let key = target.record().placer?.logic_cell;
    log.lines().rev().find_map(|l| {
        let rest = l.split(key).nth(1)?;
        rest.split('/').next()?.trim().parse().ok()
    })
}

/// The critical path of the last clock-to-clock report of a nextpnr log: its first source
/// cell, its last sink cell and the logic delay steps between them, e.g.
/// `table_y0_DP16KD.DOA0 -> newton1_mul_q1_TRELLIS_FF_Q.DI (3 logic steps, 14.2 ns)`.
pub fn parse_critical_path(log: &str) -> Option<String> {
    let lines: Vec<&str> = log.lines().collect();
    let start = lines
        .iter()
        .rposition(|l| l.contains("Critical path report for clock"))?;
    let mut source = None;
    let mut sink = None;
    // nextpnr ≥ 0.5 names each step (`clk-to-q`, `logic`, `routing`, `setup`); 0.4 gives
    // only the delays, one `Source` per cell on the path, the first a flip-flop.
    let mut logic = 0u32;
    let mut untyped_sources = 0u32;
    let mut total = None;
    for l in &lines[start + 1..] {
        if l.contains("Critical path report") || l.contains("Max frequency") {
            break;
        }
        let t = l.trim_start_matches("Info:").trim();
        let words: Vec<&str> = t.split_whitespace().collect();
        if let Some(at) = words.iter().position(|w| *w == "Source") {
            if source.is_none() {
                source = words.get(at + 1).map(|s| s.to_string());
            }
            match words.first() {
                Some(&"logic") => logic += 1,
                Some(w) if w.parse::<f64>().is_ok() => untyped_sources += 1,
                _ => {}
            }
            if let Some(t) = words.get(at - 1).and_then(|w| w.parse::<f64>().ok()) {
                total = Some(t);
            }
        }
        if let Some(at) = words.iter().position(|w| *w == "Sink") {
            sink = words.get(at + 1).map(|s| s.to_string());
        }
    }
    let (source, sink) = (source?, sink?);
    logic += untyped_sources.saturating_sub(1);
    Some(format!(
        "{source} -> {sink} ({logic} logic steps{})",
        total.map_or(String::new(), |t| format!(", {t:.1} ns"))
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stat_sections_are_parsed_per_module() {
        let text = "=== mul ===\n   Number of cells: 748\n     SB_CARRY   24\n     SB_DFF   64\n     SB_LUT4   660\n\
                    === wrap ===\n     SB_DFFE  32\n     SB_LUT4 32\n     SB_RAM40_4K 2\n\
                    === design hierarchy ===\n     SB_CARRY 24\n     SB_DFF 64\n     SB_DFFE 32\n     SB_LUT4 692\n";
        let m = parse_stat(text, "mul", Target::Hx8k).unwrap();
        assert_eq!((m.luts, m.ffs, m.carries, m.cells), (660, 64, 24, 748));
        let w = parse_stat(text, "wrap", Target::Hx8k).unwrap();
        assert_eq!((w.ram_blocks, w.ram_bits), (2, 8192));
        let t = parse_stat(text, "design hierarchy", Target::Hx8k).unwrap();
        assert_eq!((t.luts, t.ffs), (692, 96));
    }

    #[test]
    fn fmax_is_the_last_report() {
        let log = "Info: Max frequency for clock 'clk$SB_IO_IN_$glb_clk': 65.01 MHz (FAIL at 100.00 MHz)\n\
                   Info: \t         ICESTORM_LC:   792/ 7680    10%\n\
                   Warning: Max frequency for clock 'clk$SB_IO_IN_$glb_clk': 67.77 MHz (FAIL at 100.00 MHz)\n";
        assert_eq!(parse_fmax(log), Some(67.77));
        assert_eq!(parse_logic_cells(log, Target::Hx8k), Some(792));
    }

    #[test]
    fn gowin_and_nexus_cells_read_from_their_records() {
        // Yosys 0.71 synth_gowin (the W = 8 unit) and Yosys 0.23 synth_nexus (W = 12).
        let gowin = "=== u ===\n      167 cells\n       95   DFF\n       32   DFFE\n        1   DFFR\n        4   IBUF\n        1   LUT1\n       31   LUT3\n        4   LUT4\n       12   ALU\n        2   MUX2_LUT5\n        1   MULT18X18\n        1   SDPB\n";
        for t in [Target::Gw1n9, Target::Gw2a18] {
            let r = parse_stat(gowin, "u", t).unwrap();
            assert_eq!((r.lut4, r.carries, r.luts), (36, 12, 48), "{t}");
            assert_eq!((r.ffs, r.dsps, r.ram_blocks), (128, 1, 1), "{t}");
        }
        let nexus = "=== u ===\n   Number of cells:               2196\n     CCU2                          227\n     FD1P3IX                      1623\n     FD1P3JX                        19\n     INV                            15\n     LUT4                          263\n     MULT18X18                      14\n     PDPSC16K                        2\n     WIDEFN9                        31\n";
        let r = parse_stat(nexus, "u", Target::Nexus40).unwrap();
        // A WIDEFN9 is two LUT4s.
        assert_eq!((r.lut4, r.carries, r.luts), (325, 227, 325 + 2 * 227));
        assert_eq!((r.ffs, r.dsps, r.ram_blocks, r.cells), (1642, 14, 2, 2196));
    }

    #[test]
    fn current_yosys_layout_and_ecp5_cells() {
        let text = "=== u ===\n     4800 cells\n        2   $scopeinfo\n      253   CCU2C\n      593   TRELLIS_FF\n     3913   LUT4\n        2   DP16KD\n       17   MULT18X18D\n";
        let r = parse_stat(text, "u", Target::Ecp5).unwrap();
        assert_eq!((r.lut4, r.carries, r.luts), (3913, 253, 3913 + 2 * 253));
        assert_eq!((r.ffs, r.dsps, r.ram_blocks, r.cells), (593, 17, 2, 4800));
        assert_eq!(r.ram_bits, 2 * 18_432);
        let gates =
            "=== g ===\n   Number of cells: 7\n     $_NAND_ 4\n     $_XOR_ 1\n     $_DFFE_PP_ 2\n";
        let g = parse_stat(gates, "g", Target::Gates).unwrap();
        assert_eq!((g.gates, g.ffs), (Some(5), 2));
        let area = 4.0 + 7.0 / 3.0 + 2.0 * (4.5 + 7.0 / 3.0);
        assert!((g.nand2_eq.unwrap() - area).abs() < 1e-9);
        assert_eq!(
            parse_ltp("Longest topological path in g (length=63):\n"),
            Some(63)
        );
    }

    #[test]
    fn critical_path_names_source_and_sink() {
        let log = "Info: Critical path report for clock 'clk' (posedge -> posedge):\n\
Info: curr total\n\
Info:   clk-to-q  5.61  5.61 Source table_y0_DP16KD.DOA8\n\
Info:    routing  2.13  7.74 Net table_y0[8] (1,2) -> (3,4)\n\
Info:                          Sink mul_MULT18X18D.B8\n\
Info:      logic  3.93 11.67 Source mul_MULT18X18D.P20\n\
Info:    routing  1.44 13.11 Net p[2]\n\
Info:                          Sink q1_TRELLIS_FF_Q.DI\n\
Info:      setup  0.00 14.23 Source q1_TRELLIS_FF_Q.DI\n\
Info: Max frequency for clock 'clk': 70.25 MHz (FAIL at 100.00 MHz)\n";
        assert_eq!(
            parse_critical_path(log).unwrap(),
            "table_y0_DP16KD.DOA8 -> q1_TRELLIS_FF_Q.DI (1 logic steps, 14.2 ns)"
        );
        assert_eq!(parse_critical_path("no report"), None);
        // nextpnr 0.4 (iCE40): delays only, one Source per cell.
        let old = "Info: Critical path report for clock 'clk' (posedge -> posedge):\n\
Info: curr total\n\
Info:  0.5  0.5  Source b_q_DFFLC.O\n\
Info:  1.3  1.8    Net b_q[0] budget 1.165000 ns (5,3) -> (3,2)\n\
Info:                Sink lut1_LC.I0\n\
Info:  0.4  2.3  Source lut1_LC.O\n\
Info:  0.6  2.8    Net x[3] budget 1.165000 ns (3,2) -> (3,2)\n\
Info:                Sink lut2_LC.I3\n\
Info:  0.3  3.2  Source lut2_LC.O\n\
Info:  0.6  3.8    Net y budget 1.165000 ns (3,2) -> (2,1)\n\
Info:                Sink p_DFFLC.I1\n\
Info: Max frequency for clock 'clk': 70.25 MHz (FAIL at 100.00 MHz)\n";
        assert_eq!(
            parse_critical_path(old).unwrap(),
            "b_q_DFFLC.O -> p_DFFLC.I1 (2 logic steps, 3.2 ns)"
        );
    }
}
