//! Output directories: who may write into one, one writer at a time, and files that appear
//! only when they are whole.
//!
//! A directory is written by the command that created it. `--force` replaces only an earlier
//! output of the same command, known by its marker file (or, for outputs older than the
//! markers, by the files that command writes); a directory of the user's own files is refused
//! even with `--force`. Two processes on one directory: the second refuses ([`lock_dir`]).

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// The lock file a command holds in the directory it writes ([`lock_dir`]).
pub const LOCK_FILE: &str = ".zupt.lock";

/// Which command's output a directory is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DirKind {
    /// `zupt simulate --out`.
    Simulate,
    /// `zupt montecarlo --out` and `zupt merge --out`.
    MonteCarlo,
    /// `--plot DIR` of `zupt run` and `zupt montecarlo`.
    Plot,
}

impl DirKind {
    /// The marker file that says which command wrote the directory.
    pub fn marker(self) -> &'static str {
        match self {
            DirKind::Simulate => ".zupt-simulate",
            DirKind::MonteCarlo => ".zupt-montecarlo",
            DirKind::Plot => ".zupt-plot",
        }
    }

    /// The command, for messages.
    pub fn command(self) -> &'static str {
        match self {
            DirKind::Simulate => "zupt simulate",
            DirKind::MonteCarlo => "zupt montecarlo",
            DirKind::Plot => "--plot",
        }
    }

    /// Files that together identify an output of this kind written before the markers.
    fn known_files(self) -> &'static [&'static str] {
        match self {
            DirKind::Simulate => &["imu.csv", "truth.csv", "config.toml"],
            DirKind::MonteCarlo => &["trials.jsonl"],
            DirKind::Plot => &["ground_track.svg"],
        }
    }

    /// Does `dir` hold an earlier output of this kind?
    pub fn holds(self, dir: &Path) -> bool {
        dir.join(self.marker()).is_file()
            || self.known_files().iter().all(|f| dir.join(f).is_file())
    }
}

/// Lock output directory `dir` (which exists) for this process: a second command writing
/// into it at the same time is refused. The lock is the operating system's (`flock`), held
/// while the returned file is open, so it dies with its process, even a killed one.
///
/// # Errors
/// A message naming the directory when another process holds it.
pub fn lock_dir(dir: &Path) -> Result<std::fs::File> {
    let p = dir.join(LOCK_FILE);
    let f = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&p)
        .map_err(|e| Error::io(&p, e))?;
    match f.try_lock() {
        Ok(()) => Ok(f),
        Err(std::fs::TryLockError::WouldBlock) => Err(format!(
            "{}: another zupt command is writing into this directory now; wait for it, or name another directory",
            dir.display()
        )
        .into()),
        Err(std::fs::TryLockError::Error(e)) => Err(Error::io(&p, e)),
    }
}

/// [`prepare_dir`]'s checks without creating anything, for a command to make before it
/// writes any other output: `dir` is a directory (or absent), empty unless `force`, and with
/// `force` an earlier output of `kind`.
///
/// # Errors
/// A message naming the directory and what to do.
pub fn check_dir(dir: &Path, force: bool, kind: DirKind) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(format!(
            "{}: not a directory; name a directory to write into",
            dir.display()
        )
        .into());
    }
    if !dir.exists() {
        return Ok(());
    }
    // The lock file and the marker of an earlier command (which may have failed) are not
    // content.
    let mut content: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| Error::io(dir, e))?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n != LOCK_FILE && n != kind.marker())
        .collect();
    if content.is_empty() {
        return Ok(());
    }
    if kind.holds(dir) {
        if force {
            return Ok(());
        }
        return Err(format!(
            "{}: not empty; pass --force to replace the earlier {} output there",
            dir.display(),
            kind.command()
        )
        .into());
    }
    content.sort();
    content.truncate(3);
    Err(format!(
        "{}: holds files that {} did not write (such as {}; no {} marker): --force replaces only an earlier {} output; name a new or empty directory",
        dir.display(),
        kind.command(),
        content.join(", "),
        kind.marker(),
        kind.command()
    )
    .into())
}

/// [`check_dir`], then create `dir`, lock it ([`lock_dir`]) and write its marker; the lock
/// is held while the returned file is open.
///
/// # Errors
/// A message naming the directory.
pub fn prepare_dir(dir: &Path, force: bool, kind: DirKind) -> Result<std::fs::File> {
    check_dir(dir, force, kind)?;
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let lock = lock_dir(dir)?;
    mark(dir, kind)?;
    Ok(lock)
}

