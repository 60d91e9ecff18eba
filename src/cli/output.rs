//! Everything the subcommands print on stdout goes through [`write_line`] (the `outln!`
//! macro), so a closed pipe (`schlick-rtl coef --n 1..1000 | head -1`) ends the command
//! quietly instead of panicking.
//!
//! Why an error and not SIGPIPE's default action: the signal would kill the process between
//! any two writes — with tools still running in their process group and staged files not yet
//! removed. [`Failure::ClosedPipe`] instead returns through the same `?` paths as every other
//! failure, so temporary folders are dropped and nothing half-written stays behind. The exit
//! status is [`CLOSED_PIPE_STATUS`], 141 = 128 + SIGPIPE: what a shell reports for a Unix tool
//! the signal ended (`yes | head -1`), so `set -o pipefail` scripts see the same.

use super::Failure;
use std::io::{ErrorKind, Write};

/// The exit status after stdout was closed under us: 128 + SIGPIPE, as for a Unix tool.
pub const CLOSED_PIPE_STATUS: i32 = 128 + libc::SIGPIPE;

/// Writes one line on stdout; a closed pipe is [`Failure::ClosedPipe`], any other error an
/// I/O failure naming stdout.
pub fn write_line(args: std::fmt::Arguments<'_>) -> Result<(), Failure> {
    let mut out = std::io::stdout().lock();
    match writeln!(out, "{args}").and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == ErrorKind::BrokenPipe => Err(Failure::ClosedPipe),
        Err(e) => Err(Failure::Io(format!("cannot write stdout: {e}"))),
    }
}

/// Writes one line on stderr, ignoring a closed stderr (there is nowhere left to say so).
pub fn error_line(args: std::fmt::Arguments<'_>) {
    let _ = writeln!(std::io::stderr().lock(), "{args}");
}

/// Whether a panic's payload is std's `println!` failing on a closed stdout (a `println!`
/// left in the library, e.g. a simulator's echoed lines).
pub fn is_closed_stdout_panic(payload: &(dyn std::any::Any + Send)) -> bool {
    let text = payload
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| payload.downcast_ref::<&str>().copied())
        .unwrap_or("");
    text.starts_with("failed printing to stdout") && text.contains("Broken pipe")
}

/// Runs `body`; a `println!` panic on a closed stdout becomes [`Failure::ClosedPipe`] after
/// unwinding (so destructors remove staged files), without printing the panic.
pub fn catching_closed_stdout(body: impl FnOnce() -> Result<i32, Failure>) -> Result<i32, Failure> {
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if !is_closed_stdout_panic(info.payload()) {
            previous(info);
        }
    }));
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(body)) {
        Ok(result) => result,
        Err(payload) if is_closed_stdout_panic(&*payload) => Err(Failure::ClosedPipe),
        Err(payload) => std::panic::resume_unwind(payload),
    }
}
