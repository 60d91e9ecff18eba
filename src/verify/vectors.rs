//! Test vectors (docs/math.md §7): inputs, every stage's value and the output, from the bit-accurate
//! model, one vector per line in hex.
//!
//! Line 1 names the format and the full configuration:
//! `# schlick-rtl-vectors v1 hash=… bits=… form=… n_min=… n_max=… n_frac_bits=… overrides=…
//! latency=… count=… columns=name:format,…`; then one line per vector, the columns in that
//! order, lower-case hex without prefix, separated by one space. The same configuration and
//! selection give a byte-identical file.

use crate::datapath::{Config, Datapath, Format};
use crate::error::InputError;
use crate::rtl::RtlOptions;
use crate::verify::contract::{self, Input};
use crate::verify::energy;
use rayon::prelude::*;
use std::io::Write;
use std::path::Path;

/// Widest W for which every c code may be enumerated.
pub const MAX_EXHAUSTIVE_BITS: u32 = 20;
/// Most vectors an exhaustive default n list may produce before it falls back to the hard
/// exponents.
const EXHAUSTIVE_DEFAULT_LIMIT: u64 = 1 << 20;

/// The name of the output's column, whatever the schedule (the output's register is named
/// after its stage in the RTL).
pub const OUT_COLUMN: &str = "out";

/// One column of a vectors file.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// `c`, `n`, `coef`, `out` (the output), or a stage register's name `<stage>_<signal>`.
    pub name: String,
    /// The RTL register it holds, for register columns (the output's is `p<L>_out`).
    pub register: Option<String>,
    /// The graph node it holds, for register columns.
    pub node: Option<crate::datapath::graph::NodeId>,
    /// The 0-based stage that registers it, for stage columns.
    pub stage: Option<usize>,
    /// Its format.
    pub format: Format,
}

/// The columns of a datapath's vectors: the three inputs, then every registered signal in
/// pipeline order (the output last).
pub fn columns(dp: &Datapath) -> Vec<Column> {
    let mut cols = vec![
        Column {
            name: "c".into(),
            register: None,
            node: None,
            stage: None,
            format: dp.c,
        },
        Column {
            name: "n".into(),
            register: None,
            node: None,
            stage: None,
            format: dp.n,
        },
        Column {
            name: "coef".into(),
            register: None,
            node: None,
            stage: None,
            format: dp.coef,
        },
    ];
    for (register, node, format, level) in crate::rtl::registers(&dp.graph) {
        let name = if node == dp.graph.output {
            OUT_COLUMN.to_string()
        } else {
            register.clone()
        };
        cols.push(Column {
            name,
            register: Some(register),
            node: Some(node),
            stage: Some(level as usize - 1),
            format,
        });
    }
    cols
}

/// Which inputs a vectors file holds.
#[derive(Clone, Debug, PartialEq)]
pub enum Selection {
    /// Every c code for each exponent code in the list, with the unit's coefficient of that n.
    Exhaustive {
        /// Raw exponent codes.
        ns: Vec<u64>,
    },
    /// The hard cases and `count` random inputs from `contract::random_inputs`.
    Random {
        /// How many random inputs.
        count: u64,
        /// Seed.
        seed: u64,
    },
    /// The hard cases of docs/math.md §6 (`contract::hard_cases`).
    Hard,
}

/// The default exponent list of an exhaustive run: every n when that stays below 2^20
/// vectors, otherwise n_min, 2, n_max/2, n_max − 1 and n_max.
pub fn default_exhaustive_ns(dp: &Datapath) -> Vec<u64> {
    let cfg = &dp.config;
    let codes = (1u64 << cfg.bits) + 1;
    let step = 1u64 << cfg.n_frac;
    let lo = (cfg.n_min as u64) << cfg.n_frac;
    let hi = (cfg.n_max as u64) << cfg.n_frac;
    let count = (hi - lo) / step + 1;
    if codes * count <= EXHAUSTIVE_DEFAULT_LIMIT {
        return (lo..=hi).step_by(step as usize).collect();
    }
    let mut ns: Vec<u64> = [cfg.n_min, 2, cfg.n_max / 2, cfg.n_max - 1, cfg.n_max]
        .iter()
        .map(|&n| ((n as u64) << cfg.n_frac).clamp(lo, hi))
        .collect();
    ns.sort_unstable();
    ns.dedup();
    ns
}

