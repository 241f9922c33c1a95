//! Claims: how one daemon, and only one, takes a model out of the watched folder.
//!
//! A claim is a folder `IN/.tabby-watch/claims/c-PID-NANOS-N/` holding a `lock` file and,
//! once claimed, the model itself. The owner locks `lock` (`flock`, exclusive) *before* it
//! renames the model in, and holds the lock until the claim is finished and its folder
//! removed. Hence:
//! - of two daemons renaming the same model, one succeeds and the other gets `NotFound`;
//! - a claim folder that holds a model and whose lock can be taken belonged to a process that
//!   died (the kernel releases `flock` locks with the process, even on SIGKILL), and whoever
//!   takes the lock owns the claim;
//! - a claim folder without a model is being made or being removed, and is left alone unless it
//!   is older than a minute.
//!
//! # Errors
//! Every function returns the I/O error of the step that failed.

use std::fs::{self, File, OpenOptions};
use std::io;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

const LOCK: &str = "lock";
/// The name prefix of a claim folder being removed after its release.
const RELEASED: &str = ".released-";
/// The name prefix of a claim folder being made, until its lock is in it and locked.
const MAKING: &str = ".making-";
/// An empty, unlocked claim folder older than this is debris of a crash and is removed.
const STALE: Duration = Duration::from_secs(60);
/// A claim folder whose free lock we hold but which has no model was left by a process that
/// died between making the claim and moving the model in: its maker held the lock unlocked
/// only for the instant between creating and locking it, so this short age is enough.
const ABANDONED: Duration = Duration::from_secs(1);

/// A claimed model, with the lock that makes it ours.
#[derive(Debug)]
pub struct Claim {
    dir: PathBuf,
    /// The model, inside the claim folder.
    pub model: PathBuf,
    /// Where the model was in the watched folder.
    pub original: PathBuf,
    _lock: File,
}

impl Claim {
    /// Claims `model` (a file in `input`) under `claims`. `Ok(None)`: another process took it
    /// first, or it is gone.
    pub fn take(claims: &Path, model: &Path) -> io::Result<Option<Claim>> {
        let Some(name) = model.file_name() else {
            return Ok(None);
        };
        fs::create_dir_all(claims)?;
        let (dir, lock) = new_claim_dir(claims)?;
        let inside = dir.join(name);
        match fs::rename(model, &inside) {
            Ok(()) => {
                let claim = Claim {
                    dir,
                    model: inside,
                    original: model.to_owned(),
                    _lock: lock,
                };
                // Replaced by a link or a special file since it was listed: not ours to take.
                if !fs::symlink_metadata(&claim.model).is_ok_and(|m| m.file_type().is_file()) {
                    claim.restore()?;
                    return Ok(None);
                }
                Ok(Some(claim))
            }
            Err(e) => {
                discard(&dir);
                drop(lock);
                if e.kind() == io::ErrorKind::NotFound {
                    Ok(None)
                } else {
                    Err(e)
                }
            }
        }
    }

    /// Takes over the claim in `dir` if its owner died; `input` is the watched folder the
    /// model came from. `Ok(None)`: the claim is alive, or empty.
    pub fn take_over(dir: &Path, input: &Path) -> io::Result<Option<Claim>> {
        let lock = match OpenOptions::new()
            .read(true)
            .write(true)
            .open(dir.join(LOCK))
        {
            Ok(f) => f,
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                remove_if_stale(dir, STALE);
                return Ok(None);
            }
            Err(e) => return Err(e),
        };
        if lock.try_lock().is_err() {
            return Ok(None);
        }
        let model = match model_in(dir)? {
            Some(m) => m,
            None => {
                remove_if_stale(dir, ABANDONED);
                return Ok(None);
            }
        };
        let original = input.join(model.file_name().unwrap_or_default());
        Ok(Some(Claim {
            dir: dir.to_owned(),
            model,
            original,
            _lock: lock,
        }))
    }

    /// The claim's id (its folder's name), unique among claims.
    pub fn id(&self) -> String {
        self.dir
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
    }

    /// The claim folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Moves the model to `dest` (a file path; replaced if it exists) and ends the claim.
    pub fn finish_move(self, dest: &Path) -> io::Result<()> {
        if let Some(parent) = dest.parent() {
            fs::create_dir_all(parent)?;
        }
        fs::rename(&self.model, dest)?;
        self.release();
        Ok(())
    }

    /// Deletes the model and ends the claim.
    pub fn finish_delete(self) -> io::Result<()> {
        fs::remove_file(&self.model)?;
        self.release();
        Ok(())
    }

    /// Puts the model back where it was and ends the claim. If a new file of that name arrived
    /// meanwhile, the newer one wins and the claimed copy is dropped.
    pub fn restore(self) -> io::Result<()> {
        match fs::hard_link(&self.model, &self.original) {
            Ok(()) => {}
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {}
            // A filesystem without hard links: rename, which replaces nothing only if the
            // name is free (checked just before; a race loses the newer file's name only).
            Err(_) if !self.original.exists() => fs::rename(&self.model, &self.original)?,
            Err(e) => return Err(e),
        }
        let _ = fs::remove_file(&self.model);
        self.release();
        Ok(())
    }

    /// Removes the folder while the lock is still held ([`discard`]).
    fn release(self) {
        discard(&self.dir);
    }
}

