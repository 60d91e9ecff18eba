//! Test vectors (docs/math.md §7): inputs, every stage's value and the output, from the bit-accurate
//! model, one vector per line in hex.
//!
//! Line 1 names the format and the full configuration:
//! `# schlick-rtl-vectors v3 hash=… bits=… form=… n_min=… n_max=… n_frac_bits=… overrides=…
//! … variant=… latency=… count=… columns=name:format,…`; then one line per vector, the columns
//! in that order, lower-case hex without prefix, separated by one space. The same
//! configuration and selection give a byte-identical file. Files are written as a stream
//! (constant memory) and read back line by line; [`check_file`] checks every line's expected
//! values against the model before a simulator sees them.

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

/// Most vectors one file may hold, 2^26 (docs/usage.md): at W = 16 every c code of 1023
/// exponents. A larger request is refused up front rather than running for hours.
pub const MAX_VECTORS: u64 = 1 << 26;

/// How many vectors a selection gives, without making them.
pub fn count(dp: &Datapath, selection: &Selection) -> u64 {
    match selection {
        Selection::Hard => contract::hard_cases(dp).len() as u64,
        Selection::Random { count, .. } => {
            (contract::hard_cases(dp).len() as u64).saturating_add(*count)
        }
        Selection::Exhaustive { ns } => {
            (ns.len() as u64).saturating_mul((1u64 << dp.config.bits.min(63)) + 1)
        }
    }
}

/// Checks that a selection can be made: exhaustive selections need W ≤ 20, and no selection
/// may give more than [`MAX_VECTORS`]. Returns its count.
pub fn check_selection(dp: &Datapath, selection: &Selection) -> Result<u64, InputError> {
    if let Selection::Exhaustive { .. } = selection
        && dp.config.bits > MAX_EXHAUSTIVE_BITS
    {
        return Err(InputError::new(
            "--exhaustive --bits",
            dp.config.bits,
            format!("6..={MAX_EXHAUSTIVE_BITS} (use --random K or --hard above)"),
        ));
    }
    let total = count(dp, selection);
    if total <= MAX_VECTORS {
        return Ok(total);
    }
    let hard = contract::hard_cases(dp).len() as u64;
    Err(match selection {
        Selection::Random { count, .. } => InputError::new(
            "--random",
            count,
            format!(
                "0..={} here: a vectors file holds at most 2^26 = {MAX_VECTORS} vectors, \
                 {hard} of them the hard cases (docs/usage.md)",
                MAX_VECTORS - hard
            ),
        ),
        Selection::Exhaustive { ns } => InputError::new(
            "--n",
            format!("{} exponents ({total} vectors)", ns.len()),
            format!(
                "at most {} exponents at W={}: a vectors file holds at most 2^26 = \
                 {MAX_VECTORS} vectors (docs/usage.md)",
                MAX_VECTORS / ((1u64 << dp.config.bits) + 1),
                dp.config.bits
            ),
        ),
        Selection::Hard => InputError::new("--hard", total, "at most 2^26 vectors"),
    })
}

/// The inputs of a selection one at a time, in file order (after [`check_selection`]).
pub fn stream<'a>(
    dp: &'a Datapath,
    selection: &'a Selection,
) -> Result<Box<dyn Iterator<Item = Input> + Send + 'a>, InputError> {
    check_selection(dp, selection)?;
    Ok(match selection {
        Selection::Hard => Box::new(contract::hard_cases(dp).into_iter()),
        Selection::Random { count, seed } => Box::new(
            contract::hard_cases(dp)
                .into_iter()
                .chain(contract::random_stream(dp, *count, *seed)),
        ),
        Selection::Exhaustive { ns } => {
            let one = 1u64 << dp.config.bits;
            Box::new(ns.iter().flat_map(move |&n| {
                let coef = energy::unit_coefficient(dp, n).unit.raw;
                (0..=one).map(move |c| Input { c, n, coef })
            }))
        }
    })
}

