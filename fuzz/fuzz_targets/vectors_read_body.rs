// The body of the `vectors_read` fuzz target; tests/suite/robustness.rs includes it too, so it
// compiles and runs (on seed inputs) with the ordinary tests.

/// Any bytes as a vectors file (`cosim --vectors FILE`): the checker accepts it or refuses it
/// with an error naming the file and what is wrong; never panics. An accepted file holds
/// exactly the vector lines its header counts.
pub fn check_vectors_file(data: &[u8]) {
    use schlick_rtl::verify::vectors;
    let path = std::env::temp_dir().join(format!("fuzz-vectors-{}.txt", std::process::id()));
    std::fs::write(&path, data).expect("temporary file written");
    match vectors::check_file(&path) {
        Ok((header, _dp)) => {
            let (_, rows) = vectors::read(&path).expect("an accepted file reads back");
            assert_eq!(rows.len(), header.count);
        }
        Err(e) => {
            assert!(e.field.contains(&path.display().to_string()), "{e}");
            assert!(!e.legal.is_empty(), "{e}");
        }
    }
    if let Some(first) = std::str::from_utf8(data)
        .ok()
        .and_then(|t| t.lines().next())
        && let Err(why) = vectors::Header::parse(first)
    {
        assert!(!why.is_empty());
    }
    let _ = std::fs::remove_file(&path);
}
