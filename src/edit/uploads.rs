//! An SVG unit uploaded from the page: checked as `tabby apply` checks an SVG side file, kept
//! aside until "Save" writes it beside the sidecar.
//!
//! # Method
//! 1. `POST /svg` takes the file's text (within the request limit and the side-file limit of
//!    [`FileLimits::DEFAULT`]) and reads it with [`crate::shape::svg::drawing`], the reader of
//!    every SVG unit, so a malformed file gets the message `tabby apply` would print for it.
//! 2. The file is named after the model, never by the request: `part.unit.svg` beside
//!    `part.stl` ([`Uploads::FILE_SUFFIX`]); the hints name it as any SVG unit,
//!    `{"svg": {"file": "part.unit.svg", "width": w}}`.
//! 3. Until it is saved it waits in a hidden folder of the model's folder,
//!    `.part.tabby-edit/` (so nothing beside the model changes before "Save"), and a suggestion
//!    whose hints name it reads its side files from there (the hints as if they were the
//!    sidecar in that folder).
//! 4. "Save" and "Apply" write it, atomically, into the folder the hints go to before the
//!    hints themselves; once it lies beside the model the waiting copy and its folder are
//!    removed.
//!
//! # Errors
//! A [`Refusal`]: a file too large, one the SVG reader refuses, or a folder or file that
//! cannot be written.

use super::folders::Folders;
use crate::failure::{ErrorKind, ErrorRecord};
use crate::io::atomic;
use crate::io::file::FileLimits;
use std::path::{Path, PathBuf};

/// The width, in millimetres, an upload is read at to check it (a unit's width is the hints'
/// to choose; the reader's checks do not depend on it but for the flattening tolerance).
const CHECK_WIDTH: f64 = 10.0;

/// Why an upload, or writing it out, was refused: its HTTP status and error record.
pub struct Refusal {
    /// 413 too large, 400 not an SVG unit, 403 a link out of the folder, 500 the disk.
    pub status: u16,
    /// What was wrong, as `tabby apply --json` would say it.
    pub record: Box<ErrorRecord>,
}

/// The uploaded SVG unit of one model, if any.
pub struct Uploads {
    /// Where it waits before "Save": `.part.tabby-edit/` in the model's folder.
    staging: PathBuf,
    /// Its file name, `part.unit.svg`.
    name: String,
    /// Whether an upload waits in `staging` that the model's folder does not hold yet.
    pending: bool,
}

impl Uploads {
    /// What the uploaded file's name adds to the model's stem.
    pub const FILE_SUFFIX: &'static str = ".unit.svg";

    /// No upload yet for the model of `folders`.
    pub fn new(folders: &Folders) -> Uploads {
        let stem = folders.stem();
        Uploads {
            staging: folders.model_folder.join(format!(".{stem}.tabby-edit")),
            name: format!("{stem}{}", Self::FILE_SUFFIX),
            pending: false,
        }
    }

    /// The name the hints give the uploaded unit.
    pub fn file_name(&self) -> &str {
        &self.name
    }

    /// Checks `svg` as an SVG unit and keeps it, replacing an earlier upload.
    ///
    /// # Errors
    /// 413 beyond the side-file limit, 400 with the SVG reader's message, 403 or 500 when the
    /// waiting folder cannot be written.
    pub fn add(&mut self, folders: &Folders, svg: &[u8], tolerance: f64) -> Result<(), Refusal> {
        let limit = FileLimits::DEFAULT.side;
        if svg.len() as u64 > limit {
            return Err(refusal(
                413,
                ErrorKind::Usage,
                format!("the SVG is larger than {limit} bytes"),
            ));
        }
        let beside = folders.model_folder.join(&self.name);
        crate::shape::svg::drawing(svg, &beside, CHECK_WIDTH, tolerance)
            .map_err(|e| refusal(400, ErrorKind::Shape, e.to_string()))?;
        self.make_staging()?;
        write(&self.staging, &self.staging.join(&self.name), svg)?;
        self.pending = true;
        Ok(())
    }

    /// The hints path a suggestion of `text` is read as: inside the waiting folder when an
    /// upload waits there and the hints name it, else `None` (the sidecar's own).
    pub fn hints_path(&self, folders: &Folders, text: &str) -> Option<PathBuf> {
        let sidecar = folders.sidecar();
        let name = sidecar.file_name()?;
        (self.pending && self.named_by(text)).then(|| self.staging.join(name))
    }

    /// Writes a waiting upload that `text` names into `folder` (the model's, or the watch
    /// folder), before the hints; once it is beside the model, the waiting copy goes.
    ///
    /// # Errors
    /// 403 for a link out of `folder`, 500 when it cannot be written.
    pub fn write_for(
        &mut self,
        folders: &Folders,
        folder: &Path,
        text: &str,
    ) -> Result<Option<PathBuf>, Refusal> {
        if !(self.pending && self.named_by(text)) {
            return Ok(None);
        }
        let waiting = self.staging.join(&self.name);
        let svg = std::fs::read(&waiting).map_err(|e| disk(&waiting, &e))?;
        let written = write(folder, &folder.join(&self.name), &svg)?;
        if folder == folders.model_folder {
            self.pending = false;
            // What is left is ours; a failure to tidy it does not undo the save.
            let _ = std::fs::remove_file(&waiting);
            let _ = std::fs::remove_dir(&self.staging);
        }
        Ok(Some(written))
    }

    /// Whether the hints `text` name the uploaded file as an SVG unit.
    fn named_by(&self, text: &str) -> bool {
        let Ok(hints) = serde_json::from_str::<serde_json::Value>(text) else {
            return false;
        };
        (hints["textures"].as_array().into_iter().flatten())
            .any(|t| t["element"]["shape"]["svg"]["file"].as_str() == Some(self.name.as_str()))
    }

    /// The waiting folder, made if missing; a link or a file in its place is refused.
    fn make_staging(&self) -> Result<(), Refusal> {
        match std::fs::symlink_metadata(&self.staging) {
            Ok(m) if m.is_dir() => Ok(()),
            Ok(_) => Err(refusal(
                403,
                ErrorKind::Usage,
                format!("{} is not a folder of the editor's", self.staging.display()),
            )),
            Err(_) => {
                use std::os::unix::fs::DirBuilderExt;
                (std::fs::DirBuilder::new().mode(0o700))
                    .create(&self.staging)
                    .map_err(|e| disk(&self.staging, &e))
            }
        }
    }
}

fn refusal(status: u16, kind: ErrorKind, message: String) -> Refusal {
    Refusal {
        status,
        record: Box::new(ErrorRecord::new(kind, message)),
    }
}

fn disk(path: &Path, e: &std::io::Error) -> Refusal {
    refusal(
        500,
        ErrorKind::Environment,
        format!("{}: {e}", path.display()),
    )
}

/// Writes `path` (a file in `folder`) whole or not at all, refusing a link out of `folder`.
fn write(folder: &Path, path: &Path, bytes: &[u8]) -> Result<PathBuf, Refusal> {
    let path =
        Folders::inside(folder, path).map_err(|e| refusal(403, ErrorKind::Usage, e.to_string()))?;
    atomic::write(&path, bytes).map_err(|e| disk(&path, &e))?;
    Ok(path)
}
