// The body of the `cli_args` fuzz target; tests/suite/robustness.rs includes it too, so it
// compiles and runs (on seed inputs) with the ordinary tests.

/// Any bytes as a command line (split at NUL and newline): parsing never panics, and a
/// refusal is one non-empty line.
pub fn check_cli_args(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let args = std::iter::once("schlick-rtl").chain(text.split(['\0', '\n']));
    if let Err(e) = schlick_rtl::cli::Cli::parse_args(args) {
        let line = schlick_rtl::cli::Cli::error_line(&e);
        assert!(!line.trim().is_empty(), "{e}");
        assert!(!line.contains('\n'), "{line}");
    }
}