/// The inputs of a selection. Exhaustive selections need W ≤ 20.
pub fn inputs(dp: &Datapath, selection: &Selection) -> Result<Vec<Input>, InputError> {
    match selection {
        Selection::Hard => Ok(contract::hard_cases(dp)),
        Selection::Random { count, seed } => {
            let mut all = contract::hard_cases(dp);
            all.extend(contract::random_inputs(dp, *count, *seed));
            Ok(all)
        }
        Selection::Exhaustive { ns } => {
            if dp.config.bits > MAX_EXHAUSTIVE_BITS {
                return Err(InputError::new(
                    "--exhaustive --bits",
                    dp.config.bits,
                    format!("6..={MAX_EXHAUSTIVE_BITS} (use --random K or --hard above)"),
                ));
            }
            let one = 1u64 << dp.config.bits;
            let mut all = Vec::with_capacity(ns.len() * (one as usize + 1));
            for &n in ns {
                let coef = energy::unit_coefficient(dp, n).unit.raw;
                all.extend((0..=one).map(|c| Input { c, n, coef }));
            }
            Ok(all)
        }
    }
}

/// Applies the design's constants to inputs: a constant coefficient or exponent replaces the
/// input's own, and a design without the coefficient multiplier sees coef = 1.0.
pub fn apply_options(dp: &Datapath, options: &RtlOptions, inputs: &mut [Input]) {
    for input in inputs {
        input.coef = options.effective_coef(dp, input.coef);
        input.n = options.effective_n(input.n);
    }
}

/// The version of the vectors format this build writes. Version 1 named the output's column
/// after its register (`p<L>_out`); version 2 names it [`OUT_COLUMN`].
pub const VERSION: u32 = 2;

/// The versions this build reads.
pub const READS: [u32; 2] = [1, 2];

/// The fields of the header line, in the order written: `KEY=VALUE` tokens after
/// `# schlick-rtl-vectors v<VERSION>`, a string's value as is, any other value as compact JSON.
/// The header's schema (`schemas/vectors.v<N>.schema.json`) is generated from this type.
#[derive(Clone, Debug, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct HeaderFields {
    /// The configuration hash.
    pub hash: String,
    /// W.
    pub bits: u32,
    /// The lobe's form: `integral` or `printed`.
    pub form: String,
    /// The smallest exponent.
    pub n_min: u32,
    /// The largest exponent.
    pub n_max: u32,
    /// Fraction bits of n.
    pub n_frac_bits: u32,
    /// The width overrides, as compact JSON (`null` for the width rule's own).
    pub overrides: String,
    /// The target whose delays scheduled the design.
    pub target: String,
    /// The pipeline choice: `auto`, `min` or `<F>MHz`.
    pub pipeline: String,
    /// The reciprocal method.
    pub reciprocal: String,
    /// The output format.
    pub output: String,
    /// The design variant: `n=port|<code>,coef=port|<code>|none`.
    pub variant: String,
    /// Pipeline latency, cycles.
    pub latency: u32,
    /// Vector lines that follow.
    pub count: usize,
    /// The columns in line order, `name:format`, comma-separated: `c`, `n`, `coef`, the stage
    /// registers, `out` last.
    pub columns: String,
}

/// The header's fields for a datapath and a vector count.
pub fn header_fields(dp: &Datapath, count: usize) -> HeaderFields {
    let cfg = &dp.config;
    HeaderFields {
        hash: dp.hash.clone(),
        bits: cfg.bits,
        form: cfg.form.name().into(),
        n_min: cfg.n_min,
        n_max: cfg.n_max,
        n_frac_bits: cfg.n_frac,
        overrides: serde_json::to_string(&cfg.overrides).expect("overrides serialize"),
        target: cfg.target.name().into(),
        pipeline: cfg.pipeline.token(),
        reciprocal: cfg.reciprocal.name().into(),
        output: cfg.output.name().into(),
        variant: dp.graph.variant.token(),
        latency: dp.latency(),
        count,
        columns: column_list(dp, VERSION).join(","),
    }
}

