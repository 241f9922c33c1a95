//! Reading and writing models: STL, OBJ and 3MF.
//!
//! Every reader takes the file's bytes and returns either a [`Model`] or a typed error that
//! says what is wrong and where. No reader panics on any input; each has a fuzz target.

pub mod atomic;
pub mod file;
pub mod obj;
pub mod stl;
pub mod threemf;

use crate::mesh::Mesh;
use std::path::{Path, PathBuf};

/// A length unit, as 3MF names them.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Unit {
    /// 0.001 mm.
    Micron,
    /// The default for STL, OBJ and new 3MF files.
    #[default]
    Millimeter,
    /// 10 mm.
    Centimeter,
    /// 25.4 mm.
    Inch,
    /// 304.8 mm.
    Foot,
    /// 1000 mm.
    Meter,
}

impl Unit {
    /// Every unit, in the order 3MF lists them.
    pub const ALL: [Unit; 6] = [
        Unit::Micron,
        Unit::Millimeter,
        Unit::Centimeter,
        Unit::Inch,
        Unit::Foot,
        Unit::Meter,
    ];

    /// The unit's name in a 3MF `unit` attribute.
    pub fn name(self) -> &'static str {
        match self {
            Unit::Micron => "micron",
            Unit::Millimeter => "millimeter",
            Unit::Centimeter => "centimeter",
            Unit::Inch => "inch",
            Unit::Foot => "foot",
            Unit::Meter => "meter",
        }
    }

    /// The unit named by a 3MF `unit` attribute.
    pub fn from_name(name: &str) -> Option<Unit> {
        Unit::ALL.into_iter().find(|u| u.name() == name)
    }

    /// How many millimetres one of this unit is.
    pub fn in_mm(self) -> f64 {
        match self {
            Unit::Micron => 0.001,
            Unit::Millimeter => 1.0,
            Unit::Centimeter => 10.0,
            Unit::Inch => 25.4,
            Unit::Foot => 304.8,
            Unit::Meter => 1000.0,
        }
    }
}

/// The file formats tabby reads and writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// STL, binary or ASCII.
    Stl,
    /// Wavefront OBJ.
    Obj,
    /// 3D Manufacturing Format.
    ThreeMf,
}

impl Format {
    /// The format a file name's extension names, case-insensitively.
    pub fn from_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "stl" => Some(Format::Stl),
            "obj" => Some(Format::Obj),
            "3mf" => Some(Format::ThreeMf),
            _ => None,
        }
    }
}

/// One mesh of a model, with the name the file gave it.
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    /// The name from the file: an OBJ `o`/`g` line, a 3MF object's `name`, an STL `solid` line.
    pub name: Option<String>,
    /// The 3MF object id, where there is one.
    pub id: Option<u32>,
    /// The mesh as the file stores it, not welded.
    pub mesh: Mesh,
}

/// What a reader returns: the model's objects, in the file's order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Model {
    /// The unit of every coordinate.
    pub unit: Unit,
    /// The objects; for a 3MF, one per build item, placed in the build's frame.
    pub objects: Vec<Object>,
    /// Things worth telling the user that did not stop the read.
    pub warnings: Vec<String>,
}

impl Model {
    /// All objects as one mesh.
    pub fn merged(&self) -> Mesh {
        let mut m = Mesh::default();
        for o in &self.objects {
            m.append(&o.mesh);
        }
        m
    }
}

/// A failure to read a model file.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file could not be opened or read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// The file is not a regular file, or is larger than the limit.
    #[error("{source}")]
    File {
        /// Why it was not read.
        source: Box<file::FileError>,
    },
    /// The file name has no extension that names a format tabby reads.
    #[error("{path}: unknown model format (expected .stl, .obj or .3mf)")]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// The STL file is malformed.
    #[error("{path}: {source}")]
    Stl {
        /// The file.
        path: PathBuf,
        /// What is wrong, and where.
        source: stl::StlError,
    },
    /// The OBJ file is malformed.
    #[error("{path}: {source}")]
    Obj {
        /// The file.
        path: PathBuf,
        /// What is wrong, and where.
        source: obj::ObjError,
    },
    /// The 3MF file is malformed or uses what tabby does not support.
    #[error("{path}: {source}")]
    ThreeMf {
        /// The file.
        path: PathBuf,
        /// What is wrong, and where.
        source: threemf::ThreeMfError,
    },
}

/// The bytes of the model file at `path`: a regular file of at most `limit` bytes (see
/// [`file::read_regular`]).
///
/// # Errors
/// [`ReadError::Io`] when it cannot be read, [`ReadError::File`] when it is not a regular file
/// or is too large.
pub fn read_bytes(path: &Path, limit: u64) -> Result<Vec<u8>, ReadError> {
    file::read_regular(path, limit, "a model").map_err(|e| match e {
        file::FileError::Io { path, source } => ReadError::Io { path, source },
        source => ReadError::File {
            source: Box::new(source),
        },
    })
}

/// Reads the model at `path`, choosing the reader by the file's extension; the file may be at
/// most [`file::FileLimits::DEFAULT`]'s model size.
///
/// # Errors
/// [`ReadError`] when the file cannot be read or is malformed.
pub fn read_path(path: &Path) -> Result<Model, ReadError> {
    read_path_limited(path, file::FileLimits::DEFAULT.model)
}

/// As [`read_path`], for a file of at most `limit` bytes.
///
/// # Errors
/// [`ReadError`] when the file cannot be read, is too large, or is malformed.
pub fn read_path_limited(path: &Path, limit: u64) -> Result<Model, ReadError> {
    let format = Format::from_path(path).ok_or_else(|| ReadError::UnknownFormat {
        path: path.to_owned(),
    })?;
    let bytes = read_bytes(path, limit)?;
    let path = path.to_owned();
    match format {
        Format::Stl => stl::read(&bytes).map_err(|source| ReadError::Stl { path, source }),
        Format::Obj => obj::read(&bytes).map_err(|source| ReadError::Obj { path, source }),
        Format::ThreeMf => threemf::read(&bytes)
            .map(|p| p.to_model())
            .map_err(|source| ReadError::ThreeMf { path, source }),
    }
}
