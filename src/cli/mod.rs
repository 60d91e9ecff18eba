//! The command line: parsing and dispatch only; every subcommand calls into the library.

mod check;
mod coef;
mod common;
mod compare;
mod cosim;
mod eval;
#[path = "gen.rs"]
mod gen_cmd;
mod render;
mod rtlargs;
mod schemas;
mod sweep;
mod synth;
mod vectors;

use crate::error::InputError;
use clap::{Parser, Subcommand};
pub use common::{DatapathArgs, parse_c, parse_n_list};

/// schlick-rtl: bit-accurate fixed-point modified Schlick lobe, its Verilog and its proofs.
#[derive(Parser, Debug)]
#[command(name = "schlick-rtl", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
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
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion)
                || matches!(
                    e.kind(),
                    ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
                )
            {
                let _ = e.print();
                return if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                    2
                } else {
                    0
                };
            }
            // One line: clap's first line names the argument and what is wrong with it.
            let text = e.render().to_string();
            let line = text.lines().next().unwrap_or("error: bad arguments");
            eprintln!("{}", line.trim_start_matches("error: ").trim());
            return 2;
        }
    };
    // Every subcommand: on SIGINT/SIGTERM the tools it started are killed and its staged
    // files and temporary folders removed (eda::interrupt).
    crate::eda::interrupt::install(match &cli.command {
        Command::Sweep(_) => "rerun the same command to resume",
        Command::SweepJob(_) => "no cache entry was written; rerun the job",
        _ => "no output was written",
    });
    let result = match cli.command {
        Command::Eval(args) => eval::run(args),
        Command::Coef(args) => coef::run(args),
        Command::Check(args) => check::run(args),
        Command::Sweep(args) => sweep::run(args),
        Command::SweepJob(args) => sweep::run_job(args),
        Command::Synth(args) => synth::run(args),
        Command::Render(args) => render::run(args),
        Command::Gen(args) => gen_cmd::run(args),
        Command::Vectors(args) => vectors::run(args),
        Command::Cosim(args) => cosim::run(args),
        Command::Compare(args) => compare::run(args),
        Command::Schemas(args) => schemas::run(args),
    };
    match result {
        Ok(code) => code,
        Err(Failure::Input(e)) => {
            eprintln!("{e}");
            2
        }
        Err(Failure::Io(msg)) => {
            eprintln!("error: {msg}");
            2
        }
        Err(Failure::Other(msg)) => {
            eprintln!("error: {msg}");
            1
        }
    }
}
