//! Writing a file so that it either appears whole or not at all.
//!
//! The bytes go to a hidden temporary file in the destination's own folder (so the rename
//! stays on one filesystem), are flushed to disk, and the file is renamed over the
//! destination; then the folder is flushed so the rename survives a power cut. A reader never
//! sees a half-written file, and a failure leaves nothing behind.
//!
//! # Errors
//! Any I/O error of the steps above; the temporary file is removed first.

use std::fs::{self, File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` atomically.
///
/// # Errors
/// The I/O error of whichever step failed; nothing is left at `path` or beside it.
pub fn write(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let temp = temp_path(path);
    let result = write_and_rename(&temp, path, bytes);
    if result.is_err() {
        let _ = fs::remove_file(&temp);
    }
    result
}

fn write_and_rename(temp: &Path, path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut file = OpenOptions::new().write(true).create_new(true).open(temp)?;
    file.write_all(bytes)?;
    file.sync_all()?;
    drop(file);
    fs::rename(temp, path)?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        // Not every filesystem lets a folder be opened for syncing; the rename has happened.
        if let Ok(d) = File::open(dir) {
            let _ = d.sync_all();
        }
    }
    Ok(())
}

/// Removes the temporary files that [`write()`] left in `dir` when its process was killed
/// mid-write: `.NAME.PID.N.tmp` whose process `PID` is gone. A file of a live process (or
/// of another program, named otherwise) is left alone.
pub fn remove_abandoned(dir: &Path) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let pid = name
            .strip_prefix('.')
            .and_then(|n| n.strip_suffix(".tmp"))
            .and_then(|n| n.rsplit('.').nth(1))
            .and_then(|p| p.parse::<libc::pid_t>().ok());
        if pid.is_some_and(|pid| pid > 0 && !process_exists(pid)) {
            let _ = fs::remove_file(e.path());
        }
    }
}

/// Whether a process `pid` exists (signal 0 reaches it, or it exists but is not ours).
fn process_exists(pid: libc::pid_t) -> bool {
    // SAFETY: kill with signal 0 sends nothing; it only checks that the process exists.
    let r = unsafe { libc::kill(pid, 0) };
    r == 0 || std::io::Error::last_os_error().raw_os_error() != Some(libc::ESRCH)
}

/// `.NAME.PID.N.tmp` beside `path`: hidden, unique to this process and call.
fn temp_path(path: &Path) -> PathBuf {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = path
        .file_name()
        .map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.{}.{n}.tmp", std::process::id()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dead_writers_temporary_file_is_removed_and_a_live_ones_kept() {
        let dir = tempfile::tempdir().unwrap();
        // A pid above the kernel's largest (4194304) belongs to no process.
        let dead = dir.path().join(".a.3mf.99999999.0.tmp");
        let live = dir
            .path()
            .join(format!(".b.3mf.{}.0.tmp", std::process::id()));
        let other = dir.path().join(".c.tmp");
        for f in [&dead, &live, &other] {
            fs::write(f, b"half").unwrap();
        }
        remove_abandoned(dir.path());
        assert!(!dead.exists());
        assert!(live.exists() && other.exists());
    }

    #[test]
    fn writes_replaces_and_leaves_no_temp_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.3mf");
        write(&path, b"one").unwrap();
        write(&path, b"two").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"two");
        let names: Vec<_> = fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1);
    }

    #[test]
    fn a_failed_write_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("missing-folder").join("a.3mf");
        assert!(write(&path, b"x").is_err());
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
