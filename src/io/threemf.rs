//! 3MF: the core specification, with the production extension's multi-file layout.

use super::Model;

/// What is wrong with a 3MF file, and where.
#[derive(Debug, thiserror::Error)]
pub enum ThreeMfError {
    /// Placeholder until the reader exists.
    #[error("3MF reading is not implemented yet")]
    Unimplemented,
}

/// A 3MF package as read, kept whole so that it can be written back with one mesh replaced.
#[derive(Clone, Debug, Default)]
pub struct Package {}

impl Package {
    /// The model's build: one object per build item, flattened into the build's frame.
    pub fn to_model(&self) -> Model {
        Model::default()
    }
}

/// Reads a 3MF file's bytes.
///
/// # Errors
/// [`ThreeMfError`] when the bytes are not a valid 3MF package.
pub fn read(_bytes: &[u8]) -> Result<Package, ThreeMfError> {
    Err(ThreeMfError::Unimplemented)
}
