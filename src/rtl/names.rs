//! The names a user gives the design (`--top`): legal identifiers in Verilog and VHDL, none of
//! the reserved words of Verilog-2005 (IEEE 1364-2005), SystemVerilog (IEEE 1800-2017, Annex B)
//! or VHDL-2008 (IEEE 1076-2008, §15.10; case-insensitive), and none of the names the generator
//! itself gives modules, so the design compiles in every flow and two configurations share one
//! design. The keyword lists live here and nowhere else.

use crate::error::InputError;

/// The longest name accepted: a generated name adds a suffix (`_recip_rom`, `_lzc_<node>`), and
/// some tools truncate long identifiers in messages.
pub const MAX_LEN: usize = 48;

/// Reserved words of Verilog-2005 (IEEE 1364-2005, Annex B).
#[rustfmt::skip]
pub const VERILOG_2005: &[&str] = &[
    "always", "and", "assign", "automatic", "begin", "buf", "bufif0", "bufif1", "case", "casex",
    "casez", "cell", "cmos", "config", "deassign", "default", "defparam", "design", "disable",
    "edge", "else", "end", "endcase", "endconfig", "endfunction", "endgenerate", "endmodule",
    "endprimitive", "endspecify", "endtable", "endtask", "event", "for", "force", "forever",
    "fork", "function", "generate", "genvar", "highz0", "highz1", "if", "ifnone", "incdir",
    "include", "initial", "inout", "input", "instance", "integer", "join", "large", "liblist",
    "library", "localparam", "macromodule", "medium", "module", "nand", "negedge", "nmos", "nor",
    "noshowcancelled", "not", "notif0", "notif1", "or", "output", "parameter", "pmos", "posedge",
    "primitive", "pull0", "pull1", "pulldown", "pullup", "pulsestyle_ondetect",
    "pulsestyle_onevent", "rcmos", "real", "realtime", "reg", "release", "repeat", "rnmos",
    "rpmos", "rtran", "rtranif0", "rtranif1", "scalared", "showcancelled", "signed", "small",
    "specify", "specparam", "strong0", "strong1", "supply0", "supply1", "table", "task", "time",
    "tran", "tranif0", "tranif1", "tri", "tri0", "tri1", "triand", "trior", "trireg", "unsigned",
    "use", "uwire", "vectored", "wait", "wand", "weak0", "weak1", "while", "wire", "wor", "xnor",
    "xor",
];

/// The reserved words SystemVerilog (IEEE 1800-2017, Annex B) adds to [`VERILOG_2005`].
#[rustfmt::skip]
pub const SYSTEMVERILOG_2017: &[&str] = &[
    "accept_on", "alias", "always_comb", "always_ff", "always_latch", "assert", "assume", "before",
    "bind", "bins", "binsof", "bit", "break", "byte", "chandle", "checker", "class", "clocking",
    "const", "constraint", "context", "continue", "cover", "covergroup", "coverpoint", "cross",
    "dist", "do", "endchecker", "endclass", "endclocking", "endgroup", "endinterface",
    "endpackage", "endprogram", "endproperty", "endsequence", "enum", "eventually", "expect",
    "export", "extends", "extern", "final", "first_match", "foreach", "forkjoin", "global", "iff",
    "ignore_bins", "illegal_bins", "implements", "implies", "import", "inside", "int",
    "interconnect", "interface", "intersect", "join_any", "join_none", "let", "local", "logic",
    "longint", "matches", "modport", "nettype", "new", "nexttime", "null", "package", "packed",
    "priority", "program", "property", "protected", "pure", "rand", "randc", "randcase",
    "randsequence", "ref", "reject_on", "restrict", "return", "s_always", "s_eventually",
    "s_nexttime", "s_until", "s_until_with", "sequence", "shortint", "shortreal", "soft", "solve",
    "static", "string", "strong", "struct", "super", "sync_accept_on", "sync_reject_on", "tagged",
    "this", "throughout", "timeprecision", "timeunit", "type", "typedef", "union", "unique",
    "unique0", "until", "until_with", "untyped", "var", "virtual", "void", "wait_order", "weak",
    "wildcard", "with", "within",
];

/// Reserved words of VHDL-2008 (IEEE 1076-2008, §15.10), lower case; VHDL ignores case.
#[rustfmt::skip]
pub const VHDL_2008: &[&str] = &[
    "abs", "access", "after", "alias", "all", "and", "architecture", "array", "assert", "assume",
    "assume_guarantee", "attribute", "begin", "block", "body", "buffer", "bus", "case",
    "component", "configuration", "constant", "context", "cover", "default", "disconnect",
    "downto", "else", "elsif", "end", "entity", "exit", "fairness", "file", "for", "force",
    "function", "generate", "generic", "group", "guarded", "if", "impure", "in", "inertial",
    "inout", "is", "label", "library", "linkage", "literal", "loop", "map", "mod", "nand", "new",
    "next", "nor", "not", "null", "of", "on", "open", "or", "others", "out", "package",
    "parameter", "port", "postponed", "procedure", "process", "property", "protected", "pure",
    "range", "record", "register", "reject", "release", "rem", "report", "restrict",
    "restrict_guarantee", "return", "rol", "ror", "select", "sequence", "severity", "shared",
    "signal", "sla", "sll", "sra", "srl", "strong", "subtype", "then", "to", "transport", "type",
    "unaffected", "units", "until", "use", "variable", "vmode", "vprop", "vunit", "wait", "when",
    "while", "with", "xnor", "xor",
];