/// Write `kind`'s marker into `dir`.
///
/// # Errors
/// A message naming the marker file.
pub fn mark(dir: &Path, kind: DirKind) -> Result<()> {
    let m = dir.join(kind.marker());
    std::fs::write(
        &m,
        format!("{} {}\n", kind.command(), env!("CARGO_PKG_VERSION")),
    )
    .map_err(|e| Error::io(&m, e))
}

/// The partial files being written now, removed by [`remove_partials`] when a signal ends the
/// process (they are moved into place, or removed, when their writer finishes).
static PARTIALS: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

/// Note a partial file that a signal must not leave behind.
pub fn register_partial(p: &Path) {
    if let Ok(mut v) = PARTIALS.lock() {
        v.push(p.to_path_buf());
    }
}

/// A partial file moved into place or removed by its writer.
pub fn forget_partial(p: &Path) {
    if let Ok(mut v) = PARTIALS.lock() {
        v.retain(|x| x != p);
    }
}

/// Remove every partial file still being written (for a signal handler: SIGINT, SIGTERM,
/// SIGHUP); an existing output is untouched, as the partial file never replaced it.
pub fn remove_partials() {
    if let Ok(mut v) = PARTIALS.lock() {
        for p in v.drain(..) {
            let _ = std::fs::remove_file(p);
        }
    }
}

/// Write `bytes` to `path` whole or not at all: under a temporary name beside it (removed by
/// a signal), then moved into place, so an earlier file is replaced only by a complete one.
///
/// # Errors
/// A message naming the file.
pub fn write_whole(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut staged = Staged::default();
    let tmp = staged.path(path);
    std::fs::write(&tmp, bytes).map_err(|e| Error::io(path, e))?;
    staged.commit()
}

/// Files written under temporary names beside their final ones, moved into place together by
/// [`Staged::commit`]; dropped uncommitted, they are removed. An existing output is replaced
/// only when every new file is whole.
#[derive(Debug, Default)]
pub struct Staged {
    files: Vec<(PathBuf, PathBuf)>,
}

impl Staged {
    /// The temporary path to write `path`'s new content to (`.NAME.partial-PID` beside it).
    pub fn path(&mut self, path: &Path) -> PathBuf {
        self.stage(path, "")
    }

    /// [`Staged::path`] ending in `path`'s extension (`.NAME.partial-PID.EXT`), for writers
    /// that choose the format by the extension (the pictures).
    pub fn path_keeping_extension(&mut self, path: &Path) -> PathBuf {
        let ext = path
            .extension()
            .map_or_else(String::new, |e| format!(".{}", e.to_string_lossy()));
        self.stage(path, &ext)
    }

    /// Register and remember `.NAME.partial-PID{suffix}` beside `path`.
    fn stage(&mut self, path: &Path, suffix: &str) -> PathBuf {
        let name = path
            .file_name()
            .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
        let tmp = path.with_file_name(format!(".{name}.partial-{}{suffix}", std::process::id()));
        register_partial(&tmp);
        self.files.push((tmp.clone(), path.to_path_buf()));
        tmp
    }

    /// Move every staged file into place.
    ///
    /// # Errors
    /// A message naming the file that could not be moved.
    pub fn commit(mut self) -> Result<()> {
        let mut files = std::mem::take(&mut self.files).into_iter();
        while let Some((tmp, path)) = files.next() {
            if let Err(e) = std::fs::rename(&tmp, &path) {
                // This one and the rest are removed (Drop); those moved already stay.
                self.files.push((tmp, path.clone()));
                self.files.extend(files);
                return Err(Error::io(&path, e));
            }
            forget_partial(&tmp);
        }
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        for (tmp, _) in &self.files {
            let _ = std::fs::remove_file(tmp);
            forget_partial(tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `write_whole` replaces a file's content and leaves no temporary file; when the move
    /// fails (the target is a directory), the temporary file is gone and the target untouched.
    #[test]
    fn write_whole_replaces_or_leaves_alone() {
        let dir = std::env::temp_dir().join(format!("zupt-write-whole-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("taken")).unwrap();
        std::fs::write(dir.join("taken").join("x"), "mine").unwrap();
        let f = dir.join("summary.md");
        std::fs::write(&f, "old").unwrap();
        write_whole(&f, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&f).unwrap(), "new");
        assert!(write_whole(&dir.join("taken"), b"new").is_err());
        assert_eq!(
            std::fs::read_to_string(dir.join("taken").join("x")).unwrap(),
            "mine"
        );
        let mut names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(names, ["summary.md", "taken"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