/// [`stream`] as the design of `options` sees the inputs (see [`applied`]).
pub fn design_stream<'a>(
    dp: &'a Datapath,
    options: &'a RtlOptions,
    selection: &'a Selection,
) -> Result<Box<dyn Iterator<Item = Input> + Send + 'a>, InputError> {
    Ok(Box::new(
        stream(dp, selection)?.map(move |i| applied(dp, options, i)),
    ))
}

/// The inputs of a selection, in memory (see [`stream`] for large ones).
pub fn inputs(dp: &Datapath, selection: &Selection) -> Result<Vec<Input>, InputError> {
    Ok(stream(dp, selection)?.collect())
}

/// Bytes one vector line takes at most: every column's hex digits, the spaces and the newline.
pub fn line_bytes(dp: &Datapath) -> u64 {
    let cols = columns(dp);
    cols.iter()
        .map(|c| c.format.width().div_ceil(4) as u64 + 1)
        .sum()
}

/// Refuses up front an output of about `bytes` at `path` that the free space of its file
/// system cannot take: one line naming `field` (the output's flag) and the path.
pub fn check_room(field: &str, path: &Path, bytes: u64) -> Result<(), InputError> {
    let Ok(free) = crate::fsutil::free_bytes(path) else {
        return Ok(()); // unknown: the write itself reports a full disk, naming the path
    };
    if bytes <= free {
        return Ok(());
    }
    let gb = |b: u64| b as f64 / 1e9;
    Err(InputError::new(
        field,
        path.display(),
        format!(
            "a file system with room for the output: it needs about {:.2} GB, {:.2} GB are free \
             (use fewer vectors, or another place)",
            gb(bytes),
            gb(free)
        ),
    ))
}

/// Applies the design's constants to inputs: a constant coefficient or exponent replaces the
/// input's own, and a design without the coefficient multiplier sees coef = 1.0.
pub fn apply_options(dp: &Datapath, options: &RtlOptions, inputs: &mut [Input]) {
    for input in inputs {
        *input = applied(dp, options, *input);
    }
}

/// One input as the design sees it (see [`apply_options`]).
pub fn applied(dp: &Datapath, options: &RtlOptions, input: Input) -> Input {
    Input {
        c: input.c,
        n: options.effective_n(input.n),
        coef: options.effective_coef(dp, input.coef),
    }
}

/// The version of the vectors format this build writes. Version 1 named the output's column
/// after its register (`p<L>_out`); version 2 names it [`OUT_COLUMN`]; version 3 records the
/// design's variant as generated (`gen --coef const` wrote `coef=port` in version 2).
pub const VERSION: u32 = 3;

/// The versions this build reads.
pub const READS: [u32; 3] = [1, 2, 3];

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
    /// The variant of the design the lines are of: `n=port|0x<code>,coef=port|0x<code>|one`
    /// (`coef=0x<code>` for a constant-coefficient design, as `gen --coef const` writes).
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
    write_stream(dp, inputs.len() as u64, inputs.iter().copied(), out)
}

/// Inputs taken from a stream at a time: the memory a streamed write holds.
const CHUNK: usize = 1 << 16;

/// Writes the header (for `count` vectors) and one line per input of `inputs`, which yields
/// exactly `count`: chunk by chunk, computed in parallel and written in order, so memory stays
/// constant whatever the count.
pub fn write_stream(
    dp: &Datapath,
    count: u64,
    inputs: impl Iterator<Item = Input>,
    out: &mut impl Write,
) -> Result<(), VectorsError> {
    let cols = columns(dp);
    writeln!(out, "{}", header(dp, count as usize))?;
    let mut inputs = inputs.peekable();
    let mut base = 0usize;
    let mut chunk = Vec::with_capacity(CHUNK);
    while inputs.peek().is_some() {
        chunk.clear();
        chunk.extend(inputs.by_ref().take(CHUNK));
        let lines: Result<Vec<String>, RangeViolation> = chunk
            .par_iter()
            .enumerate()
            .map(|(i, &input)| line(dp, &cols, base + i, input))
            .collect();
        for l in lines.map_err(VectorsError::Range)? {
            out.write_all(l.as_bytes())?;
        }
        base += chunk.len();
    }
    debug_assert_eq!(
        base as u64, count,
        "the stream yields the count of the header"
    );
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
    write_file_stream(dp, inputs.len() as u64, inputs.iter().copied(), path)
}

