//! Stopping cleanly on SIGINT or SIGTERM: every external tool this process started (Yosys,
//! nextpnr, Verilator and whatever they start in turn) runs in a process group of its own and
//! is registered here; on either signal the groups are killed, one line says how to resume,
//! and the process exits with 128 + the signal number (130 or 143). Results already written
//! stay valid: every cache entry is written atomically.

use std::collections::HashSet;
use std::sync::{Mutex, Once};

static CHILDREN: Mutex<Option<HashSet<u32>>> = Mutex::new(None);
static INSTALL: Once = Once::new();

/// Installs the handler (once per process); `resume_hint` is printed on interruption.
pub fn install(resume_hint: &'static str) {
    INSTALL.call_once(|| {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
            return;
        };
        std::thread::spawn(move || {
            if let Some(signal) = signals.forever().next() {
                kill_all();
                eprintln!("interrupted; {resume_hint}");
                std::process::exit(128 + signal);
            }
        });
    });
}

/// Kills the process group of every registered child.
fn kill_all() {
    let pids: Vec<u32> = CHILDREN
        .lock()
        .map(|g| {
            g.as_ref()
                .map(|s| s.iter().copied().collect())
                .unwrap_or_default()
        })
        .unwrap_or_default();
    for pid in pids {
        // SAFETY: killpg only sends a signal; the group was created for this child alone.
        unsafe {
            libc::killpg(pid as libc::pid_t, libc::SIGKILL);
        }
    }
}

/// Records a child started in its own process group (`Command::process_group(0)`).
pub fn register(pid: u32) {
    if let Ok(mut g) = CHILDREN.lock() {
        g.get_or_insert_with(HashSet::new).insert(pid);
    }
}

/// Forgets a child that has ended.
pub fn unregister(pid: u32) {
    if let Ok(mut g) = CHILDREN.lock()
        && let Some(set) = g.as_mut()
    {
        set.remove(&pid);
    }
}