/// The header line (without newline).
pub fn header(dp: &Datapath, count: usize) -> String {
    let mut line = format!("{MAGIC} v{VERSION}");
    for (key, value) in crate::formats::ordered_fields(&header_fields(dp, count)) {
        let text = match value {
            serde_json::Value::String(s) => s,
            other => other.to_string(),
        };
        line += &format!(" {key}={text}");
    }
    line
}

/// The columns as a header of `version` names them, `name:format`.
pub fn column_list(dp: &Datapath, version: u32) -> Vec<String> {
    columns(dp)
        .iter()
        .map(|c| {
            let name = match (&c.register, version) {
                (Some(register), 1) => register,
                _ => &c.name,
            };
            format!("{name}:{}", c.format.notation())
        })
        .collect()
}

/// A model value that does not fit its own format: the range analysis is wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RangeViolation {
    /// Vector index.
    pub index: usize,
    /// Column name.
    pub column: String,
    /// The value (hex).
    pub value: String,
}

impl std::fmt::Display for RangeViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "vector {}: model value 0x{} of {} exceeds its format",
            self.index, self.value, self.column
        )
    }
}

/// The values of one vector, column by column.
pub fn row(dp: &Datapath, input: Input) -> Vec<u128> {
    let values = crate::datapath::model::evaluate_nodes(&dp.plan, input.c, input.n, input.coef);
    let mut out = vec![input.c as u128, input.n as u128, input.coef as u128];
    out.extend(
        crate::rtl::registers(&dp.graph)
            .into_iter()
            .map(|(_, node, _, _)| values[node]),
    );
    out
}

/// Renders one vector line (with newline), checking that every value fits its column.
fn line(
    dp: &Datapath,
    cols: &[Column],
    index: usize,
    input: Input,
) -> Result<String, RangeViolation> {
    let values = row(dp, input);
    let mut text = String::with_capacity(values.len() * 12);
    for (i, (v, col)) in values.iter().zip(cols).enumerate() {
        if *v > col.format.max_raw() {
            return Err(RangeViolation {
                index,
                column: col.name.clone(),
                value: format!("{v:x}"),
            });
        }
        if i > 0 {
            text.push(' ');
        }
        use std::fmt::Write as _;
        let _ = write!(text, "{v:x}");
    }
    text.push('\n');
    Ok(text)
}

/// Writes the whole vectors text (header and lines) to `out`; lines are computed in parallel,
/// written in order.
pub fn write_to(dp: &Datapath, inputs: &[Input], out: &mut impl Write) -> Result<(), VectorsError> {
    let cols = columns(dp);
    writeln!(out, "{}", header(dp, inputs.len()))?;
    for (chunk_index, chunk) in inputs.chunks(1 << 16).enumerate() {
        let base = chunk_index << 16;
        let lines: Result<Vec<String>, RangeViolation> = chunk
            .par_iter()
            .enumerate()
            .map(|(i, &input)| line(dp, &cols, base + i, input))
            .collect();
        for l in lines.map_err(VectorsError::Range)? {
            out.write_all(l.as_bytes())?;
        }
    }
    Ok(())
}

/// A failure writing vectors.
#[derive(Debug)]
pub enum VectorsError {
    /// A model value outside its format.
    Range(RangeViolation),
    /// I/O.
    Io(std::io::Error),
}

impl std::fmt::Display for VectorsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            VectorsError::Range(r) => write!(f, "range analysis violated: {r}"),
            VectorsError::Io(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for VectorsError {}

impl From<std::io::Error> for VectorsError {
    fn from(e: std::io::Error) -> Self {
        VectorsError::Io(e)
    }
}

/// Writes a vectors file atomically: to a temporary file in the same directory (created if
/// missing), then renamed; the file gets the ordinary mode (0666 less the umask).
pub fn write_file(dp: &Datapath, inputs: &[Input], path: &Path) -> Result<(), VectorsError> {
    if let Some(dir) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        crate::fsutil::create_dir_all(dir)?;
    }
    crate::fsutil::write_atomic_with(path, |w| write_to(dp, inputs, w))
}

