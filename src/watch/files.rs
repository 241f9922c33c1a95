//! Which files in the watched folder count, and when they have settled.
//!
//! A file is a *model* when its name is not hidden, not an editor or download leftover, and
//! ends in `.stl`, `.obj` or `.3mf` (any case). A *sidecar* ends in `.tabby.json`. A file has
//! *settled* when its signature (size, mtime, inode) has been the same at every look for at
//! least the settle time, measured with this process's monotonic clock.
//!
//! # Complexity
//! O(1) per observation (a hash map).

use std::collections::HashMap;
use std::fs::Metadata;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

/// What a name in the watched folder is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A model to texture.
    Model,
    /// A sidecar hints file, `NAME.tabby.json`.
    Sidecar,
    /// Anything else: hidden, temporary, partial, or not ours.
    Ignored,
}

/// Suffixes of files that are still being written or are scratch copies.
const SCRATCH: &[&str] = &[
    "~",
    ".tmp",
    ".temp",
    ".part",
    ".partial",
    ".crdownload",
    ".download",
    ".swp",
    ".bak",
];

/// What `name` is.
pub fn classify(name: &str) -> Kind {
    let lower = name.to_ascii_lowercase();
    if name.starts_with('.')
        || name.starts_with('~')
        || name.starts_with('#')
        || SCRATCH.iter().any(|s| lower.ends_with(s))
    {
        return Kind::Ignored;
    }
    if lower.ends_with(".tabby.json") && lower.len() > ".tabby.json".len() {
        return Kind::Sidecar;
    }
    let model = [".stl", ".obj", ".3mf"]
        .iter()
        .any(|ext| lower.ends_with(ext) && lower.len() > ext.len());
    if model { Kind::Model } else { Kind::Ignored }
}

/// The job name of a model: its file name without the extension (`part.stl` → `part`).
pub fn job_name(model: &Path) -> String {
    model
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned())
}

/// What identifies one version of a file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Signature {
    /// Its size in bytes.
    pub len: u64,
    /// Its modification time.
    pub mtime: Option<SystemTime>,
    /// Its inode (a file replaced by rename is a new one).
    pub inode: u64,
}

impl Signature {
    /// The signature of a file's metadata.
    pub fn of(meta: &Metadata) -> Signature {
        use std::os::unix::fs::MetadataExt;
        Signature {
            len: meta.len(),
            mtime: meta.modified().ok(),
            inode: meta.ino(),
        }
    }
}

#[derive(Debug)]
struct Seen {
    signature: Signature,
    since: Instant,
    looked: Instant,
}

/// Remembers each file's signature and since when it has held.
#[derive(Debug, Default)]
pub struct Settler {
    seen: HashMap<PathBuf, Seen>,
}

impl Settler {
    /// Records a look at `path` at `now`; returns since when its signature has held, if at
    /// least `settle` ago (it has settled), else `None`.
    pub fn observe(
        &mut self,
        path: &Path,
        signature: Signature,
        now: Instant,
        settle: Duration,
    ) -> Option<Instant> {
        let seen = self.seen.entry(path.to_owned()).or_insert(Seen {
            signature,
            since: now,
            looked: now,
        });
        if seen.signature != signature {
            seen.signature = signature;
            seen.since = now;
        }
        seen.looked = now;
        (now.duration_since(seen.since) >= settle).then_some(seen.since)
    }

    /// Forgets files not looked at since `before` (they are gone).
    pub fn forget_older(&mut self, before: Instant) {
        self.seen.retain(|_, s| s.looked >= before);
    }

    /// Forgets one file (it was claimed).
    pub fn forget(&mut self, path: &Path) {
        self.seen.remove(path);
    }

    /// How many files are being watched for settling.
    #[cfg(test)]
    pub fn len(&self) -> usize {
        self.seen.len()
    }

    /// Whether no file is being watched.
    #[cfg(test)]
    pub fn is_empty(&self) -> bool {
        self.seen.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_classified() {
        for model in ["part.stl", "Part.STL", "a.b.obj", "x.3mf", "part 2.stl"] {
            assert_eq!(classify(model), Kind::Model, "{model}");
        }
        assert_eq!(classify("part.tabby.json"), Kind::Sidecar);
        for ignored in [
            ".part.stl",
            ".tabby.json",
            "part.stl~",
            "part.stl.tmp",
            "part.stl.part",
            "part.stl.crdownload",
            "~$part.stl",
            "#part.stl#",
            "part.json",
            "part.svg",
            "stl",
            ".stl",
            "notes.txt",
            "part.stl.swp",
        ] {
            assert_eq!(classify(ignored), Kind::Ignored, "{ignored}");
        }
    }

    #[test]
    fn job_name_drops_the_extension() {
        assert_eq!(job_name(Path::new("/in/part.stl")), "part");
        assert_eq!(job_name(Path::new("a.b.3mf")), "a.b");
    }

    fn sig(len: u64) -> Signature {
        Signature {
            len,
            mtime: None,
            inode: 7,
        }
    }

    #[test]
    fn a_file_settles_only_after_holding_still() {
        let mut s = Settler::default();
        let p = Path::new("a.stl");
        let t0 = Instant::now();
        let settle = Duration::from_millis(1000);
        assert!(s.observe(p, sig(10), t0, settle).is_none());
        assert!(
            s.observe(p, sig(20), t0 + Duration::from_millis(900), settle)
                .is_none()
        );
        // Changed at 0.9 s: not settled at 1.5 s, settled at 1.9 s.
        assert!(
            s.observe(p, sig(20), t0 + Duration::from_millis(1500), settle)
                .is_none()
        );
        let since = s.observe(p, sig(20), t0 + Duration::from_millis(1900), settle);
        assert_eq!(since, Some(t0 + Duration::from_millis(900)));
        // A new inode (replaced by rename) starts over.
        let replaced = Signature {
            inode: 8,
            ..sig(20)
        };
        assert!(
            s.observe(p, replaced, t0 + Duration::from_millis(2000), settle)
                .is_none()
        );
    }

    #[test]
    fn files_not_seen_again_are_forgotten() {
        let mut s = Settler::default();
        let t0 = Instant::now();
        let settle = Duration::from_secs(1);
        s.observe(Path::new("a.stl"), sig(1), t0, settle);
        s.observe(Path::new("b.stl"), sig(1), t0 + settle, settle);
        s.forget_older(t0 + settle);
        assert_eq!(s.len(), 1);
        s.forget(Path::new("b.stl"));
        assert!(s.is_empty());
    }
}
