//! Side files: the SVG and PNG units a job's sidecar names, which arrive in `IN` beside it and
//! leave with the job.
//!
//! # Method
//!
//! 1. [`named`]: before the sidecar moves, the files its textures' `svg` and `image` shapes
//!    name, as paths relative to `IN`. A name that is absolute or leaves `IN` is not a side
//!    file of `IN` and is left alone (the job itself fails on it: `apply` confines side files
//!    to the hints file's folder).
//! 2. [`finish`]: once the job's model and sidecar have gone to `IN/done/` or `IN/failed/` (or
//!    were deleted), each side file follows them, under its relative path, unless a sidecar
//!    still in `IN` or the folder default `IN/.tabby.json` names it too: then it stays for
//!    that job, and the last job that names it takes it. A job whose hints are the folder
//!    default leaves its side files, which every job may share.
//!
//! Only regular files move: a link or a special file under a side file's name is left where it
//! is, as the daemon leaves every such file in `IN`.
//!
//! # Complexity
//!
//! [`finish`] parses every sidecar in `IN` (each at most the hints cap, 1 MiB), once per
//! finished job that has side files.
//!
//! # Errors
//!
//! None escape: a sidecar that cannot be read names no side file, and a side file that cannot
//! be moved is logged and left in `IN`.

use crate::hints::{self, Hints};
use crate::shape::Shape;
use std::collections::BTreeSet;
use std::fs;
use std::path::{Component, Path, PathBuf};

/// What happens to a finished job's side files.
#[derive(Clone, Copy, Debug)]
pub enum SideFate<'a> {
    /// Moved into this folder (`IN/done/` or `IN/failed/`).
    MoveTo(&'a Path),
    /// Deleted.
    Delete,
    /// Left in `IN`.
    Keep,
}

/// The side files the hints file `sidecar` names, relative to its folder; none when it cannot
/// be read.
pub fn named(sidecar: &Path) -> Vec<PathBuf> {
    match hints::read_path(sidecar) {
        Ok(h) => side_files(&h),
        Err(_) => Vec::new(),
    }
}

/// The files `hints`' shapes name that stay inside its folder, relative to it, in order and
/// without repeats.
fn side_files(hints: &Hints) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = Vec::new();
    for t in &hints.textures {
        let file = match &t.element.shape {
            Shape::Svg { file, .. } | Shape::Image { file, .. } => file,
            _ => continue,
        };
        let inside = file.components().all(|c| matches!(c, Component::Normal(_)));
        if inside && !file.as_os_str().is_empty() && !out.contains(file) {
            out.push(file.clone());
        }
    }
    out
}

/// The side files that the sidecars still in `input` and its folder default name.
fn named_in(input: &Path, folder_default: &Path) -> BTreeSet<PathBuf> {
    let mut out = BTreeSet::new();
    let Ok(entries) = fs::read_dir(input) else {
        return out;
    };
    for e in entries.flatten() {
        let path = e.path();
        let sidecar = e.file_name().to_string_lossy().ends_with(".tabby.json");
        if (sidecar || path == folder_default) && e.file_type().is_ok_and(|t| t.is_file()) {
            out.extend(named(&path));
        }
    }
    out
}

/// Sends the side files `names` (relative to `input`) of a finished job to `fate`, but for
/// those that a sidecar still in `input` or the folder default `folder_default` names.
pub fn finish(input: &Path, folder_default: &Path, names: &[PathBuf], fate: SideFate) {
    if names.is_empty() || matches!(fate, SideFate::Keep) {
        return;
    }
    let shared = named_in(input, folder_default);
    for name in names.iter().filter(|n| !shared.contains(*n)) {
        let from = input.join(name);
        if !fs::symlink_metadata(&from).is_ok_and(|m| m.file_type().is_file()) {
            continue;
        }
        let result = match fate {
            SideFate::MoveTo(folder) => {
                let to = folder.join(name);
                to.parent()
                    .map_or(Ok(()), fs::create_dir_all)
                    .and_then(|()| fs::rename(&from, &to))
            }
            SideFate::Delete => fs::remove_file(&from),
            SideFate::Keep => Ok(()),
        };
        if let Err(e) = result {
            tracing::warn!(side_file = %from.display(), "finishing the side file: {e}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_files_inside_the_folder_are_side_files() {
        let dir = tempfile::tempdir().unwrap();
        let sidecar = dir.path().join("part.tabby.json");
        let texture = |file: &str| {
            format!(
                r#"{{"element": {{"shape": {{"svg": {{"file": "{file}", "width": 4}}}}, "kind": "bump", "depth": 1}},
                    "demonstration": [{{"at": [0, 0, 0]}}]}}"#
            )
        };
        let textures = [
            "leaf.svg",
            "art/leaf.svg",
            "../up.svg",
            "/abs.svg",
            "leaf.svg",
        ]
        .map(texture)
        .join(",");
        fs::write(
            &sidecar,
            format!(r#"{{"version": 1, "textures": [{textures}]}}"#),
        )
        .unwrap();
        assert_eq!(
            named(&sidecar),
            [PathBuf::from("leaf.svg"), PathBuf::from("art/leaf.svg")]
        );
        assert!(named(&dir.path().join("missing.tabby.json")).is_empty());
    }
}
