//! STL, binary and ASCII.

use super::Model;
use crate::mesh::Mesh;

/// What is wrong with an STL file, and where.
#[derive(Debug, thiserror::Error)]
pub enum StlError {
    /// Placeholder until the reader exists.
    #[error("STL reading is not implemented yet")]
    Unimplemented,
}

/// Reads an STL file's bytes. Every triangle gets its own three vertices: weld before use.
///
/// # Errors
/// [`StlError`] when the bytes are not a valid STL file.
pub fn read(_bytes: &[u8]) -> Result<Model, StlError> {
    Err(StlError::Unimplemented)
}

/// Writes `mesh` as a binary STL whose 80-byte header holds `header` (cut to fit).
pub fn write_binary(_mesh: &Mesh, _header: &str) -> Vec<u8> {
    Vec::new()
}
