//! Writing outputs: every file through a temporary file in its target directory, given the
//! ordinary mode (0666 less the umask) and renamed into place, so a reader never sees half a
//! file; errors that name the path; [`OutputDir`], which stages a set of files and renames
//! them all only when every one was written (on failure nothing is left behind); checks of
//! an output path made before any long work ([`check_output_file`], [`check_output_dir`]);
//! and temporary folders ([`TempDir`]). Every staged file and temporary folder is registered
//! with [`crate::eda::interrupt::remove_on_signal`], so SIGINT or SIGTERM leaves none behind.

use std::fs::{File, Permissions};
use std::io::{self, BufWriter, Write};
#[cfg(unix)]
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};

use crate::eda::interrupt::{self, RemoveOnSignal};

/// An I/O error whose message names `path` and what was being done (`cannot write out/x:
/// Permission denied (os error 13)`), keeping the original kind.
pub fn path_error(e: io::Error, what: &str, path: &Path) -> io::Error {
    // tempfile appends the temporary file's name; the user asked for `path`.
    let text = e.to_string();
    let reason = text.split(" at path \"").next().unwrap_or(&text);
    io::Error::new(
        e.kind(),
        format!("cannot {what} {}: {reason}", path.display()),
    )
}

/// The directory a file is written into (`.` for a bare name).
fn parent_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Creates `dir` and its missing ancestors; returns the ones it created, outermost first.
/// An existing non-directory is an error naming it.
pub fn create_dir_all(dir: &Path) -> io::Result<Vec<PathBuf>> {
    interrupt::gated(|| create_missing_dirs(dir))
}

fn create_missing_dirs(dir: &Path) -> io::Result<Vec<PathBuf>> {
    let mut missing = Vec::new();
    let mut at = Some(dir);
    while let Some(p) = at {
        if p.as_os_str().is_empty() {
            break;
        }
        match std::fs::metadata(p) {
            Ok(m) if m.is_dir() => break,
            Ok(_) => {
                let what = if p == dir {
                    "a file of that name exists".to_string()
                } else {
                    format!("{} is a file, not a directory", p.display())
                };
                return Err(io::Error::new(
                    io::ErrorKind::AlreadyExists,
                    format!("cannot create directory {}: {what}", dir.display()),
                ));
            }
            Err(_) => missing.push(p.to_path_buf()),
        }
        at = p.parent();
    }
    missing.reverse();
    for p in &missing {
        match std::fs::create_dir(p) {
            Ok(()) => {}
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists && p.is_dir() => {}
            Err(e) => return Err(path_error(e, "create directory", dir)),
        }
    }
    Ok(missing)
}

/// A temporary file beside its target, removed when dropped or on a signal.
struct Staged {
    tmp: tempfile::NamedTempFile,
    _signal: RemoveOnSignal,
}

/// An empty temporary file beside `path` named `.NAME.XXXXXX` + `suffix`, created with mode
/// 0666 (the kernel applies the umask). Errors name `path`.
fn temp_beside(path: &Path, suffix: &str) -> io::Result<Staged> {
    let dir = parent_of(path);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let prefix = format!(".{name}.");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(suffix);
    #[cfg(unix)]
    builder.permissions(Permissions::from_mode(0o666));
    interrupt::gated(|| {
        let tmp = builder
            .tempfile_in(&dir)
            .map_err(|e| path_error(e, "write", path))?;
        let signal = interrupt::remove_on_signal(tmp.path());
        Ok(Staged {
            tmp,
            _signal: signal,
        })
    })
}

/// A temporary file beside `path`, created with mode 0666 (the kernel applies the umask), and
/// filled by `fill`. Errors name `path`.
fn staged<E: From<io::Error>>(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<&mut File>) -> Result<(), E>,
) -> Result<Staged, E> {
    let mut tmp = temp_beside(path, ".tmp")?;
    {
        let mut w = BufWriter::with_capacity(1 << 20, tmp.tmp.as_file_mut());
        fill(&mut w)?;
        w.flush().map_err(|e| path_error(e, "write", path))?;
    }
    Ok(tmp)
}

