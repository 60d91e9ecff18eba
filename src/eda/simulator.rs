//! The Verilog simulators, Verilator and Icarus Verilog (`iverilog` + `vvp`): their command
//! lines (mode, warnings, optimization, jobs, parameters, waveforms), found through
//! [`crate::eda::tools`] and started in process groups of their own
//! ([`crate::eda::interrupt`]), so that an interruption or a time limit stops them and all
//! they started (make, the C++ compiler). The co-simulation, the kit's testbench, the
//! baselines' testbench and the sweep's throughput bench all build and run their
//! simulations through this module; each keeps its own testbench and reading of the output.

use crate::eda::interrupt::{self, InGroup, Logged};
use crate::eda::tools::tool_command;
use std::io;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

/// The Verilator program.
pub const VERILATOR: &str = "verilator";
/// Icarus Verilog's compiler.
pub const IVERILOG: &str = "iverilog";
/// Icarus Verilog's runtime.
pub const VVP: &str = "vvp";

/// Whether a trace path asks for FST (by its extension `.fst`, any case) rather than VCD.
pub fn is_fst(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("fst"))
}

/// The format of a waveform a simulation writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Waveform {
    /// Value change dump.
    Vcd,
    /// GTKWave's compressed format.
    Fst,
}

impl Waveform {
    /// The format a trace path asks for (see [`is_fst`]).
    pub fn of(path: &Path) -> Waveform {
        if is_fst(path) {
            Waveform::Fst
        } else {
            Waveform::Vcd
        }
    }

    /// Verilator's flag for a build that can trace in this format.
    fn verilator_flag(self) -> &'static str {
        match self {
            Waveform::Vcd => "--trace",
            Waveform::Fst => "--trace-fst",
        }
    }
}

/// What Verilator makes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VerilatorMode {
    /// `--cc --exe --build`: a C++ model linked with a `main` of ours.
    Model,
    /// `--binary --timing`: an executable of a Verilog testbench with delays.
    Binary,
}

/// How Verilator treats warnings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Warnings {
    /// `-Wall`: every warning on, and fatal (the generated RTL is lint-clean).
    All,
    /// `-Wno-fatal -Wno-lint -Wno-style`: designs we did not write (a user's, the
    /// baselines, any Verilog the sweep measures) build despite lint.
    Relaxed,
}

/// One Verilator build: every flag the callers use, rendered in one order by [`Self::args`].
#[derive(Clone, Debug)]
pub struct Verilator {
    /// What to make.
    pub mode: VerilatorMode,
    /// Verilator's own optimization level (`-O3`), when not its default.
    pub opt: Option<String>,
    /// Verilator optimizations turned off, each `-fno-NAME`.
    pub disabled: Vec<&'static str>,
    /// Warnings.
    pub warnings: Warnings,
    /// `--top-module`.
    pub top: String,
    /// `--Mdir` (Verilator's default `obj_dir` when `None`).
    pub mdir: Option<String>,
    /// `-o`: the executable's name inside the build folder.
    pub output: String,
    /// `-j`: parallel make jobs, when set.
    pub jobs: Option<u32>,
    /// `-GNAME=VALUE`: top-level parameters.
    pub params: Vec<(String, String)>,
    /// `-MAKEFLAGS`.
    pub make_flags: Option<String>,
    /// `-CFLAGS`.
    pub cflags: Option<String>,
    /// `-LDFLAGS`.
    pub ldflags: Option<String>,
    /// A build that can trace (`--trace`, `--trace-fst`).
    pub waveform: Option<Waveform>,
    /// The sources, in order (Verilog, `.vlt` configuration, C++).
    pub files: Vec<String>,
    /// Objects already in the build folder that make must keep although the generated
    /// makefile is newer (`-MAKEFLAGS --old-file=NAME`, put first); not part of
    /// [`Self::args`], which a cache key may hash, since they only save time.
    pub old_files: Vec<String>,
}

impl Verilator {
    /// A build of `top` into the executable `output`, no other flag.
    pub fn new(
        mode: VerilatorMode,
        warnings: Warnings,
        top: impl Into<String>,
        output: impl Into<String>,
    ) -> Verilator {
        Verilator {
            mode,
            opt: None,
            disabled: Vec::new(),
            warnings,
            top: top.into(),
            mdir: None,
            output: output.into(),
            jobs: None,
            params: Vec::new(),
            make_flags: None,
            cflags: None,
            ldflags: None,
            waveform: None,
            files: Vec::new(),
            old_files: Vec::new(),
        }
    }