/// Modules the tool itself compiles beside the design under fixed names: the co-simulation's
/// Icarus testbench and the sweep's baseline testbench.
const FIXED_MODULES: &[&str] = &["cosim_tb", "baseline_tb"];

/// The languages in which `name` is a reserved word (empty when it is none): Verilog and
/// SystemVerilog compare case-sensitively, VHDL ignores case.
pub fn reserved_in(name: &str) -> Vec<&'static str> {
    let mut langs = Vec::new();
    if VERILOG_2005.contains(&name) {
        langs.push("Verilog-2005");
    }
    if VERILOG_2005.contains(&name) || SYSTEMVERILOG_2017.contains(&name) {
        langs.push("SystemVerilog-2017");
    }
    if VHDL_2008.contains(&name.to_ascii_lowercase().as_str()) {
        langs.push("VHDL-2008");
    }
    langs
}

/// Whether `name` is an identifier in both Verilog and VHDL: a letter, then letters, digits and
/// underscores, no two underscores in a row and none last (VHDL's basic identifier; Verilog's
/// `$` and leading `_` are left out).
pub fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !name.contains("__")
        && !name.ends_with('_')
}

/// The generated module `name` would collide with, if any: a fixed module, or the shape of a
/// name the generator derives from another top (`tb_<top>`, `<top>_core`, `<top>_recip_rom`,
/// `<top>_lzc`, `<top>_lzc_<node>`), so two configurations can share one design.
pub fn generated_shape(name: &str) -> Option<&'static str> {
    let lower = name.to_ascii_lowercase();
    if FIXED_MODULES.contains(&lower.as_str()) {
        return Some("a module the co-simulation compiles beside the design");
    }
    if lower.starts_with("tb_") {
        return Some("tb_<top> is the kit's testbench");
    }
    if lower.ends_with("_core") {
        return Some("<top>_core is the pipeline inside the AXI4-Stream wrapper");
    }
    if lower.ends_with("_recip_rom") {
        return Some("<top>_recip_rom is the reciprocal seed table");
    }
    if lower.ends_with("_lzc") || lower.contains("_lzc_") {
        return Some("<top>_lzc and <top>_lzc_<node> are the leading-zero counters");
    }
    if super::emit::PORTS.contains(&lower.as_str()) {
        return Some("the design's ports take it");
    }
    None
}

/// Checks a user-given name of the design given by `flag`: one line naming the flag and why.
pub fn check(flag: &str, name: &str) -> Result<(), InputError> {
    if !is_identifier(name) || name.len() > MAX_LEN {
        return Err(InputError::new(
            flag,
            name,
            format!(
                "an identifier of both Verilog and VHDL of at most {MAX_LEN} characters: a letter, \
                 then letters, digits or _, no __ and no _ last"
            ),
        ));
    }
    let langs = reserved_in(name);
    if !langs.is_empty() {
        return Err(InputError::new(
            flag,
            name,
            format!(
                "not a reserved word of Verilog-2005, SystemVerilog-2017 or VHDL-2008; this one \
                 is reserved in {}",
                langs.join(" and ")
            ),
        ));
    }
    if let Some(why) = generated_shape(name) {
        return Err(InputError::new(
            flag,
            name,
            format!("a name no generated module takes ({why})"),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lists_are_the_standards_sizes() {
        // 1364-2005 Annex B; 1800-2017 Annex B (248 with 1364's); 1076-2008 §15.10.
        assert_eq!(VERILOG_2005.len(), 124);
        assert_eq!(VERILOG_2005.len() + SYSTEMVERILOG_2017.len(), 248);
        assert_eq!(VHDL_2008.len(), 115);
        for list in [VERILOG_2005, SYSTEMVERILOG_2017, VHDL_2008] {
            assert!(list.windows(2).all(|w| w[0] < w[1]), "sorted, no duplicate");
        }
        assert!(SYSTEMVERILOG_2017.iter().all(|w| !VERILOG_2005.contains(w)));
    }

    #[test]
    fn keywords_identifiers_and_generated_names() {
        for bad in [
            "module",
            "wire",
            "logic",
            "entity",
            "ENTITY",
            "Signal",
            "_x",
            "a__b",
            "x_",
            "9a",
            "a$b",
            "tb_lobe",
            "lobe_core",
            "lobe_lzc",
            "lobe_lzc_m",
            "lobe_recip_rom",
            "cosim_tb",
            "clk",
            "",
        ] {
            assert!(check("--top", bad).is_err(), "{bad}");
        }
        for good in [
            "schlick_unit",
            "lobe10",
            "Module",
            "Wire",
            "lzc",
            "core",
            "a_b_c",
        ] {
            assert!(check("--top", good).is_ok(), "{good}");
        }
        // Verilog is case-sensitive, VHDL is not.
        assert_eq!(reserved_in("Module"), Vec::<&str>::new());
        assert_eq!(reserved_in("Entity"), vec!["VHDL-2008"]);
        assert_eq!(
            reserved_in("wire"),
            vec!["Verilog-2005", "SystemVerilog-2017"]
        );
    }
}
