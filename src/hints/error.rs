//! The hints reader's errors: one variant per kind of bad input, each with its location.

use std::fmt;
use std::path::PathBuf;

/// Where in a hints file something is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// The hints file.
    pub path: PathBuf,
    /// The JSON pointer of the value (RFC 6901); empty for the whole document.
    pub pointer: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column, in characters.
    pub column: usize,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.path.display(), self.line, self.column)?;
        if !self.pointer.is_empty() {
            write!(f, " (at {})", self.pointer)?;
        }
        Ok(())
    }
}

/// Why a hints file was refused.
#[derive(Debug, thiserror::Error)]
pub enum HintsError {
    /// The file could not be read.
    #[error("{}: cannot read the hints file: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not a regular file, or is larger than the limit.
    #[error("{source}")]
    File {
        /// Why it was not read.
        source: Box<crate::io::file::FileError>,
    },
    /// The text is not JSON.
    #[error("{at}: not valid JSON: {message}")]
    Syntax {
        /// Where serde_json stopped.
        at: Location,
        /// serde_json's message.
        message: String,
    },
    /// The same key twice in one object.
    #[error("{at}: key {key:?} appears twice in this object; keep one")]
    DuplicateKey {
        /// The second occurrence.
        at: Location,
        /// The key.
        key: String,
    },
    /// A key the format does not have (a typo?).
    #[error(
        "{at}: unknown key {key:?}; expected one of {expected} (or a key starting with \"x-\")"
    )]
    UnknownKey {
        /// The key.
        at: Location,
        /// The key.
        key: String,
        /// The keys allowed here.
        expected: String,
    },
    /// A required key is absent.
    #[error("{at}: missing key {key:?}: {expected}")]
    MissingKey {
        /// The object that lacks it.
        at: Location,
        /// The key.
        key: &'static str,
        /// What it should hold.
        expected: String,
    },
    /// A value of the wrong JSON type.
    #[error("{at}: expected {expected}, found {found}")]
    WrongType {
        /// The value.
        at: Location,
        /// What was expected.
        expected: String,
        /// The JSON type found.
        found: &'static str,
    },
    /// A string that names none of the choices.
    #[error("{at}: unknown value {found:?}; expected one of {expected}")]
    UnknownName {
        /// The value.
        at: Location,
        /// The string found.
        found: String,
        /// The choices.
        expected: String,
    },
    /// An object that should have exactly one key (a choice such as a shape) has none or
    /// several.
    #[error("{at}: expected exactly one of {expected}, found {found}")]
    NotOneOf {
        /// The object.
        at: Location,
        /// The choices.
        expected: String,
        /// What the object held.
        found: String,
    },
    /// A number outside its range.
    #[error("{at}: {value} is out of range: expected {expected}")]
    OutOfRange {
        /// The value.
        at: Location,
        /// The number, as written.
        value: String,
        /// The range.
        expected: String,
    },
    /// An array with too few or too many elements.
    #[error("{at}: {found} elements; expected {expected}")]
    Length {
        /// The array.
        at: Location,
        /// Its length.
        found: usize,
        /// The allowed lengths.
        expected: String,
    },
    /// A `version` this build does not read.
    #[error("{at}: hints version {found}; this tabby reads version 1")]
    Version {
        /// The value.
        at: Location,
        /// The version found, as written.
        found: String,
    },
    /// A `points` shape that is not a simple polygon with holes inside it.
    #[error("{at}: not a valid polygon: {reason}")]
    InvalidPolygon {
        /// The ring.
        at: Location,
        /// What is wrong.
        reason: String,
    },
    /// Options that contradict each other.
    #[error("{at}: {reason}")]
    Conflict {
        /// The value that conflicts.
        at: Location,
        /// What conflicts with what, and what to do.
        reason: String,
    },
    /// `model_units` was given for a 3MF model, which states its own unit.
    #[error(
        "{at}: model_units is only for STL and OBJ models; a 3MF file states its own unit, remove the key"
    )]
    ModelUnitsFor3mf {
        /// The `model_units` key.
        at: Location,
    },
}

impl HintsError {
    /// The error of a hints file that [`crate::io::file`] did not read.
    pub fn file(e: crate::io::file::FileError) -> HintsError {
        match e {
            crate::io::file::FileError::Io { path, source } => HintsError::Io { path, source },
            source => HintsError::File {
                source: Box::new(source),
            },
        }
    }

    /// Where in the file the error is, when it is about the file's content.
    pub fn location(&self) -> Option<&Location> {
        match self {
            HintsError::Io { .. } | HintsError::File { .. } => None,
            HintsError::Syntax { at, .. }
            | HintsError::DuplicateKey { at, .. }
            | HintsError::UnknownKey { at, .. }
            | HintsError::MissingKey { at, .. }
            | HintsError::WrongType { at, .. }
            | HintsError::UnknownName { at, .. }
            | HintsError::NotOneOf { at, .. }
            | HintsError::OutOfRange { at, .. }
            | HintsError::Length { at, .. }
            | HintsError::Version { at, .. }
            | HintsError::InvalidPolygon { at, .. }
            | HintsError::Conflict { at, .. }
            | HintsError::ModelUnitsFor3mf { at } => Some(at),
        }
    }
}