    /// A `--binary` build of a self-checking Verilog testbench `top` around sources this
    /// tool did not necessarily write (a netlist, a user's RTL): relaxed warnings, and
    /// Verilator 5's bit-op-tree folding off, since it miscomputes some gate-level XOR/NAND
    /// trees (verilator/verilator#4059, #4842, #5186): on Yosys' `gates` netlist of the W = 6
    /// unit, 3 347 of 66 495 vectors came out one ulp off where Icarus and `-O0` pass. The
    /// kit's runner, its Makefile and its FuseSoC core all build this one.
    pub fn testbench(top: impl Into<String>, output: impl Into<String>) -> Verilator {
        let mut sim = Verilator::new(VerilatorMode::Binary, Warnings::Relaxed, top, output);
        sim.disabled = vec!["const-bit-op-tree"];
        sim
    }

    /// The flags past the mode's own (`--cc --exe --build`, `--binary`): `--timing` for a
    /// binary, optimization, disabled optimizations, warnings; what a FuseSoC core lists as
    /// `verilator_options`.
    pub fn options(&self) -> Vec<String> {
        let mut args = Vec::new();
        if self.mode == VerilatorMode::Binary {
            args.push("--timing".into());
        }
        args.extend(self.opt.clone());
        args.extend(self.disabled.iter().map(|name| format!("-fno-{name}")));
        match self.warnings {
            Warnings::All => args.push("-Wall".into()),
            Warnings::Relaxed => {
                args.extend(["-Wno-fatal", "-Wno-lint", "-Wno-style"].map(String::from))
            }
        }
        args
    }

    /// The command line (without [`Self::old_files`]): mode, [`Self::options`], top,
    /// folders, jobs, parameters, compiler flags, tracing, sources.
    pub fn args(&self) -> Vec<String> {
        let mut args: Vec<String> = match self.mode {
            VerilatorMode::Model => vec!["--cc".into(), "--exe".into(), "--build".into()],
            VerilatorMode::Binary => vec!["--binary".into()],
        };
        args.extend(self.options());
        args.extend(["--top-module".into(), self.top.clone()]);
        if let Some(mdir) = &self.mdir {
            args.extend(["--Mdir".into(), mdir.clone()]);
        }
        args.extend(["-o".into(), self.output.clone()]);
        if let Some(jobs) = self.jobs {
            args.extend(["-j".into(), jobs.to_string()]);
        }
        args.extend(self.params.iter().map(|(k, v)| format!("-G{k}={v}")));
        for (flag, value) in [
            ("-MAKEFLAGS", &self.make_flags),
            ("-CFLAGS", &self.cflags),
            ("-LDFLAGS", &self.ldflags),
        ] {
            if let Some(v) = value {
                args.extend([flag.into(), v.clone()]);
            }
        }
        if let Some(w) = self.waveform {
            args.push(w.verilator_flag().into());
        }
        args.extend(self.files.iter().cloned());
        args
    }

    /// The build command, run in `dir` (where the sources are).
    pub fn command(&self, dir: &Path) -> Command {
        let mut cmd = tool_command(VERILATOR);
        for name in &self.old_files {
            cmd.arg("-MAKEFLAGS").arg(format!("--old-file={name}"));
        }
        cmd.args(self.args()).current_dir(dir);
        cmd
    }

    /// Builds in `dir`, collecting Verilator's (and make's, the compiler's) output.
    pub fn build(&self, dir: &Path) -> io::Result<Output> {
        self.command(dir).output_in_group()
    }

    /// Builds in `dir` with a time limit, the output going to the file `log`.
    pub fn build_logged(&self, dir: &Path, log: &Path, limit: Duration) -> Result<Logged, String> {
        interrupt::run_logged(self.command(dir), dir, log, limit)
    }

    /// The built executable of a build in `dir`.
    pub fn executable(&self, dir: &Path) -> PathBuf {
        dir.join(self.mdir.as_deref().unwrap_or("obj_dir"))
            .join(&self.output)
    }

    /// A command running the built executable in `dir` (add its arguments).
    pub fn run(&self, dir: &Path) -> Command {
        let mut cmd = Command::new(self.executable(dir));
        cmd.current_dir(dir);
        cmd
    }
}

