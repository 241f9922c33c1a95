//! Files read from disk: regular files only, of bounded size, and side files confined to the
//! folder of the hints that name them.
//!
//! A print server's watch folder takes files from other people, and the daemon may be able to
//! read more than they can. Every input tabby opens goes through [`read_regular`]:
//!
//! 1. The path's metadata is read first (following links, as opening would): a directory, a
//!    FIFO, a socket or a device is refused before anything is opened, so a FIFO cannot block
//!    the reader and `/dev/zero` cannot fill the memory.
//! 2. The file is opened with `O_NONBLOCK` (a FIFO swapped in after the first look still cannot
//!    block) and looked at again through the open descriptor, so what is read is what was
//!    checked.
//! 3. It is read through a cap: a file larger than its limit is refused by its size, and a file
//!    that grows while it is read is cut off one byte past the limit and refused.
//!
//! A *side file* is a file that a hints file names (an SVG unit today). [`SideFiles::resolve`]
//! joins the name to the hints file's folder; when the side files are confined (the default,
//! and always in the watch daemon), the name must be relative, and the file's real path, with
//! every symbolic link resolved, must lie inside the folder's real path: an absolute path, a
//! `..` that leaves the folder and a link that points out of it are refused. A link that stays
//! inside the folder is followed.
//!
//! # Errors
//! [`FileError`]: each variant names the file and what is wrong with it.

use std::fs::{File, Metadata};
use std::io::Read;
use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
use std::path::{Component, Path, PathBuf};

/// The largest files tabby reads, in bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FileLimits {
    /// A model (STL, OBJ, 3MF). Default: 4 GiB.
    pub model: u64,
    /// A hints file. Default: 1 MiB.
    pub hints: u64,
    /// A side file named by the hints (an SVG unit). Default: 16 MiB.
    pub side: u64,
}

impl FileLimits {
    /// The defaults, as documented on each field.
    pub const DEFAULT: FileLimits = FileLimits {
        model: 4 << 30,
        hints: 1 << 20,
        side: 16 << 20,
    };
}

impl Default for FileLimits {
    fn default() -> Self {
        FileLimits::DEFAULT
    }
}

/// Why a file was not read.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// The path is not a regular file.
    #[error("{}: not a regular file but {what}; give a file", path.display())]
    NotRegular {
        /// The path.
        path: PathBuf,
        /// What it is: "a directory", "a FIFO", …
        what: &'static str,
    },
    /// The file is larger than its limit.
    #[error("{}: larger than the limit of {} for {role}", path.display(), human_bytes(*limit))]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// What the file is for ("a hints file", "an SVG unit", "a model").
        role: &'static str,
        /// The limit in bytes.
        limit: u64,
    },
    /// A side file's name leaves the hints file's folder.
    #[error(
        "{}: {how}, outside the hints file's folder {}; side files must be inside it (on the command line, --allow-outside lifts this for your own files)",
        path.display(),
        folder.display()
    )]
    Outside {
        /// The name, as the hints give it (joined to the folder when relative).
        path: PathBuf,
        /// The folder it must stay in.
        folder: PathBuf,
        /// How it leaves: "an absolute path", "`..` leaves the folder", "a link to …".
        how: String,
    },
    /// The file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

