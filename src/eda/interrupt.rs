//! Stopping cleanly on SIGINT or SIGTERM: every external tool this process started (Yosys,
//! nextpnr, Verilator, the compilers, the simulators and whatever they start in turn) runs in
//! a process group of its own and is registered here ([`spawn`], [`output`]); every temporary
//! file or folder in the making (fsutil's staged files, the build folders) is registered too
//! ([`remove_on_signal`]). On either signal the groups are killed, the registered paths
//! removed, one line is printed, and the process exits with 128 + the signal number (130 or
//! 143). Results already written stay valid: every output and cache entry is renamed into
//! place whole. [`run_logged`] runs a tool so with a time limit, its output into a log file.

use std::cell::Cell;
use std::collections::HashSet;
use std::io;
#[cfg(unix)]
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Output, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Mutex, Once, RwLock};
use std::time::{Duration, Instant};

static CHILDREN: Mutex<Option<HashSet<u32>>> = Mutex::new(None);
/// Paths to remove on a signal, in the order registered: (id, path).
static CLEANUP: Mutex<Vec<(u64, PathBuf)>> = Mutex::new(Vec::new());
static NEXT_ID: AtomicU64 = AtomicU64::new(0);
/// Set once a signal arrived: a child started after that is killed at once.
static STOPPING: AtomicBool = AtomicBool::new(false);
static INSTALL: Once = Once::new();
/// Held shared by every step that creates or places a file or folder ([`gated`]) and
/// exclusively by the handler from the signal to the exit: a step under way ends (and
/// registers what it made) before the registered paths are removed, and none starts after.
static GATE: RwLock<()> = RwLock::new(());

thread_local! {
    /// How deep this thread is in [`gated`] steps: only the outermost takes the gate, so a
    /// nested step cannot wait behind the handler while its caller holds the gate.
    static GATED_DEPTH: Cell<u32> = const { Cell::new(0) };
}

/// Runs `step` (a creation of a file or folder and its registration with
/// [`remove_on_signal`], or a rename into place) so that a signal's clean-up happens wholly
/// before or wholly after it; once the handler runs, a new step waits for the exit.
pub fn gated<T>(step: impl FnOnce() -> T) -> T {
    let depth = GATED_DEPTH.with(|d| d.get());
    let _shared = (depth == 0).then(|| GATE.read().unwrap_or_else(|e| e.into_inner()));
    GATED_DEPTH.with(|d| d.set(depth + 1));
    let result = step();
    GATED_DEPTH.with(|d| d.set(depth));
    result
}

/// Installs the handler (once per process; a later call does nothing); `resume_hint` is
/// printed on interruption after `interrupted; `.
pub fn install(resume_hint: &'static str) {
    INSTALL.call_once(|| {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
            return;
        };
        std::thread::spawn(move || {
            if let Some(signal) = signals.forever().next() {
                STOPPING.store(true, Ordering::SeqCst);
                kill_all();
                // Held until the exit: no file or folder is created or placed from here on.
                let _exclusive = GATE.write().unwrap_or_else(|e| e.into_inner());
                remove_registered();
                eprintln!("interrupted; {resume_hint}");
                std::process::exit(128 + signal);
            }
        });
    });
}