/// Renames a staged file onto `path`.
fn place(staged: Staged, path: &Path) -> io::Result<()> {
    interrupt::gated(|| {
        staged
            .tmp
            .persist(path)
            .map(drop)
            .map_err(|e| path_error(e.error, "write", path))
    })
}

/// Writes `bytes` to `path` atomically with the ordinary file mode (0666 & !umask). The
/// directory must exist.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Writes `path` through `fill` into a temporary file beside it, renamed into place only when
/// `fill` succeeds (for outputs too large to hold in memory). The directory must exist.
pub fn write_atomic_with<E: From<io::Error>>(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<&mut File>) -> Result<(), E>,
) -> Result<(), E> {
    let tmp = staged(path, fill)?;
    place(tmp, path).map_err(E::from)
}

/// The nearest existing ancestor of `path` (`path` itself if it exists; `.` for a relative
/// path none of whose components exist), with its metadata.
fn nearest_existing(path: &Path) -> io::Result<(PathBuf, std::fs::Metadata)> {
    let mut at = Some(path);
    while let Some(p) = at {
        let p = if p.as_os_str().is_empty() {
            Path::new(".")
        } else {
            p
        };
        if let Ok(m) = std::fs::metadata(p) {
            return Ok((p.to_path_buf(), m));
        }
        at = p.parent();
    }
    Ok((PathBuf::from("."), std::fs::metadata(".")?))
}

/// Checks, before any long work, that `path` can be written as a file: it is not a folder,
/// its folder exists, and a file can be created there (a probe file, removed at once).
/// Nothing is left behind; the error names `path` and what is wrong.
pub fn check_output_file(path: &Path) -> io::Result<()> {
    let refuse = |what: String| {
        Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("cannot write {}: {what}", path.display()),
        ))
    };
    if path.is_dir() {
        return refuse("it is a directory, not a file".into());
    }
    let dir = parent_of(path);
    match std::fs::metadata(&dir) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => return refuse(format!("{} is a file, not a directory", dir.display())),
        Err(_) => {
            let (found, m) = nearest_existing(&dir)?;
            return refuse(if m.is_dir() {
                format!("directory {} does not exist", dir.display())
            } else {
                format!("{} is a file, not a directory", found.display())
            });
        }
    }
    temp_beside(path, ".probe").map(drop)
}

/// Checks, before any long work, that `dir` can serve as an output folder: it is a folder,
/// or it is missing and its nearest existing ancestor is a folder in which one can be
/// created (a probe, removed at once); an existing folder must take a new file. Nothing is
/// left behind; the error names `dir` and what is wrong.
pub fn check_output_dir(dir: &Path) -> io::Result<()> {
    let (found, m) = nearest_existing(dir)?;
    if !m.is_dir() {
        let what = if found == dir {
            "a file of that name exists".to_string()
        } else {
            format!("{} is a file, not a directory", found.display())
        };
        return Err(io::Error::new(
            io::ErrorKind::AlreadyExists,
            format!("cannot create directory {}: {what}", dir.display()),
        ));
    }
    if found == dir {
        return temp_beside(&dir.join("probe"), ".probe").map(drop);
    }
    tempfile::Builder::new()
        .prefix(".probe-")
        .tempdir_in(&found)
        .map(drop)
        .map_err(|e| path_error(e, "create directory", dir))
}

/// A temporary folder (under a given folder, or the system's), removed with all it holds
/// when dropped or on a signal, unless [`TempDir::keep`] keeps it.
#[derive(Debug)]
pub struct TempDir {
    dir: tempfile::TempDir,
    _signal: RemoveOnSignal,
}

impl TempDir {
    /// A new folder `PREFIX…` inside `parent` (created if missing); errors name `parent`.
    pub fn new_in(parent: &Path, prefix: &str) -> io::Result<Self> {
        interrupt::gated(|| {
            create_dir_all(parent)?;
            let dir = tempfile::Builder::new()
                .prefix(prefix)
                .tempdir_in(parent)
                .map_err(|e| path_error(e, "create a folder in", parent))?;
            Ok(Self::guard(dir))
        })
    }