/// Removes a claim folder that holds no model any more: renamed out of the claims' names first
/// (atomic), so that a kill part-way leaves a `.released-…` folder that [`remove_debris`]
/// removes, never an unlocked claim folder that looks like one being made.
fn discard(dir: &Path) {
    let name = dir.file_name().unwrap_or_default().to_string_lossy();
    let released = dir.with_file_name(format!("{RELEASED}{name}"));
    if fs::rename(dir, &released).is_ok() {
        let _ = fs::remove_dir_all(&released);
    } else {
        let _ = fs::remove_file(dir.join(LOCK));
        remove_dir(dir);
    }
}

/// Removes what a kill left under `claims` part-way through making or removing a claim
/// folder: `.released-…` folders, and `.making-…` folders older than [`ABANDONED`] (a live
/// maker renames its folder within an instant).
pub fn remove_debris(claims: &Path) {
    let Ok(entries) = fs::read_dir(claims) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let abandoned = || {
            e.metadata()
                .and_then(|m| m.modified())
                .ok()
                .and_then(|t| t.elapsed().ok())
                .is_some_and(|age| age > ABANDONED)
        };
        if name.starts_with(RELEASED) || (name.starts_with(MAKING) && abandoned()) {
            let _ = fs::remove_dir_all(e.path());
        }
    }
}

/// The claim folders under `claims` (whoever owns them).
pub fn claim_dirs(claims: &Path) -> io::Result<Vec<PathBuf>> {
    let mut dirs = Vec::new();
    match fs::read_dir(claims) {
        Ok(entries) => {
            for e in entries {
                let e = e?;
                if e.file_name().to_string_lossy().starts_with("c-") {
                    dirs.push(e.path());
                }
            }
        }
        Err(e) if e.kind() == io::ErrorKind::NotFound => {}
        Err(e) => return Err(e),
    }
    dirs.sort();
    Ok(dirs)
}

/// The model in a claim folder, if any.
fn model_in(dir: &Path) -> io::Result<Option<PathBuf>> {
    for e in fs::read_dir(dir)? {
        let e = e?;
        if e.file_name() != LOCK {
            return Ok(Some(e.path()));
        }
    }
    Ok(None)
}