/// Reads a vectors file back: the header line and the values of each line.
pub fn read(path: &Path) -> std::io::Result<(String, Vec<Vec<u128>>)> {
    let text = std::fs::read_to_string(path)?;
    let mut lines = text.lines();
    let header = lines.next().unwrap_or_default().to_string();
    let rows = lines
        .map(|l| {
            l.split_whitespace()
                .map(|t| u128::from_str_radix(t, 16).unwrap_or(u128::MAX))
                .collect()
        })
        .collect();
    Ok((header, rows))
}

/// The first words of a vectors file, before ` v<version>`.
pub const MAGIC: &str = "# schlick-rtl-vectors";

/// The first line of a vectors file, parsed: the configuration it was written for.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    /// The format version the file is written in (one of [`READS`]).
    pub version: u32,
    /// The configuration hash the file claims.
    pub hash: String,
    /// The configuration (bits, form, n range, overrides).
    pub config: Config,
    /// The design variant (constant exponent or coefficient) the registers are of.
    pub variant: crate::datapath::graph::Variant,
    /// The pipeline latency the file claims.
    pub latency: u32,
    /// How many vector lines follow.
    pub count: usize,
    /// The columns, `name:format`.
    pub columns: Vec<String>,
}

impl Header {
    /// Parses a header line; the error says what is missing or malformed.
    pub fn parse(line: &str) -> Result<Header, String> {
        let rest = line
            .strip_prefix(MAGIC)
            .and_then(|r| r.strip_prefix(" v"))
            .ok_or_else(|| format!("the first line does not start with `{MAGIC} v{VERSION}`"))?;
        let (version, rest) = rest.split_once(' ').unwrap_or((rest, ""));
        let version: u32 = version
            .parse()
            .ok()
            .filter(|v| READS.contains(v))
            .ok_or_else(|| {
                format!(
                    "the file is vectors format v{version}; this build reads v{}",
                    READS.map(|v| v.to_string()).join(" and v")
                )
            })?;
        let mut fields = std::collections::BTreeMap::new();
        for token in rest.split_whitespace() {
            let (k, v) = token
                .split_once('=')
                .ok_or_else(|| format!("header token `{token}` is not KEY=VALUE"))?;
            fields.insert(k, v);
        }
        let get = |k: &str| {
            fields
                .get(k)
                .copied()
                .ok_or_else(|| format!("the header has no {k}="))
        };
        let num = |k: &str| -> Result<u64, String> {
            get(k)?
                .parse()
                .map_err(|_| format!("header {k}={} is not a number", get(k).unwrap_or("")))
        };
        let form: crate::math::reference::Form = get("form")?.parse().map_err(|_| {
            format!(
                "header form={} is not integral or printed",
                get("form").unwrap_or("")
            )
        })?;
        let overrides = serde_json::from_str(get("overrides")?)
            .map_err(|e| format!("header overrides= is not readable: {e}"))?;
        let small = |k: &str| -> Result<u32, String> {
            u32::try_from(num(k)?).map_err(|_| format!("header {k}= is out of range"))
        };
        Ok(Header {
            version,
            hash: get("hash")?.to_string(),
            config: Config {
                bits: small("bits")?,
                form,
                n_min: small("n_min")?,
                n_max: small("n_max")?,
                n_frac: small("n_frac_bits")?,
                overrides,
                target: match get("target") {
                    Ok(t) => crate::eda::target::Target::parse(t).map_err(|e| e.to_string())?,
                    Err(_) => Default::default(),
                },
                pipeline: match get("pipeline") {
                    Ok(p) => crate::datapath::graph::Pipeline::from_token(p)
                        .ok_or_else(|| format!("header pipeline={p} is not auto, min or <F>MHz"))?,
                    Err(_) => Default::default(),
                },
                reciprocal: match get("reciprocal") {
                    Ok(r) => {
                        crate::datapath::output::Reciprocal::parse(r).map_err(|e| e.to_string())?
                    }
                    Err(_) => Default::default(),
                },
                output: match get("output") {
                    Ok(o) => crate::datapath::output::OutputFormat::parse(o)
                        .map_err(|e| e.to_string())?,
                    Err(_) => Default::default(),
                },
            },
            variant: match get("variant") {
                Ok(v) => crate::datapath::graph::Variant::from_token(v)
                    .ok_or_else(|| format!("header variant={v} is not n=…,coef=…"))?,
                Err(_) => Default::default(),
            },
            latency: small("latency")?,
            count: usize::try_from(num("count")?).map_err(|_| "header count= is too large")?,
            columns: get("columns")?.split(',').map(str::to_string).collect(),
        })
    }
}

