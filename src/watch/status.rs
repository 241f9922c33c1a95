//! Status files: what each daemon on a folder has queued, running, done and failed.
//!
//! Each daemon holds a lock on `IN/.tabby-watch/daemons/ID.lock` for its whole life and
//! rewrites `ID.status.json` atomically when its state changes. [`read_status`] reads them
//! all; a status whose lock can be taken belongs to a daemon that is gone, and is removed.
//!
//! # Errors
//! [`read_status`] fails only if the folder cannot be read; unreadable status files are
//! skipped.

use super::files::{Kind, classify};
use super::{STATE_DIR, WatchError, folder_error};
use crate::io::atomic;
use serde::{Deserialize, Serialize};
use std::fs::{self, File, OpenOptions};
use std::path::{Path, PathBuf};

/// A running job.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Running {
    /// The job's name.
    pub name: String,
    /// Seconds since it started.
    pub seconds: f64,
}

/// One finished job.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Recent {
    /// The job's name.
    pub name: String,
    /// `done`, `skipped`, `failed: KIND` or `retry`.
    pub outcome: String,
    /// When it finished, in seconds since the Unix epoch.
    pub at: u64,
}

/// What one daemon reports.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DaemonStatus {
    /// Its process id.
    pub pid: u32,
    /// When it started, in seconds since the Unix epoch.
    pub started: u64,
    /// When this status was written, in seconds since the Unix epoch.
    pub updated: u64,
    /// Whether it is draining (asked to stop; running jobs finish).
    pub draining: bool,
    /// Models waiting to settle, for a sidecar, or for a free worker.
    pub queued: Vec<String>,
    /// Jobs running.
    pub running: Vec<Running>,
    /// Models waiting to be retried after an environment failure.
    pub retrying: Vec<String>,
    /// Jobs done since it started.
    pub done: usize,
    /// Jobs that failed since it started.
    pub failed: usize,
    /// Jobs skipped (output existed for the same inputs) since it started.
    pub skipped: usize,
    /// The last jobs it finished, newest last.
    pub recent: Vec<Recent>,
    /// Links and special files in the folder under a model's or a sidecar's name: never read,
    /// never moved.
    #[serde(default)]
    pub refused: Vec<Refused>,
}

/// A file the daemon leaves alone.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Refused {
    /// Its name in the folder.
    pub name: String,
    /// What it is ("a symbolic link", "a FIFO", …).
    pub reason: String,
}

/// The status of every live daemon on a folder.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FolderStatus {
    /// The watched folder.
    pub folder: PathBuf,
    /// One entry per live daemon.
    pub daemons: Vec<DaemonStatus>,
    /// Models in the folder now.
    pub waiting: usize,
    /// Inputs in `IN/done/`.
    pub done: usize,
    /// Inputs in `IN/failed/`.
    pub failed: usize,
}

pub(crate) fn daemons_dir(input: &Path) -> PathBuf {
    input.join(STATE_DIR).join("daemons")
}

/// This daemon's status files, with the lock that marks it alive.
#[derive(Debug)]
pub struct StatusFile {
    path: PathBuf,
    lock_path: PathBuf,
    _lock: File,
}

impl StatusFile {
    /// Makes and locks `ID.lock` in the daemons folder of `input`.
    pub fn create(input: &Path) -> Result<StatusFile, WatchError> {
        let dir = daemons_dir(input);
        fs::create_dir_all(&dir).map_err(folder_error(&dir))?;
        remove_dead(&dir);
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::SystemTime::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        let id = format!("{}-{nanos}", std::process::id());
        let lock_path = dir.join(format!("{id}.lock"));
        let lock = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&lock_path)
            .and_then(|f| {
                f.try_lock().map_err(std::io::Error::other)?;
                Ok(f)
            })
            .map_err(folder_error(&lock_path))?;
        Ok(StatusFile {
            path: dir.join(format!("{id}.status.json")),
            lock_path,
            _lock: lock,
        })
    }

    /// Rewrites the status.
    pub fn write(&self, status: &DaemonStatus) {
        let text = serde_json::to_vec_pretty(status).unwrap_or_default();
        if let Err(e) = atomic::write(&self.path, &text) {
            tracing::debug!("writing the status file: {e}");
        }
    }

    /// Removes both files (the daemon is leaving).
    pub fn remove(self) {
        let _ = fs::remove_file(&self.path);
        let _ = fs::remove_file(&self.lock_path);
    }
}

/// Whether the daemon of the lock file `lock` is alive (it holds the lock).
fn is_alive(lock: &Path) -> bool {
    File::open(lock).is_ok_and(|f| f.try_lock().is_err())
}

/// Removes the files of the daemons in `dir` that are gone (their lock is free): the lock, the
/// status, and a status a kill left half-written ([`atomic::remove_abandoned`]).
fn remove_dead(dir: &Path) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if let Some(id) = name.strip_suffix(".lock")
            && !is_alive(&e.path())
        {
            let _ = fs::remove_file(dir.join(format!("{id}.status.json")));
            let _ = fs::remove_file(e.path());
        }
    }
    atomic::remove_abandoned(dir);
}

