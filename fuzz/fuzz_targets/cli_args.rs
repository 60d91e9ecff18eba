//! Any command line: the argument parser accepts it or refuses it with one line; never panics.
#![no_main]

use libfuzzer_sys::fuzz_target;

include!("cli_args_body.rs");

fuzz_target!(|data: &[u8]| check_cli_args(data));