/// Kills the process group of every registered child, then waits (1 s at most) until no
/// process of those groups runs any more, so that none writes into a folder being removed.
fn kill_all() {
    let groups: Vec<u32> = CHILDREN
        .lock()
        .map(|g| {
            g.as_ref()
                .map(|s| s.iter().copied().collect())
                .unwrap_or_default()
        })
        .unwrap_or_default();
    for &pid in &groups {
        kill_group(pid);
    }
    let deadline = Instant::now() + Duration::from_secs(1);
    while !groups.is_empty() && live_in_groups(&groups) && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Sends SIGKILL to the process group led by `pid`.
fn kill_group(pid: u32) {
    // SAFETY: killpg only sends a signal; the group was created for this child alone.
    unsafe {
        libc::killpg(pid as libc::pid_t, libc::SIGKILL);
    }
}

/// Whether a process of one of `groups` is still running (not a zombie), from /proc.
fn live_in_groups(groups: &[u32]) -> bool {
    let Ok(entries) = std::fs::read_dir("/proc") else {
        return false;
    };
    entries.flatten().any(|e| {
        let Ok(stat) = std::fs::read_to_string(e.path().join("stat")) else {
            return false;
        };
        // pid (comm) state ppid pgrp …: comm may hold spaces, so split after its `)`.
        let Some((_, rest)) = stat.rsplit_once(')') else {
            return false;
        };
        let fields: Vec<&str> = rest.split_whitespace().collect();
        let (Some(state), Some(pgrp)) = (fields.first(), fields.get(2)) else {
            return false;
        };
        *state != "Z" && pgrp.parse().is_ok_and(|g: u32| groups.contains(&g))
    })
}

/// Removes every registered path, the latest first (a staged file before the folder it
/// was created in).
fn remove_registered() {
    let paths: Vec<PathBuf> = CLEANUP
        .lock()
        .map(|mut g| {
            std::mem::take(&mut *g)
                .into_iter()
                .map(|(_, p)| p)
                .collect()
        })
        .unwrap_or_default();
    for path in paths.iter().rev() {
        match std::fs::symlink_metadata(path) {
            Ok(m) if m.is_dir() => {
                let _ = std::fs::remove_dir_all(path);
            }
            Ok(_) => {
                let _ = std::fs::remove_file(path);
            }
            Err(_) => {}
        }
    }
}

/// A registration of a path to remove on interruption; dropping it forgets the path (the
/// file was placed, or its owner removed it).
#[derive(Debug)]
#[must_use = "the path is forgotten when this is dropped"]
pub struct RemoveOnSignal {
    id: u64,
}

/// Registers `path` (a file, or a folder removed with all it holds) for removal if a signal
/// interrupts the process before the returned guard is dropped.
pub fn remove_on_signal(path: &Path) -> RemoveOnSignal {
    let id = NEXT_ID.fetch_add(1, Ordering::SeqCst);
    let path = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    if let Ok(mut g) = CLEANUP.lock() {
        g.push((id, path));
    }
    RemoveOnSignal { id }
}

impl Drop for RemoveOnSignal {
    fn drop(&mut self) {
        if let Ok(mut g) = CLEANUP.lock() {
            g.retain(|(id, _)| *id != self.id);
        }
    }
}

/// A child that ended because the handler killed it must not be reported as a tool failure:
/// the calling thread waits here for the handler to end the process.
fn hold_if_stopping() {
    while STOPPING.load(Ordering::SeqCst) {
        std::thread::park();
    }
}

/// Records a child started in its own process group (`Command::process_group(0)`).
pub fn register(pid: u32) {
    if let Ok(mut g) = CHILDREN.lock() {
        g.get_or_insert_with(HashSet::new).insert(pid);
    }
    if STOPPING.load(Ordering::SeqCst) {
        kill_group(pid);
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

/// A child started by [`spawn`]: in its own process group, registered until it is waited
/// for or dropped.
#[derive(Debug)]
pub struct GroupChild {
    child: Option<Child>,
    pid: u32,
}

impl GroupChild {
    /// The child process (to take its pipes or poll it).
    pub fn child(&mut self) -> &mut Child {
        self.child.as_mut().expect("a child until it is waited for")
    }

    /// Waits for the child to end.
    pub fn wait(&mut self) -> io::Result<ExitStatus> {
        let status = self.child().wait();
        hold_if_stopping();
        status
    }

    /// Whether the child has ended, without waiting.
    pub fn try_wait(&mut self) -> io::Result<Option<ExitStatus>> {
        let status = self.child().try_wait();
        if matches!(status, Ok(Some(_))) {
            hold_if_stopping();
        }
        status
    }

    /// Waits for the child to end, collecting its piped output.
    pub fn wait_with_output(mut self) -> io::Result<Output> {
        let child = self.child.take().expect("a child until it is waited for");
        // `self` is dropped (the group forgotten) only after the wait.
        let out = child.wait_with_output();
        hold_if_stopping();
        out
    }
}

impl Drop for GroupChild {
    fn drop(&mut self) {
        unregister(self.pid);
    }
}

/// Starts `cmd` in a process group of its own, registered so that a signal kills it and all
/// it started (make, the compiler).
pub fn spawn(cmd: &mut Command) -> io::Result<GroupChild> {
    #[cfg(unix)]
    cmd.process_group(0);
    let child = cmd.spawn()?;
    let pid = child.id();
    register(pid);
    Ok(GroupChild {
        child: Some(child),
        pid,
    })
}

/// As `Command::output` (stdin empty, stdout and stderr collected), in a process group of
/// its own (see [`spawn`]).
pub fn output(cmd: &mut Command) -> io::Result<Output> {
    cmd.stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    spawn(cmd)?.wait_with_output()
}

/// [`spawn`] and [`output`] as methods of `Command`, so that every tool started anywhere
/// reads `cmd.output_in_group()` instead of `cmd.output()`.
pub trait InGroup {
    /// [`output`].
    fn output_in_group(&mut self) -> io::Result<Output>;
    /// [`spawn`].
    fn spawn_in_group(&mut self) -> io::Result<GroupChild>;
}

impl InGroup for Command {
    fn output_in_group(&mut self) -> io::Result<Output> {
        output(self)
    }

    fn spawn_in_group(&mut self) -> io::Result<GroupChild> {
        spawn(self)
    }
}

/// How a run of [`run_logged`] ended.
#[derive(Debug)]
pub struct Logged {
    /// Exit status 0.
    pub ok: bool,
    /// Killed at the time limit.
    pub timed_out: bool,
    /// stdout + stderr.
    pub log: String,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// Runs `cmd` in `dir` with a time limit, its output going to the file `log`: in a process
/// group of its own, so that the limit or an interruption stops the tool and everything it
/// started (yosys-abc, make, the compiler).
pub fn run_logged(
    mut cmd: Command,
    dir: &Path,
    log: &Path,
    limit: Duration,
) -> Result<Logged, String> {
    let start = Instant::now();
    let log_file = std::fs::File::create(log).map_err(|e| format!("{}: {e}", log.display()))?;
    let err_file = log_file.try_clone().map_err(|e| e.to_string())?;
    let program = format!("{:?}", cmd.get_program());
    let mut child = cmd
        .current_dir(dir)
        .stdout(log_file)
        .stderr(err_file)
        .spawn_in_group()
        .map_err(|e| format!("cannot run {program}: {e}"))?;
    let pid = child.child().id();
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break Some(status),
            Ok(None) => {}
            Err(e) => return Err(e.to_string()),
        }
        if start.elapsed() > limit {
            kill_group(pid);
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    drop(child);
    Ok(Logged {
        ok: status.is_some_and(|s| s.success()),
        timed_out: status.is_none(),
        log: std::fs::read_to_string(log).unwrap_or_default(),
        seconds: start.elapsed().as_secs_f64(),
    })
}