/// [`write_file`] of a stream of `count` inputs (see [`write_stream`]), through
/// [`crate::fsutil::write_atomic_with`]'s staged temporary file.
pub fn write_file_stream(
    dp: &Datapath,
    count: u64,
    inputs: impl Iterator<Item = Input>,
    path: &Path,
) -> Result<(), VectorsError> {
    if let Some(dir) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        crate::fsutil::create_dir_all(dir)?;
    }
    crate::fsutil::write_atomic_with(path, |w| write_stream(dp, count, inputs, w))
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
                let read: Vec<String> = READS.iter().map(|v| format!("v{v}")).collect();
                let (last, rest) = read.split_last().expect("versions");
                format!(
                    "the file is vectors format v{version}; this build reads {} and {last}",
                    rest.join(", ")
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
/// `count` vector lines follow, that every line holds one hex value per column within the
/// column's width and inputs within their range, and that every expected value (the stage
/// columns and `out`) is the model's for the line's inputs — so a simulator's mismatch
/// always means the RTL. Returns the header and the datapath of its configuration. Every
/// problem is an [`InputError`] naming the file (and the line: `FILE:LINE: expected out 0x…
/// but the model gives 0x… for c=…`).
pub fn check_file(path: &Path) -> Result<(Header, Datapath), InputError> {
    check(path, true)
}

/// [`check_file`] but for the model's values: for files the model has just written.
pub fn check_structure(path: &Path) -> Result<(Header, Datapath), InputError> {
    check(path, false)
}

/// The header of a vectors file, checked (format, configuration, hash, latency, columns),
/// without reading its lines: for checking flags against it before the whole file.
pub fn check_header(path: &Path) -> Result<(Header, Datapath), InputError> {
    let mut reader = open(path)?;
    read_header(path, &mut reader)
}

/// The one-line error of a malformed file.
fn malformed(path: &Path, what: String) -> InputError {
    InputError::new(
        format!("--vectors {}", path.display()),
        what,
        "a complete schlick-rtl vectors file, as `schlick-rtl vectors` or `gen` writes it",
    )
}

fn open(path: &Path) -> Result<std::io::BufReader<std::fs::File>, InputError> {
    let file =
        std::fs::File::open(path).map_err(|e| malformed(path, format!("cannot be read ({e})")))?;
    Ok(std::io::BufReader::with_capacity(1 << 20, file))
}

fn read_header(
    path: &Path,
    reader: &mut impl std::io::BufRead,
) -> Result<(Header, Datapath), InputError> {
    let bad = |what: String| malformed(path, what);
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
    let expect = column_list(&dp, header.version);
    if expect != header.columns {
        return Err(bad(format!(
            "header columns ({}) differ from its configuration's ({})",
            header.columns.len(),
            expect.len()
        )));
    }
    Ok((header, dp))
}

/// Checks one vector line (`at`: its 1-based line number in the file).
fn check_line(
    path: &Path,
    dp: &Datapath,
    cols: &[Column],
    at: usize,
    text: &str,
    model: bool,
) -> Result<(), InputError> {
    let bad = |what: String| malformed(path, what);
    if !text.ends_with('\n') {
        return Err(bad(format!("line {at} is cut off (no newline)")));
    }
    let mut values = Vec::with_capacity(cols.len());
    for token in text.split_whitespace() {
        let Some(col) = cols.get(values.len()) else {
            break;
        };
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
        values.push(v);
    }
    let found = text.split_whitespace().count();
    if found != cols.len() {
        return Err(bad(format!(
            "line {at} has {found} values, the header names {} columns",
            cols.len()
        )));
    }
    let cfg = &dp.config;
    let one = 1u128 << cfg.bits;
    let (n_lo, n_hi) = (
        (cfg.n_min as u128) << cfg.n_frac,
        (cfg.n_max as u128) << cfg.n_frac,
    );
    if values[0] > one {
        return Err(bad(format!(
            "line {at}: c=0x{:x} is above 1.0 (0x{one:x})",
            values[0]
        )));
    }
    if !(n_lo..=n_hi).contains(&values[1]) {
        return Err(bad(format!(
            "line {at}: n=0x{:x} is outside 0x{n_lo:x}..=0x{n_hi:x} (n {}..={})",
            values[1], cfg.n_min, cfg.n_max
        )));
    }
    if !model {
        return Ok(());
    }
    let input = Input {
        c: values[0] as u64,
        n: values[1] as u64,
        coef: values[2] as u64,
    };
    let expected = row(dp, input);
    // The first disagreeing column, the output first: it is what a reader checks.
    let order = std::iter::once(cols.len() - 1).chain(3..cols.len() - 1);
    for k in order {
        if values[k] != expected[k] {
            return Err(InputError::described(
                format!("{}:{at}", path.display()),
                format!(
                    "expected {} 0x{:x} but the model gives 0x{:x} for c=0x{:x},n=0x{:x},coef=0x{:x} \
                     (the file is wrong, not the RTL: write it again with `schlick-rtl vectors`)",
                    cols[k].name, values[k], expected[k], input.c, input.n, input.coef
                ),
            ));
        }
    }
    Ok(())
}

fn check(path: &Path, model: bool) -> Result<(Header, Datapath), InputError> {
    use std::io::BufRead;
    let bad = |what: String| malformed(path, what);
    let mut reader = open(path)?;
    let (header, dp) = read_header(path, &mut reader)?;
    let cols = columns(&dp);
    let mut lines = 0usize;
    let mut chunk: Vec<String> = Vec::with_capacity(CHUNK);
    loop {
        // A chunk of lines at a time, checked in parallel; the first bad line in file order is
        // the one reported.
        let mut used = 0;
        while used < CHUNK {
            if chunk.len() <= used {
                chunk.push(String::new());
            }
            let text = &mut chunk[used];
            text.clear();
            let got = reader
                .read_line(text)
                .map_err(|e| bad(format!("cannot be read ({e})")))?;
            if got == 0 {
                break;
            }
            used += 1;
        }
        let first = lines + 2;
        if let Some(e) = chunk[..used]
            .par_iter()
            .enumerate()
            .find_map_first(|(i, text)| check_line(path, &dp, &cols, first + i, text, model).err())
        {
            return Err(e);
        }
        lines += used;
        if used < CHUNK {
            break;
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

/// Refuses a vectors file whose header records another design variant than `ours` (the
/// command line's): one line naming the flag (`--coef`, `--coef-value`) and the header's value.
pub fn check_variant(
    header: &Header,
    dp: &Datapath,
    path: &Path,
    ours: crate::datapath::graph::Variant,
) -> Result<(), InputError> {
    use crate::datapath::graph::CoefSource;
    let theirs = header.variant;
    if theirs == ours {
        return Ok(());
    }
    let file = path.display();
    let value = |raw: u64| dp.coef.value(raw as u128);
    Err(match (ours.coef, theirs.coef) {
        (CoefSource::Port, CoefSource::Constant(raw)) => InputError::new(
            "--coef",
            "input",
            format!(
                "const (the header of {file} records a constant-coefficient design, \
                 coef=0x{raw:x} = {}; give --coef const with the same --coef-value)",
                value(raw)
            ),
        ),
        (CoefSource::Constant(a), CoefSource::Constant(b)) => InputError::new(
            "--coef-value",
            format!("{} (0x{a:x})", value(a)),
            format!(
                "{} (0x{b:x}), the constant the header of {file} records",
                value(b)
            ),
        ),
        (CoefSource::Constant(_), CoefSource::Port) => InputError::new(
            "--coef",
            "const",
            format!("input (the header of {file} records the coef_in port design)"),
        ),
        _ => InputError::new(
            "--coef",
            ours.token(),
            format!(
                "the design the header of {file} records ({})",
                theirs.token()
            ),
        ),
    })
}