    /// A new folder in the system's temporary directory.
    pub fn in_system_temp() -> io::Result<Self> {
        interrupt::gated(|| {
            let dir = tempfile::Builder::new()
                .prefix("schlick-rtl-")
                .tempdir()
                .map_err(|e| path_error(e, "create a folder in", &std::env::temp_dir()))?;
            Ok(Self::guard(dir))
        })
    }

    fn guard(dir: tempfile::TempDir) -> Self {
        let signal = interrupt::remove_on_signal(dir.path());
        TempDir {
            dir,
            _signal: signal,
        }
    }

    /// Its path.
    pub fn path(&self) -> &Path {
        self.dir.path()
    }

    /// Keeps the folder (no longer removed on drop or signal); returns its path.
    pub fn keep(self) -> PathBuf {
        self.dir.keep()
    }
}

/// A temporary file beside a target, for writers that take a path rather than a stream (the
/// plot backends): write it at [`StagedPath::path`], then [`StagedPath::place`] renames it onto
/// the target. Its name keeps the target's extension, for writers that pick the format by it.
/// Dropped without being placed, it is removed.
pub struct StagedPath {
    tmp: Staged,
    target: PathBuf,
}

impl StagedPath {
    /// Creates the temporary file for `target` (whose directory must exist).
    pub fn new(target: &Path) -> io::Result<Self> {
        let suffix = match target.extension() {
            Some(ext) => format!(".tmp.{}", ext.to_string_lossy()),
            None => ".tmp".to_string(),
        };
        Ok(StagedPath {
            tmp: temp_beside(target, &suffix)?,
            target: target.to_path_buf(),
        })
    }

    /// Where to write.
    pub fn path(&self) -> &Path {
        self.tmp.tmp.path()
    }

    /// Renames the written file onto the target.
    pub fn place(self) -> io::Result<()> {
        place(self.tmp, &self.target)
    }
}

/// A set of files written into one directory as a unit: each is staged as a temporary file
/// beside its target, and [`OutputDir::commit`] renames them all into place. Dropped without
/// a commit (an error on the way), it removes the staged files and the directories it created.
pub struct OutputDir {
    root: PathBuf,
    created: Vec<PathBuf>,
    /// The outermost directory this run created, removed (with what it holds) on a signal.
    on_signal: Option<RemoveOnSignal>,
    staged: Vec<(Staged, PathBuf)>,
    committed: bool,
}

impl OutputDir {
    /// Opens (creating if missing) the directory `root`.
    pub fn create(root: &Path) -> io::Result<Self> {
        interrupt::gated(|| {
            let created = create_dir_all(root)?;
            Ok(OutputDir {
                root: root.to_path_buf(),
                on_signal: created.first().map(|d| interrupt::remove_on_signal(d)),
                created,
                staged: Vec::new(),
                committed: false,
            })
        })
    }

    /// The path of `name` inside the directory.
    pub fn path(&self, name: impl AsRef<Path>) -> PathBuf {
        self.root.join(name)
    }

    /// Stages `bytes` as `name` (a relative path; subdirectories are created).
    pub fn write(&mut self, name: impl AsRef<Path>, bytes: &[u8]) -> io::Result<()> {
        self.write_with(name, |w| w.write_all(bytes))
    }

    /// Stages `name` through `fill`.
    pub fn write_with<E: From<io::Error>>(
        &mut self,
        name: impl AsRef<Path>,
        fill: impl FnOnce(&mut BufWriter<&mut File>) -> Result<(), E>,
    ) -> Result<(), E> {
        let target = self.root.join(name);
        let made = interrupt::gated(|| {
            let made = create_dir_all(&parent_of(&target))?;
            if self.on_signal.is_none() {
                self.on_signal = made.first().map(|d| interrupt::remove_on_signal(d));
            }
            Ok::<_, io::Error>(made)
        })?;
        self.created.extend(made);
        let tmp = staged(&target, fill)?;
        self.staged.push((tmp, target));
        Ok(())
    }