/// Reads the status of the daemons on `input`, removing those of dead ones.
///
/// # Errors
/// [`WatchError::Folder`] if the folder cannot be read.
pub fn read_status(input: &Path) -> Result<FolderStatus, WatchError> {
    if !input.is_dir() {
        return Err(WatchError::NotAFolder {
            path: input.to_owned(),
        });
    }
    let dir = daemons_dir(input);
    remove_dead(&dir);
    let mut daemons = Vec::new();
    if let Ok(entries) = fs::read_dir(&dir) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            let Some(id) = name.strip_suffix(".lock") else {
                continue;
            };
            let status = dir.join(format!("{id}.status.json"));
            if !is_alive(&e.path()) {
                continue;
            }
            if let Some(s) = fs::read(&status)
                .ok()
                .and_then(|t| serde_json::from_slice::<DaemonStatus>(&t).ok())
            {
                daemons.push(s);
            }
        }
    }
    daemons.sort_by_key(|d| (d.started, d.pid));
    let count = |d: &Path| {
        fs::read_dir(d).map_or(0, |entries| {
            entries
                .flatten()
                .filter(|e| {
                    e.file_type().is_ok_and(|t| t.is_file())
                        && classify(&e.file_name().to_string_lossy()) == Kind::Model
                })
                .count()
        })
    };
    Ok(FolderStatus {
        folder: input.to_owned(),
        daemons,
        waiting: count(input),
        done: count(&input.join("done")),
        failed: count(&input.join("failed")),
    })
}

impl std::fmt::Display for FolderStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "{}: {} model(s) waiting, {} in done/, {} in failed/",
            self.folder.display(),
            self.waiting,
            self.done,
            self.failed
        )?;
        if self.daemons.is_empty() {
            return writeln!(f, "no daemon is watching it");
        }
        for d in &self.daemons {
            writeln!(
                f,
                "daemon {}{}: {} queued, {} running, {} retrying; {} done, {} failed, {} skipped",
                d.pid,
                if d.draining { " (draining)" } else { "" },
                d.queued.len(),
                d.running.len(),
                d.retrying.len(),
                d.done,
                d.failed,
                d.skipped
            )?;
            for r in &d.running {
                writeln!(f, "  running {} ({:.1} s)", r.name, r.seconds)?;
            }
            for q in &d.queued {
                writeln!(f, "  queued  {q}")?;
            }
            for r in &d.retrying {
                writeln!(f, "  retry   {r}")?;
            }
            for r in d.recent.iter().rev().take(10) {
                writeln!(f, "  {:<8}{}", r.outcome, r.name)?;
            }
            for r in &d.refused {
                writeln!(
                    f,
                    "  refused {} ({}: not read, left where it is)",
                    r.name, r.reason
                )?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn status(pid: u32) -> DaemonStatus {
        DaemonStatus {
            pid,
            started: 1,
            updated: 2,
            draining: false,
            queued: vec!["a".into()],
            running: vec![Running {
                name: "b".into(),
                seconds: 1.5,
            }],
            retrying: vec![],
            refused: vec![],
            done: 3,
            failed: 1,
            skipped: 0,
            recent: vec![],
        }
    }

    #[test]
    fn a_live_daemon_is_listed_and_a_dead_one_removed() {
        let dir = tempfile::tempdir().unwrap();
        fs::write(dir.path().join("x.stl"), b"").unwrap();
        fs::write(dir.path().join("x.tabby.json"), b"").unwrap();
        let file = StatusFile::create(dir.path()).unwrap();
        file.write(&status(42));
        let read = read_status(dir.path()).unwrap();
        assert_eq!(read.daemons, vec![status(42)]);
        assert_eq!(read.waiting, 1);
        assert!(read.to_string().contains("running b"));
        // A dead daemon: its lock is released but its files stay behind.
        let StatusFile {
            path,
            lock_path,
            _lock,
        } = file;
        drop(_lock);
        assert!(path.exists());
        let read = read_status(dir.path()).unwrap();
        assert!(read.daemons.is_empty());
        assert!(!path.exists() && !lock_path.exists());
    }

    #[test]
    fn a_new_daemon_removes_what_a_killed_one_left_half_written() {
        let dir = tempfile::tempdir().unwrap();
        let StatusFile {
            path,
            lock_path,
            _lock,
        } = StatusFile::create(dir.path()).unwrap();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let half = path.with_file_name(format!(".{name}.99999999.3.tmp"));
        fs::write(&half, b"{\"pid\": ").unwrap(); // by a pid no process has
        let other = path.with_file_name(".unrelated.tmp");
        fs::write(&other, b"").unwrap();
        drop(_lock); // killed
        let next = StatusFile::create(dir.path()).unwrap();
        assert!(!half.exists() && !path.exists() && !lock_path.exists());
        assert!(other.exists(), "only a dead daemon's own files are removed");
        assert!(next.lock_path.exists());
    }
}