impl FileError {
    /// The underlying I/O error, if this is one (for the exit code: a missing file is the
    /// user's, a full disk the environment's).
    pub fn io(&self) -> Option<&std::io::Error> {
        match self {
            FileError::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// `bytes` as a short size ("16 MiB").
fn human_bytes(bytes: u64) -> String {
    const UNITS: [&str; 4] = ["bytes", "KiB", "MiB", "GiB"];
    let mut value = bytes;
    let mut unit = 0;
    while unit + 1 < UNITS.len() && value >= 1024 && value.is_multiple_of(1024) {
        value /= 1024;
        unit += 1;
    }
    format!("{value} {}", UNITS[unit])
}

/// What a file's metadata says it is, when it is not a regular file ("a FIFO", …; metadata
/// read without following links names a link "a symbolic link").
pub fn not_regular(meta: &Metadata) -> Option<&'static str> {
    let t = meta.file_type();
    if t.is_file() {
        None
    } else if t.is_symlink() {
        Some("a symbolic link")
    } else if t.is_dir() {
        Some("a directory")
    } else if t.is_fifo() {
        Some("a FIFO")
    } else if t.is_socket() {
        Some("a socket")
    } else if t.is_block_device() || t.is_char_device() {
        Some("a device")
    } else {
        Some("not a file")
    }
}

/// Reads the regular file at `path`, at most `limit` bytes; `role` names what it is for in
/// the error ("a model").
///
/// # Errors
/// [`FileError::NotRegular`], [`FileError::TooLarge`], [`FileError::Io`].
pub fn read_regular(path: &Path, limit: u64, role: &'static str) -> Result<Vec<u8>, FileError> {
    let io = |source| FileError::Io {
        path: path.to_owned(),
        source,
    };
    let refuse = |meta: &Metadata| -> Result<(), FileError> {
        if let Some(what) = not_regular(meta) {
            return Err(FileError::NotRegular {
                path: path.to_owned(),
                what,
            });
        }
        if meta.len() > limit {
            return Err(FileError::TooLarge {
                path: path.to_owned(),
                role,
                limit,
            });
        }
        Ok(())
    };
    refuse(&std::fs::metadata(path).map_err(io)?)?;
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(io)?;
    refuse(&file.metadata().map_err(io)?)?;
    read_capped(file, limit, path, role)
}

/// Reads `file` to its end, refusing it once it gives more than `limit` bytes.
fn read_capped(
    file: File,
    limit: u64,
    path: &Path,
    role: &'static str,
) -> Result<Vec<u8>, FileError> {
    let mut bytes = Vec::new();
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|source| FileError::Io {
            path: path.to_owned(),
            source,
        })?;
    if bytes.len() as u64 > limit {
        return Err(FileError::TooLarge {
            path: path.to_owned(),
            role,
            limit,
        });
    }
    Ok(bytes)
}

/// Reads the regular text file at `path`, at most `limit` bytes, as UTF-8.
///
/// # Errors
/// As [`read_regular`]; text that is not UTF-8 is a [`FileError::Io`] of kind `InvalidData`.
pub fn read_text(path: &Path, limit: u64, role: &'static str) -> Result<String, FileError> {
    let bytes = read_regular(path, limit, role)?;
    String::from_utf8(bytes).map_err(|e| FileError::Io {
        path: path.to_owned(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, e.utf8_error()),
    })
}

/// Where the files that a hints file names are looked up, and whether they must stay there.
#[derive(Clone, Copy, Debug)]
pub struct SideFiles<'a> {
    /// The hints file's folder: relative names are joined to it.
    pub folder: &'a Path,
    /// Whether names must stay inside `folder` (see the module docs). Default: true.
    pub confined: bool,
    /// The largest side file read, in bytes. Default: [`FileLimits::DEFAULT`]'s `side`.
    pub limit: u64,
}