/// Checks a whole vectors file before any simulator sees it: the format line, that the
/// configuration it names derives to the hash, latency and columns it claims, that exactly
/// `count` vector lines follow, and that every line holds one hex value per column within the
/// column's width. Returns the header and the datapath of its configuration. Every problem is
/// an [`InputError`] naming the file (and the line).
pub fn check_file(path: &Path) -> Result<(Header, Datapath), InputError> {
    use std::io::BufRead;
    let field = format!("--vectors {}", path.display());
    let legal = "a complete schlick-rtl vectors file, as `schlick-rtl vectors` or `gen` writes it";
    let bad = |what: String| InputError::new(field.clone(), what, legal);
    let file = std::fs::File::open(path).map_err(|e| bad(format!("cannot be read ({e})")))?;
    let mut reader = std::io::BufReader::with_capacity(1 << 20, file);
    let mut first = String::new();
    reader
        .read_line(&mut first)
        .map_err(|e| bad(format!("cannot be read ({e})")))?;
    let header = Header::parse(first.trim_end_matches(['\n', '\r'])).map_err(bad)?;
    let dp = Datapath::new(&header.config)
        .map_err(|e| {
            bad(format!(
                "its header names an invalid configuration ({} = {}: legal {})",
                e.field, e.value, e.legal
            ))
        })?
        .specialize(header.variant);
    if dp.hash != header.hash {
        return Err(bad(format!(
            "header hash={} but its configuration derives hash={}",
            header.hash, dp.hash
        )));
    }
    if dp.latency() != header.latency {
        return Err(bad(format!(
            "header latency={} but its configuration has latency {}",
            header.latency,
            dp.latency()
        )));
    }
    let cols = columns(&dp);
    let expect = column_list(&dp, header.version);
    if expect != header.columns {
        return Err(bad(format!(
            "header columns ({}) differ from its configuration's ({})",
            header.columns.len(),
            expect.len()
        )));
    }
    let mut lines = 0usize;
    let mut text = String::new();
    loop {
        text.clear();
        let got = reader
            .read_line(&mut text)
            .map_err(|e| bad(format!("cannot be read ({e})")))?;
        if got == 0 {
            break;
        }
        lines += 1;
        let at = lines + 1;
        if !text.ends_with('\n') {
            return Err(bad(format!("line {at} is cut off (no newline)")));
        }
        let tokens: Vec<&str> = text.split_whitespace().collect();
        if tokens.len() != cols.len() {
            return Err(bad(format!(
                "line {at} has {} values, the header names {} columns",
                tokens.len(),
                cols.len()
            )));
        }
        for (token, col) in tokens.iter().zip(&cols) {
            let v = u128::from_str_radix(token, 16).map_err(|_| {
                bad(format!(
                    "line {at}, column {}: `{token}` is not hex",
                    col.name
                ))
            })?;
            if v > col.format.max_raw() {
                return Err(bad(format!(
                    "line {at}, column {}: 0x{token} exceeds {}",
                    col.name,
                    col.format.notation()
                )));
            }
        }
    }
    if lines != header.count {
        return Err(bad(format!(
            "{lines} vector lines, the header says count={}",
            header.count
        )));
    }
    if lines == 0 {
        return Err(bad("no vectors".into()));
    }
    Ok((header, dp))
}