/// Makes a new claim folder with its lock file, locked.
fn new_claim_dir(claims: &Path) -> io::Result<(PathBuf, File)> {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let nanos = SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    loop {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let id = format!("c-{}-{nanos}-{n}", std::process::id());
        // Made under a hidden name and renamed once locked, so that a claim folder always
        // holds its lock.
        let making = claims.join(format!("{MAKING}{id}"));
        match fs::create_dir(&making) {
            Ok(()) => {}
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
        let dir = claims.join(id);
        let made = OpenOptions::new()
            .read(true)
            .write(true)
            .create_new(true)
            .open(making.join(LOCK))
            .and_then(|lock| {
                lock.try_lock().map_err(io::Error::other)?;
                fs::rename(&making, &dir)?;
                Ok(lock)
            });
        return match made {
            Ok(lock) => Ok((dir, lock)),
            Err(e) => {
                let _ = fs::remove_file(making.join(LOCK));
                remove_dir(&making);
                Err(e)
            }
        };
    }
}

fn remove_dir(dir: &Path) {
    let _ = fs::remove_dir(dir);
}

/// Removes an unlocked claim folder without a model if it is older than `stale`.
fn remove_if_stale(dir: &Path, stale: Duration) {
    let old = fs::metadata(dir)
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| t.elapsed().ok())
        .is_some_and(|age| age > stale);
    if old && model_in(dir).is_ok_and(|m| m.is_none()) {
        let _ = fs::remove_file(dir.join(LOCK));
        remove_dir(dir);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup() -> (tempfile::TempDir, PathBuf, PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let claims = dir.path().join(".tabby-watch/claims");
        let model = dir.path().join("part.stl");
        fs::write(&model, b"solid").unwrap();
        (dir, claims, model)
    }

    #[test]
    fn one_claim_wins_and_the_second_finds_nothing() {
        let (_dir, claims, model) = setup();
        let first = Claim::take(&claims, &model).unwrap().expect("claimed");
        assert!(!model.exists());
        assert!(first.model.exists());
        assert!(Claim::take(&claims, &model).unwrap().is_none());
        // The loser left no claim folder behind.
        assert_eq!(claim_dirs(&claims).unwrap().len(), 1);
    }

    #[test]
    fn a_live_claim_is_not_taken_over_and_a_dead_one_is() {
        let (dir, claims, model) = setup();
        let claim = Claim::take(&claims, &model).unwrap().unwrap();
        let folder = claim.dir().to_owned();
        assert!(Claim::take_over(&folder, dir.path()).unwrap().is_none());
        // Dropping the claim without finishing it is what a dead owner leaves: the lock is
        // released, the model stays.
        drop(claim);
        let taken = Claim::take_over(&folder, dir.path())
            .unwrap()
            .expect("taken over");
        assert_eq!(taken.original, model);
        assert!(Claim::take_over(&folder, dir.path()).unwrap().is_none());
        taken.restore().unwrap();
        assert!(model.exists());
        assert!(claim_dirs(&claims).unwrap().is_empty());
    }

    #[test]
    fn finishing_moves_or_deletes_and_removes_the_claim() {
        let (dir, claims, model) = setup();
        let done = dir.path().join("done/part.stl");
        Claim::take(&claims, &model)
            .unwrap()
            .unwrap()
            .finish_move(&done)
            .unwrap();
        assert!(done.exists() && !model.exists());
        fs::write(&model, b"again").unwrap();
        Claim::take(&claims, &model)
            .unwrap()
            .unwrap()
            .finish_delete()
            .unwrap();
        assert!(!model.exists());
        assert!(claim_dirs(&claims).unwrap().is_empty());
        assert_eq!(
            fs::read_dir(&claims).unwrap().count(),
            0,
            "nothing left behind"
        );
    }

    #[test]
    fn a_release_cut_short_is_removed_by_anyone() {
        let (_dir, claims, _model) = setup();
        let left = claims.join(format!("{RELEASED}c-1-2-3"));
        fs::create_dir_all(&left).unwrap();
        fs::write(left.join(LOCK), b"").unwrap();
        remove_debris(&claims);
        assert!(!left.exists());
        assert!(claim_dirs(&claims).unwrap().is_empty());
    }

    #[test]
    fn restoring_never_overwrites_a_newer_file() {
        let (_dir, claims, model) = setup();
        let claim = Claim::take(&claims, &model).unwrap().unwrap();
        fs::write(&model, b"newer").unwrap();
        claim.restore().unwrap();
        assert_eq!(fs::read(&model).unwrap(), b"newer");
        assert!(claim_dirs(&claims).unwrap().is_empty());
    }

    #[test]
    fn an_empty_claim_folder_is_left_alone_while_young() {
        let (dir, claims, _model) = setup();
        fs::create_dir_all(&claims).unwrap();
        let (folder, lock) = new_claim_dir(&claims).unwrap();
        drop(lock);
        assert!(Claim::take_over(&folder, dir.path()).unwrap().is_none());
        assert!(folder.exists(), "a young empty claim may be in the making");
    }
}