impl<'a> SideFiles<'a> {
    /// Side files of the hints in `folder`, confined, with the default limit.
    pub fn confined(folder: &'a Path) -> SideFiles<'a> {
        SideFiles {
            folder,
            confined: true,
            limit: FileLimits::DEFAULT.side,
        }
    }

    /// The path of the side file `name`.
    ///
    /// # Errors
    /// [`FileError::Outside`] when confined and `name` leaves the folder (by an absolute path,
    /// `..`, or a link); [`FileError::Io`] when a confined name cannot be resolved (it does not
    /// exist).
    pub fn resolve(&self, name: &Path) -> Result<PathBuf, FileError> {
        let joined = self.folder.join(name);
        if !self.confined {
            return Ok(joined);
        }
        let outside = |how: &str| FileError::Outside {
            path: joined.clone(),
            folder: self.folder.to_owned(),
            how: how.to_owned(),
        };
        if name.has_root() || name.components().any(|c| matches!(c, Component::Prefix(_))) {
            return Err(outside("an absolute path"));
        }
        let mut depth = 0usize;
        for c in name.components() {
            match c {
                Component::ParentDir if depth == 0 => {
                    return Err(outside("`..` leaves the folder"));
                }
                Component::ParentDir => depth -= 1,
                Component::Normal(_) => depth += 1,
                _ => {}
            }
        }
        let io = |path: &Path| {
            let path = path.to_owned();
            move |source| FileError::Io { path, source }
        };
        let folder = self.folder.canonicalize().map_err(io(self.folder))?;
        let real = joined.canonicalize().map_err(io(&joined))?;
        if !real.starts_with(&folder) {
            return Err(outside(&format!("a link to {}", real.display())));
        }
        Ok(real)
    }

    /// Reads the side file `name` (resolved as [`SideFiles::resolve`] does) as a regular
    /// file of at most [`SideFiles::limit`] bytes; `role` names it in errors.
    ///
    /// # Errors
    /// As [`SideFiles::resolve`] and [`read_regular`].
    pub fn read(&self, name: &Path, role: &'static str) -> Result<Vec<u8>, FileError> {
        read_regular(&self.resolve(name)?, self.limit, role)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::symlink;

    fn folder() -> tempfile::TempDir {
        let dir = tempfile::tempdir().expect("temp dir");
        std::fs::create_dir(dir.path().join("in")).expect("in");
        std::fs::write(dir.path().join("in/unit.svg"), b"<svg/>").expect("unit");
        std::fs::write(dir.path().join("secret.txt"), b"secret").expect("secret");
        dir
    }

    #[test]
    fn a_name_inside_the_folder_is_read() {
        let dir = folder();
        let inside = dir.path().join("in");
        let side = SideFiles::confined(&inside);
        assert_eq!(
            side.read(Path::new("unit.svg"), "an SVG unit")
                .expect("read"),
            b"<svg/>"
        );
        std::fs::create_dir(dir.path().join("in/sub")).expect("sub");
        assert_eq!(
            side.read(Path::new("./sub/../unit.svg"), "an SVG unit")
                .expect("read"),
            b"<svg/>"
        );
        let missing = side
            .read(Path::new("gone.svg"), "an SVG unit")
            .expect_err("missing");
        assert_eq!(
            missing.io().map(std::io::Error::kind),
            Some(std::io::ErrorKind::NotFound)
        );
    }

    #[test]
    fn absolute_dotdot_and_links_out_are_refused_when_confined() {
        let dir = folder();
        let inside = dir.path().join("in");
        symlink(dir.path().join("secret.txt"), inside.join("link.svg")).expect("link");
        symlink(inside.join("unit.svg"), inside.join("ok.svg")).expect("link");
        let side = SideFiles::confined(&inside);
        let secret = dir.path().join("secret.txt");
        for (name, how) in [
            (secret.as_path(), "an absolute path"),
            (Path::new("../secret.txt"), "`..` leaves the folder"),
            (Path::new("a/../../secret.txt"), "`..` leaves the folder"),
            (Path::new("link.svg"), "a link to "),
        ] {
            match side.read(name, "an SVG unit") {
                Err(FileError::Outside { how: h, .. }) => {
                    assert!(h.starts_with(how), "{}: {h}", name.display())
                }
                other => panic!("{}: {other:?}", name.display()),
            }
        }
        assert_eq!(
            side.read(Path::new("ok.svg"), "an SVG unit")
                .expect("inside link"),
            b"<svg/>"
        );
        let open = SideFiles {
            confined: false,
            ..side
        };
        assert_eq!(
            open.read(Path::new("../secret.txt"), "x")
                .expect("unconfined"),
            b"secret"
        );
        assert_eq!(open.read(&secret, "x").expect("unconfined"), b"secret");
    }

    #[test]
    fn special_files_are_refused_before_they_are_read() {
        let dir = folder();
        let fifo = dir.path().join("pipe.stl");
        let c = std::ffi::CString::new(fifo.as_os_str().as_encoded_bytes()).expect("path");
        // SAFETY: a valid NUL-terminated path; mkfifo only creates a file.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        for (path, what) in [
            (fifo.as_path(), "a FIFO"),
            (Path::new("/dev/zero"), "a device"),
            (dir.path(), "a directory"),
        ] {
            match read_regular(path, 1 << 20, "a model") {
                Err(FileError::NotRegular { what: w, .. }) => assert_eq!(w, what),
                other => panic!("{}: {other:?}", path.display()),
            }
        }
    }

    #[test]
    fn a_file_over_its_limit_is_refused() {
        let dir = folder();
        let path = dir.path().join("secret.txt");
        assert!(matches!(
            read_regular(&path, 5, "a hints file"),
            Err(FileError::TooLarge { limit: 5, .. })
        ));
        assert_eq!(
            read_regular(&path, 6, "a hints file").expect("fits"),
            b"secret"
        );
        let open = || File::open(&path).expect("open");
        assert!(read_capped(open(), 3, &path, "x").is_err());
        assert_eq!(read_capped(open(), 6, &path, "x").expect("fits"), b"secret");
        assert_eq!(human_bytes(16 << 20), "16 MiB");
        assert_eq!(human_bytes(1000), "1000 bytes");
    }
}
