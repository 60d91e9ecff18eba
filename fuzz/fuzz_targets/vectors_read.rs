//! Any bytes as a vectors file: checked and read without a panic, refused with an error
//! naming the file.
#![no_main]

use libfuzzer_sys::fuzz_target;

include!("vectors_read_body.rs");

fuzz_target!(|data: &[u8]| check_vectors_file(data));
