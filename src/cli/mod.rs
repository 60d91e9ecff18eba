//! The command line: parsing and dispatch only; every subcommand calls into the library.

/// Writes one line on stdout through [`output::write_line`]; `?` passes a closed pipe on.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::cli::output::write_line(format_args!($($arg)*))
    };
}

mod check;
mod coef;
mod common;
mod compare;
mod cosim;
mod eval;
#[path = "gen.rs"]
mod gen_cmd;
mod output;
mod render;
mod rtlargs;
mod schemas;
mod sweep;
mod synth;
mod values;
mod vectors;

use crate::error::InputError;
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
pub use common::{DatapathArgs, parse_c, parse_n_list};
pub use output::CLOSED_PIPE_STATUS;

/// schlick-rtl: bit-accurate fixed-point modified Schlick lobe, its Verilog and its proofs.
#[derive(Parser, Debug)]
#[command(name = "schlick-rtl", version, about)]
pub struct Cli {
    /// How results are printed (global: before or after the subcommand).
    #[command(flatten)]
    output: Output,
    #[command(subcommand)]
    command: Command,
}

/// The output options, one group shared by every subcommand.
#[derive(clap::Args, Debug, Clone, Copy, Default)]
#[group(id = "output", multiple = false)]
pub struct Output {
    /// Print the result as one JSON document on stdout instead of text (its schema: `schemas`).
    #[arg(long, global = true)]
    pub json: bool,
}

impl Cli {
    /// Parses a command line (the program name first), as `schlick-rtl` itself does: every
    /// flag that takes a value also takes a negative number, so its range check names it.
    pub fn parse_args<I, T>(args: I) -> Result<Cli, clap::Error>
    where
        I: IntoIterator<Item = T>,
        T: Into<std::ffi::OsString> + Clone,
    {
        let mut matches = values::negative_numbers(Cli::command()).try_get_matches_from(args)?;
        Cli::from_arg_matches_mut(&mut matches)
    }

    /// The one line a parse error is reported as (the flag, the value, what is legal).
    pub fn error_line(e: &clap::Error) -> String {
        values::one_line(e)
    }

    /// Whether `--json` was given.
    pub fn json(&self) -> bool {
        self.output.json
    }
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Evaluate one input: exact f and F, the model's output, its error and every stage value.
    Eval(eval::Args),
    /// Normalization: Int(n) in closed form and by quadrature, coef, the article's fit, ρ.
    Coef(coef::Args),
    /// The accuracy contract (and, exhaustively, the energy requirement) at one width.
    Check(check::Args),
    /// Bit-width sweep: accuracy, area and time per width and target, beside the baselines.
    Sweep(sweep::Args),
    /// Compute one job of a sweep plan (`sweep --plan`) into the shared cache.
    SweepJob(sweep::JobArgs),
    /// Synthesize one design for one target: cells, fits, Fmax, latency, tool versions.
    Synth(synth::Args),
    /// Render a scene with the exact lobe, the model and the RTL; images, heat-map, summary.
    Render(render::Args),
    /// Write the Verilog, a vectors file and a JSON manifest of one configuration.
    Gen(gen_cmd::Args),
    /// Write test vectors with every stage value, from the model.
    Vectors(vectors::Args),
    /// Co-simulate the generated RTL against the model (Verilator or Icarus).
    Cosim(cosim::Args),
    /// The lobe beside Phong, Schlick and Gauss: half-width, tail, shape error, Phong n.
    Compare(compare::Args),
    /// Write the schema of every public format (vectors, manifest, each --json, CSV, JUnit).
    Schemas(schemas::Args),
}

/// A failure of a subcommand: bad input or an I/O error (exit 2) or anything else (exit 1).
#[derive(Debug)]
pub enum Failure {
    /// Bad input: one line, exit status 2.
    Input(InputError),
    /// A file could not be read or written: one line naming the path, exit status 2.
    Io(String),
    /// A failed check or a tool that failed: exit status 1.
    Other(String),
    /// Stdout was closed under us (`| head -1`): a quiet end, [`CLOSED_PIPE_STATUS`].
    ClosedPipe,
}

impl From<InputError> for Failure {
    fn from(e: InputError) -> Self {
        Failure::Input(e)
    }
}

impl From<std::io::Error> for Failure {
    fn from(e: std::io::Error) -> Self {
        Failure::Io(e.to_string())
    }
}

impl From<crate::verify::vectors::VectorsError> for Failure {
    fn from(e: crate::verify::vectors::VectorsError) -> Self {
        match e {
            crate::verify::vectors::VectorsError::Io(e) => Failure::Io(e.to_string()),
            other => Failure::Other(other.to_string()),
        }
    }
}

/// Runs the command line; returns the process exit status.
pub fn run() -> i32 {
    let cli = match Cli::parse_args(std::env::args_os()) {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            match e.kind() {
                ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
                    let _ = e.print();
                    return 0;
                }
                ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
                    let _ = e.print();
                    return 2;
                }
                _ => {
                    output::error_line(format_args!("{}", values::one_line(&e)));
                    return 2;
                }
            }
        }
    };
    // Every subcommand: on SIGINT/SIGTERM the tools it started are killed and its staged
    // files and temporary folders removed (eda::interrupt).
    crate::eda::interrupt::install(match &cli.command {
        Command::Sweep(_) => "rerun the same command to resume",
        Command::SweepJob(_) => "no cache entry was written; rerun the job",
        _ => "no output was written",
    });
    let out = cli.output;
    let result = output::catching_closed_stdout(|| match cli.command {
        Command::Eval(args) => eval::run(args, out),
        Command::Coef(args) => coef::run(args, out),
        Command::Check(args) => check::run(args, out),
        Command::Sweep(args) => sweep::run(args, out),
        Command::SweepJob(args) => sweep::run_job(args, out),
        Command::Synth(args) => synth::run(args, out),
        Command::Render(args) => render::run(args, out),
        Command::Gen(args) => gen_cmd::run(args, out),
        Command::Vectors(args) => vectors::run(args, out),
        Command::Cosim(args) => cosim::run(args, out),
        Command::Compare(args) => compare::run(args, out),
        Command::Schemas(args) => schemas::run(args, out),
    });
    match result {
        Ok(code) => code,
        Err(Failure::ClosedPipe) => CLOSED_PIPE_STATUS,
        Err(Failure::Input(e)) => {
            output::error_line(format_args!("{e}"));
            2
        }
        Err(Failure::Io(msg)) => {
            output::error_line(format_args!("error: {msg}"));
            2
        }
        Err(Failure::Other(msg)) => {
            output::error_line(format_args!("error: {msg}"));
            1
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// clap's own consistency checks, on the command as `run` builds it.
    #[test]
    fn the_command_line_is_consistent() {
        values::negative_numbers(Cli::command()).debug_assert();
    }

    /// Global `--json`, before or after the subcommand.
    #[test]
    fn json_is_global() {
        for args in [
            ["schlick-rtl", "--json", "coef"],
            ["schlick-rtl", "coef", "--json"],
        ] {
            assert!(Cli::parse_args(args).unwrap().json());
        }
        assert!(!Cli::parse_args(["schlick-rtl", "coef"]).unwrap().json());
    }
}
