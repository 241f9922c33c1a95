//! Wavefront OBJ: vertices and faces; texture coordinates and normals are ignored.

use super::Model;

/// What is wrong with an OBJ file, and where.
#[derive(Debug, thiserror::Error)]
pub enum ObjError {
    /// Placeholder until the reader exists.
    #[error("OBJ reading is not implemented yet")]
    Unimplemented,
}

/// Reads an OBJ file's bytes.
///
/// # Errors
/// [`ObjError`] when the bytes are not a valid OBJ file.
pub fn read(_bytes: &[u8]) -> Result<Model, ObjError> {
    Err(ObjError::Unimplemented)
}
