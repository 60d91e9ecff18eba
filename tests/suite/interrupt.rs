//! SIGTERM or SIGINT sent to a running `sweep --synth` alone (as a CI cancel or an IDE stop
//! does) stops every tool it started, says how to resume, and exits 143 or 130, leaving no
//! job's work folder `OUT/work/<job>` behind (issue 23 item 5: they were left).

use crate::common;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn interrupt_run(signal: i32, expected_status: i32) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().canonicalize().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_schlick-rtl"))
        .args([
            "sweep",
            "--bits",
            "12",
            "--synth",
            "--no-pnr",
            "--designs",
            "naive_divide,naive_square",
            "--out",
        ])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait for a Yosys run to be under way.
    let start = Instant::now();
    loop {
        if common::processes_under(&out)
            .iter()
            .any(|(_, c)| c.starts_with("yosys"))
        {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "no yosys process appeared"
        );
        assert!(child.try_wait().unwrap().is_none(), "sweep ended early");
        std::thread::sleep(Duration::from_millis(100));
    }
    let (code, err) = common::signal_and_wait(child, signal);
    assert_eq!(code, Some(expected_status));
    assert!(
        err.contains("interrupted; rerun the same command to resume"),
        "{err}"
    );
    // Nothing the sweep started is left running.
    let deadline = Instant::now() + Duration::from_secs(5);
    loop {
        let left = common::processes_under(&out);
        if left.is_empty() {
            break;
        }
        assert!(Instant::now() < deadline, "left running: {left:?}");
        std::thread::sleep(Duration::from_millis(100));
    }
    // Nor any job's work folder (OUT/work/<job>) or a staged temporary file.
    let work: Vec<_> = std::fs::read_dir(out.join("work"))
        .map(|d| d.flatten().map(|e| e.path()).collect())
        .unwrap_or_default();
    assert!(work.is_empty(), "work folders left: {work:?}");
    let staged = common::hidden_under(&out);
    assert!(staged.is_empty(), "temporary files left: {staged:?}");
}

#[test]
fn sigterm_and_sigint_stop_every_tool() {
    if common::skip_without(&["yosys"], "interruption test") {
        return;
    }
    interrupt_run(libc::SIGTERM, 143);
    interrupt_run(libc::SIGINT, 130);
}