    /// [`OutputDir::commit`], then removes the files an earlier run left that this one did
    /// not write: `owned` lists them relative to the directory (missing ones are skipped).
    pub fn commit_replacing(self, owned: &[PathBuf]) -> io::Result<Vec<PathBuf>> {
        let root = self.root.clone();
        let placed = self.commit()?;
        for name in owned {
            let target = root.join(name);
            if placed.contains(&target) {
                continue;
            }
            match std::fs::remove_file(&target) {
                Err(e) if e.kind() != io::ErrorKind::NotFound => {
                    return Err(path_error(e, "remove", &target));
                }
                _ => {}
            }
        }
        Ok(placed)
    }

    /// Renames every staged file into place; returns their paths in the order written.
    pub fn commit(mut self) -> io::Result<Vec<PathBuf>> {
        let mut placed = Vec::new();
        for (tmp, target) in std::mem::take(&mut self.staged) {
            place(tmp, &target)?;
            placed.push(target);
        }
        self.committed = true;
        Ok(placed)
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if self.committed {
            return;
        }
        // Staged temporaries delete themselves; then the directories this run created.
        self.staged.clear();
        for dir in self.created.iter().rev() {
            let _ = std::fs::remove_dir(dir);
        }
    }
}

/// Bytes free to an unprivileged writer on the file system that holds `path` (or, for a path
/// not yet created, its nearest existing ancestor), by `statvfs`; an error for a file system
/// without storage (`/proc`).
pub fn free_bytes(path: &Path) -> io::Result<u64> {
    let abs = std::path::absolute(path)?;
    let existing = abs
        .ancestors()
        .find(|p| p.exists())
        .unwrap_or_else(|| Path::new("/"));
    let c = std::ffi::CString::new(existing.as_os_str().as_encoded_bytes())
        .map_err(|e| io::Error::new(io::ErrorKind::InvalidInput, e))?;
    // SAFETY: `c` is a valid NUL-terminated path and `stat` a zeroed struct statvfs fills.
    let mut stat: libc::statvfs = unsafe { std::mem::zeroed() };
    if unsafe { libc::statvfs(c.as_ptr(), &mut stat) } != 0 {
        return Err(path_error(io::Error::last_os_error(), "inspect", existing));
    }
    if stat.f_blocks == 0 {
        // A pseudo file system (/proc): no storage to speak of; writing reports the real error.
        return Err(io::Error::new(
            io::ErrorKind::Unsupported,
            format!("{} holds no storage", existing.display()),
        ));
    }
    Ok((stat.f_bavail as u64).saturating_mul(stat.f_frsize as u64))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_uncommitted_output_dir_leaves_nothing() {
        let base = tempfile::tempdir().unwrap();
        let root = base.path().join("a/b");
        {
            let mut out = OutputDir::create(&root).unwrap();
            out.write("x.txt", b"x").unwrap();
            out.write("sub/y.txt", b"y").unwrap();
        }
        assert!(!base.path().join("a").exists());
        let mut out = OutputDir::create(&root).unwrap();
        out.write("x.txt", b"x").unwrap();
        let placed = out.commit().unwrap();
        assert_eq!(placed, [root.join("x.txt")]);
        assert_eq!(std::fs::read(root.join("x.txt")).unwrap(), b"x");
        assert_eq!(std::fs::read_dir(&root).unwrap().count(), 1);
        // A second run that writes y.txt and owns x.txt replaces it.
        let mut out = OutputDir::create(&root).unwrap();
        out.write("y.txt", b"y").unwrap();
        out.commit_replacing(&[PathBuf::from("x.txt")]).unwrap();
        assert!(!root.join("x.txt").exists());
        assert!(root.join("y.txt").exists());
    }

    #[test]
    fn a_file_in_the_way_is_named() {
        let base = tempfile::tempdir().unwrap();
        let file = base.path().join("f");
        std::fs::write(&file, b"").unwrap();
        let e = create_dir_all(&file.join("d")).unwrap_err();
        assert!(
            e.to_string().contains("f is a file, not a directory"),
            "{e}"
        );
    }
}
