//! The `schlick-rtl` command; everything it does lives in the library.

fn main() {
    std::process::exit(schlick_rtl::cli::run());
}
