//! The folders the editor reads and writes, and nothing else.
//!
//! The model's folder holds the model, its sidecar hints and the outputs of "Apply"; the
//! `--to-folder` (a watch folder) receives the model and its hints on "Save". Every file the
//! editor writes is named after the model (`part.tabby.json`, `part.textured.3mf`,
//! `part.textured.report.json`, `DIR/part.stl`, an uploaded `part.unit.svg` and the folder
//! `.part.tabby-edit/` it waits in), never by a request, so a request cannot
//! name a path at all. What remains is a link: a name in the folder that is a symbolic link
//! leading out of it is refused for reading and for writing ([`Folders::inside`]), although
//! the atomic write would only replace the link.
//!
//! # Errors
//! [`FileError::Outside`] for a link that leaves its folder; [`EditError::Folder`] at start
//! for a folder that does not exist.

use super::EditError;
use crate::io::file::{FileError, SideFiles};
use std::path::{Path, PathBuf};

/// The editor's folders, resolved once at start.
pub struct Folders {
    /// The model file.
    pub model: PathBuf,
    /// The model's folder, canonical.
    pub model_folder: PathBuf,
    /// The watch folder "Save" writes into, canonical.
    pub to_folder: Option<PathBuf>,
}

impl Folders {
    /// The folders of `model` and `to_folder`.
    ///
    /// # Errors
    /// [`EditError::Folder`] when one does not exist or is not a folder.
    pub fn new(model: &Path, to_folder: Option<&Path>) -> Result<Folders, EditError> {
        let folder = model.parent().filter(|p| !p.as_os_str().is_empty());
        let model_folder = resolve(folder.unwrap_or(Path::new(".")))?;
        let name = model.file_name().ok_or_else(|| EditError::Folder {
            path: model.to_owned(),
            message: "not a file name".into(),
        })?;
        Ok(Folders {
            model: model_folder.join(name),
            model_folder,
            to_folder: to_folder.map(resolve).transpose()?,
        })
    }

    /// The model's file name without its extension (`part` of `part.stl`).
    pub fn stem(&self) -> String {
        (self.model.file_stem())
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    }

    /// The sidecar beside the model.
    pub fn sidecar(&self) -> PathBuf {
        crate::hints::sidecar_path(&self.model)
    }

    /// `path`, a file directly in `folder`, if it does not exist or stays inside `folder`
    /// when its links are followed.
    ///
    /// # Errors
    /// [`FileError::Outside`] for a link that leaves the folder.
    pub fn inside(folder: &Path, path: &Path) -> Result<PathBuf, FileError> {
        let Some(name) = path.file_name() else {
            return Err(FileError::Outside {
                path: path.to_owned(),
                folder: folder.to_owned(),
                how: "not a file name".into(),
            });
        };
        if std::fs::symlink_metadata(path).is_err() {
            return Ok(folder.join(name));
        }
        SideFiles::confined(folder).resolve(Path::new(name))
    }
}

/// `path` as a canonical folder.
fn resolve(path: &Path) -> Result<PathBuf, EditError> {
    let folder = path.canonicalize().map_err(|e| EditError::Folder {
        path: path.to_owned(),
        message: e.to_string(),
    })?;
    if !folder.is_dir() {
        return Err(EditError::Folder {
            path: path.to_owned(),
            message: "not a folder".into(),
        });
    }
    Ok(folder)
}
