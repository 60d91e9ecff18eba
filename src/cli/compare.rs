//! `schlick-rtl compare`: the modified lobe beside Phong, Schlick and Gauss, measured.

use super::common::{ConfigArgs, DatapathArgs, LobeArgs, parse_n_list, print_json};
use super::{Failure, Output};
use crate::compare::{self, PhongMatch, Row};
use crate::error::InputError;
use crate::fsutil;
use crate::math::reference::Form;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Largest Phong exponent `--phong-n` accepts.
const PHONG_N_MAX: f64 = 1e6;

/// Arguments of `compare`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Exponents: a list `10,100,1000`, a range `1..1023` (inclusive), or both.
    #[arg(long, default_value = "10,100,1000")]
    n: String,
    /// The modified lobe's form, and the unit's largest exponent (bounds --n and the
    /// --phong-n search).
    #[command(flatten)]
    lobe: LobeArgs,
    /// Instead: the unit's integer exponent whose half-width matches cos^N ψ (N in [1, 1e6]).
    #[arg(long, value_name = "N", conflicts_with = "n")]
    phong_n: Option<String>,
    /// Write the plots (SVG and PNG) into this directory.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// What `compare --json` prints: the lobes side by side at each n.
#[derive(Serialize, schemars::JsonSchema)]
pub struct Report<'a> {
    form: &'static str,
    angle: &'static str,
    rows: &'a [Row],
    #[serde(skip_serializing_if = "Vec::is_empty")]
    files: Vec<String>,
}

impl crate::formats::PublicFormat for Report<'_> {
    const NAME: &'static str = "compare";
    const VERSION: u32 = 1;
}

/// What the angle is, in words (also in the JSON).
const ANGLE: &str = "psi between R and V (Blinn: the same functions of the angle between N and H)";

fn parse_phong_n(text: &str) -> Result<f64, InputError> {
    let legal = format!("a number in [1, {PHONG_N_MAX}]");
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && (1.0..=PHONG_N_MAX).contains(&v) => Ok(v),
        _ => Err(InputError::new("--phong-n", text, legal)),
    }
}

/// Writes the plots into `dir`, each through a temporary file renamed into place (ordinary
/// files: permissions from the umask). Every plot is drawn before anything is written.
fn write_plots(dir: &Path, form: Form, ns: &[f64], n_max: u32) -> Result<Vec<String>, Failure> {
    let files = compare::plot::plots(form, ns, n_max).map_err(Failure::Other)?;
    fsutil::create_dir_all(dir)?;
    let mut names = Vec::new();
    for (name, bytes) in files {
        fsutil::write_atomic(&dir.join(&name), &bytes)?;
        names.push(name);
    }
    Ok(names)
}

/// Runs `compare`.
pub fn run(args: Args, print: Output) -> Result<i32, Failure> {
    if let Some(dir) = &args.out {
        fsutil::check_output_dir(dir)?;
    }
    let dp_args = DatapathArgs {
        bits: None,
        config: ConfigArgs {
            lobe: args.lobe.clone(),
            ..ConfigArgs::default()
        },
    };
    let config = dp_args.config()?;
    let form = config.form;
    if let Some(text) = &args.phong_n {
        let phong_n = parse_phong_n(text)?;
        let m = compare::match_phong(form, phong_n, config.n_max);
        let files = match &args.out {
            Some(dir) => {
                // No --n with --phong-n: the default exponents the unit reaches.
                let ns: Vec<f64> = compare::plot::SHAPE_EXPONENTS
                    .into_iter()
                    .filter(|&n| n <= f64::from(config.n_max))
                    .collect();
                write_plots(dir, form, &ns, config.n_max)?
            }
            None => Vec::new(),
        };
        if print.json {
            print_json(&m)?;
        } else {
            print_match(&m)?;
            print_files(args.out.as_deref(), &files)?;
        }
        return Ok(0);
    }
    let dp = dp_args.datapath()?;
    let ns: Vec<f64> = parse_n_list(&args.n, &dp)?
        .into_iter()
        .map(|raw| dp.n.value(raw as u128))
        .collect();
    let rows = compare::compare(form, &ns);
    let files = match &args.out {
        Some(dir) => write_plots(dir, form, &ns, config.n_max)?,
        None => Vec::new(),
    };
    if print.json {
        print_json(&Report {
            form: form.name(),
            angle: ANGLE,
            rows: &rows,
            files,
        })?;
    } else {
        print_table(form, &rows)?;
        print_files(args.out.as_deref(), &files)?;
    }
    Ok(0)
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("none".into(), |x| format!("{x:.digits$}"))
}

fn print_table(form: Form, rows: &[Row]) -> Result<(), Failure> {
    outln!("form {}; {ANGLE}", form.name())?;
    outln!(
        "shape error: each lobe / its own peak against cos^n psi, over the epicentre (cos^n psi >= 1/2)"
    )?;
    outln!(
        "{:>6}  {:<9} {:>9} {:>13} {:>13} {:>14} {:>9} {:>14}",
        "n",
        "model",
        "peak",
        "half-width°",
        "tail (1%)°",
        "epicentre err",
        "at°",
        "equiv. Phong n"
    )?;
    for r in rows {
        outln!(
            "{:>6}  {:<9} {:>9.6} {:>13} {:>13} {:>13.2}% {:>9.4} {:>14}",
            r.n,
            r.model,
            r.peak,
            opt(r.half_width_deg, 4),
            opt(r.tail_deg, 4),
            100.0 * r.epicentre_max_rel_error,
            r.epicentre_worst_deg,
            opt(r.equivalent_phong_n, 2),
        )?;
    }
    Ok(())
}

fn print_match(m: &PhongMatch) -> Result<(), Failure> {
    outln!(
        "Phong n = {}: half-width {:.4}°; modified lobe ({}) n = {} (of 1..={}): half-width {:.4}°, error {:+.4}°{}",
        m.phong_n,
        m.phong_half_width_deg,
        m.form,
        m.modified_n,
        m.n_max,
        m.modified_half_width_deg,
        m.half_width_error_deg,
        if m.within_range {
            ""
        } else {
            " (outside the range the unit's exponents span: nearest end)"
        }
    )?;
    Ok(())
}

fn print_files(dir: Option<&Path>, files: &[String]) -> Result<(), Failure> {
    if let Some(dir) = dir {
        for f in files {
            outln!("wrote {}", dir.join(f).display())?;
        }
    }
    Ok(())
}