/// One Icarus Verilog simulation: `iverilog` compiles it, `vvp` runs it.
#[derive(Clone, Debug)]
pub struct Icarus {
    /// The language generation, e.g. `-g2005`.
    pub generation: &'static str,
    /// `-o`: the compiled simulation.
    pub output: String,
    /// `-s`: the root module, when the sources hold several.
    pub top: Option<String>,
    /// `-PTOP.NAME=VALUE`: parameters of the root module (needs [`Self::top`]).
    pub params: Vec<(String, String)>,
    /// The sources, in order.
    pub files: Vec<String>,
}

impl Icarus {
    /// A simulation compiled with `generation` into `output`, no other flag.
    pub fn new(generation: &'static str, output: impl Into<String>) -> Icarus {
        Icarus {
            generation,
            output: output.into(),
            top: None,
            params: Vec::new(),
            files: Vec::new(),
        }
    }

    /// The Verilog-2005 build of a self-checking testbench `top` into `output`: the kit's
    /// runner, its Makefile and its FuseSoC core all build this one.
    pub fn testbench(top: impl Into<String>, output: impl Into<String>) -> Icarus {
        let mut sim = Icarus::new("-g2005", output);
        sim.top = Some(top.into());
        sim
    }

    /// The compiler's command line: generation, output, root, parameters, sources.
    pub fn args(&self) -> Vec<String> {
        let mut args = vec![
            self.generation.to_string(),
            "-o".into(),
            self.output.clone(),
        ];
        if let Some(top) = &self.top {
            args.extend(["-s".into(), top.clone()]);
            args.extend(self.params.iter().map(|(k, v)| format!("-P{top}.{k}={v}")));
        }
        args.extend(self.files.iter().cloned());
        args
    }

    /// Compiles in `dir` (where the sources are), collecting the compiler's output.
    pub fn compile(&self, dir: &Path) -> io::Result<Output> {
        tool_command(IVERILOG)
            .args(self.args())
            .current_dir(dir)
            .output_in_group()
    }

    /// The command running the compiled simulation in `dir` (`vvp -n`: `$stop` ends it
    /// rather than opening the interactive prompt), writing FST when asked.
    pub fn run(&self, dir: &Path, waveform: Option<Waveform>) -> Command {
        let mut cmd = tool_command(VVP);
        cmd.args(["-n", &self.output]).current_dir(dir);
        if waveform == Some(Waveform::Fst) {
            cmd.arg("-fst");
        }
        cmd
    }
}

/// A tool's stdout followed by its stderr, as the failure messages quote them.
pub fn log_of(out: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verilator_flags_keep_their_order() {
        let mut v = Verilator::new(VerilatorMode::Model, Warnings::All, "u", "tb");
        v.opt = Some("-O3".into());
        v.disabled = vec!["const-bit-op-tree"];
        v.mdir = Some("obj".into());
        v.jobs = Some(2);
        v.ldflags = Some("-pthread".into());
        v.waveform = Some(Waveform::Fst);
        v.files = vec!["a.v".into(), "main.cpp".into()];
        v.old_files = vec!["verilated.o".into()];
        assert_eq!(
            v.args().join(" "),
            "--cc --exe --build -O3 -fno-const-bit-op-tree -Wall --top-module u --Mdir obj -o tb -j 2 -LDFLAGS -pthread --trace-fst a.v main.cpp"
        );
        assert_eq!(v.executable(Path::new("d")), Path::new("d/obj/tb"));
        let b = Verilator::new(VerilatorMode::Binary, Warnings::Relaxed, "t", "tb");
        assert_eq!(
            b.args().join(" "),
            "--binary --timing -Wno-fatal -Wno-lint -Wno-style --top-module t -o tb"
        );
        assert_eq!(b.executable(Path::new("d")), Path::new("d/obj_dir/tb"));
    }

    #[test]
    fn icarus_parameters_name_the_root() {
        let mut i = Icarus::new("-g2005", "sim.vvp");
        i.top = Some("tb".into());
        i.params = vec![("SEED".into(), "7".into())];
        i.files = vec!["tb.v".into()];
        assert_eq!(
            i.args().join(" "),
            "-g2005 -o sim.vvp -s tb -Ptb.SEED=7 tb.v"
        );
        assert!(is_fst(Path::new("w.FST")) && !is_fst(Path::new("w.vcd")));
    }
}
