//! The ledger of done jobs: for each job name, the content hashes of the model, the hints and
//! the side files the hints name (SVG and PNG units, [`super::sides::named`]) that made its
//! output. A job whose output exists and whose inputs hash the same is not
//! redone (so kept inputs are not processed again, and a re-dropped file is a no-op).
//!
//! Entries live in `IN/.tabby-watch/ledger/NAME.json`, written atomically after the outputs
//! and before the inputs are moved, so a crash between the two finds the job done.
//!
//! # Errors
//! Reading is lenient (a missing or unreadable entry means "not done"); writing returns the
//! I/O error.

use crate::io::atomic;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The inputs of one job, by content.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Inputs {
    /// SHA-256 of the model file, lowercase hex.
    pub model: String,
    /// SHA-256 of the hints file, lowercase hex.
    pub hints: String,
    /// SHA-256 of each side file the hints name, by its path relative to the hints file's
    /// folder; [`MISSING`] for one that cannot be read. Absent in entries written before side
    /// files were hashed, which then never match a job that names one.
    #[serde(default)]
    pub sides: BTreeMap<String, String>,
}

/// The hash recorded for a side file that cannot be read.
pub const MISSING: &str = "missing";

impl Inputs {
    /// Hashes the model, the hints and each side file the hints name (looked up beside the
    /// hints file), so that a unit changed under the same name makes the job run again.
    pub fn of(model: &Path, hints: &Path) -> std::io::Result<Inputs> {
        let hints_bytes = std::fs::read(hints)?;
        let folder = hints.parent().unwrap_or(Path::new(""));
        let sides = super::sides::named(hints)
            .into_iter()
            .map(|relative| {
                let hash = std::fs::read(folder.join(&relative))
                    .map_or_else(|_| MISSING.to_owned(), |b| sha256(&b));
                (relative.to_string_lossy().into_owned(), hash)
            })
            .collect();
        Ok(Inputs {
            model: sha256(&std::fs::read(model)?),
            hints: sha256(&hints_bytes),
            sides,
        })
    }
}

fn sha256(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The ledger folder.
#[derive(Clone, Debug)]
pub struct Ledger {
    dir: PathBuf,
}

impl Ledger {
    /// The ledger in `dir`.
    pub fn new(dir: PathBuf) -> Ledger {
        Ledger { dir }
    }

    fn entry(&self, name: &str) -> PathBuf {
        self.dir.join(format!("{name}.json"))
    }

    /// The inputs recorded for `name`, if any.
    pub fn get(&self, name: &str) -> Option<Inputs> {
        let text = std::fs::read(self.entry(name)).ok()?;
        serde_json::from_slice(&text).ok()
    }

    /// Records the inputs of `name`'s output.
    pub fn put(&self, name: &str, inputs: &Inputs) -> std::io::Result<()> {
        std::fs::create_dir_all(&self.dir)?;
        let text = serde_json::to_vec_pretty(inputs).map_err(std::io::Error::other)?;
        atomic::write(&self.entry(name), &text)
    }

    /// Forgets `name` (its output was replaced by an error).
    pub fn remove(&self, name: &str) {
        let _ = std::fs::remove_file(self.entry(name));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entries_round_trip_and_hash_content() {
        let dir = tempfile::tempdir().unwrap();
        let (m, h) = (dir.path().join("m.stl"), dir.path().join("m.tabby.json"));
        std::fs::write(&m, b"abc").unwrap();
        std::fs::write(&h, b"{}").unwrap();
        let inputs = Inputs::of(&m, &h).unwrap();
        assert_eq!(
            inputs.model,
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        let ledger = Ledger::new(dir.path().join("ledger"));
        assert_eq!(ledger.get("m"), None);
        ledger.put("m", &inputs).unwrap();
        assert_eq!(ledger.get("m"), Some(inputs.clone()));
        std::fs::write(&m, b"abd").unwrap();
        assert_ne!(Inputs::of(&m, &h).unwrap(), inputs);
        ledger.remove("m");
        assert_eq!(ledger.get("m"), None);
    }

    #[test]
    fn a_side_file_the_hints_name_is_hashed_and_an_old_entry_still_reads() {
        let dir = tempfile::tempdir().unwrap();
        let (m, h) = (dir.path().join("m.stl"), dir.path().join("m.tabby.json"));
        std::fs::write(&m, b"abc").unwrap();
        let hints = r#"{"version": 1, "textures": [{"element": {"shape": {"svg": {"file": "leaf.svg", "width": 5}}, "kind": "bump", "depth": 1}, "demonstration": [{"at": [0, 0, 0]}]}]}"#;
        std::fs::write(&h, hints).unwrap();
        let without = Inputs::of(&m, &h).unwrap();
        assert_eq!(without.sides["leaf.svg"], MISSING);
        std::fs::write(dir.path().join("leaf.svg"), b"<svg/>").unwrap();
        let first = Inputs::of(&m, &h).unwrap();
        assert_ne!(first.sides["leaf.svg"], MISSING);
        std::fs::write(dir.path().join("leaf.svg"), b"<svg></svg>").unwrap();
        assert_ne!(Inputs::of(&m, &h).unwrap(), first);
        let old: Inputs = serde_json::from_str(r#"{"model": "a", "hints": "b"}"#).unwrap();
        assert!(old.sides.is_empty());
    }
}
