//! The binary form in which `GET /mesh` sends the model's welded objects to the page: a
//! million triangles is 24 MB here, against several times that as JSON, and the page reads
//! it into typed arrays without parsing.
//!
//! Every number is little-endian. The header:
//!
//! | bytes | what |
//! | --- | --- |
//! | 8 | the magic `TABBYMSH` |
//! | 4 | the format's version, `u32` 1 |
//! | 4 | the object count `n`, `u32` |
//!
//! then per object, in the model's order:
//!
//! | bytes | what |
//! | --- | --- |
//! | 4 | its vertex count `v`, `u32` |
//! | 4 | its triangle count `t`, `u32` |
//! | 48 | its placement on the build plate: 12 `f32`, the 3×3 matrix by columns, then the translation |
//! | 4 | its label's length `l` in bytes, `u32` |
//! | `l`, padded to a multiple of 4 | its label, UTF-8 |
//! | 12·`v` | its positions, `f32` x, y, z per vertex, in its own frame |
//! | 12·`t` | its triangles, `u32` vertex indices, counter-clockwise seen from outside |
//!
//! Every section starts on a multiple of 4 bytes, so the page takes `Float32Array` and
//! `Uint32Array` views of the buffer as they are.
//!
//! # Errors
//! [`WireError::TooLarge`] for a count or length beyond a `u32` (never a clamped value that
//! the page would misread).

pub mod suggestion;

use crate::pipeline::session::ShownObject;

/// The format's magic.
pub const MAGIC: &[u8; 8] = b"TABBYMSH";
/// The format's version.
pub const VERSION: u32 = 1;

/// What cannot be put in the binary forms.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum WireError {
    /// A count or a length that a `u32` does not hold.
    #[error("{what} is {count}, more than the editor's binary form holds (4 294 967 295)")]
    TooLarge {
        /// What was counted: "object 2's vertex count", "the suggestion's head in bytes".
        what: String,
        /// Its value.
        count: usize,
    },
}

/// `x` as the `u32` the forms write, or the error that names it as `what`.
pub(crate) fn word(x: usize, what: impl FnOnce() -> String) -> Result<[u8; 4], WireError> {
    match u32::try_from(x) {
        Ok(x) => Ok(x.to_le_bytes()),
        Err(_) => Err(WireError::TooLarge {
            what: what(),
            count: x,
        }),
    }
}

/// The objects in the binary form above.
///
/// # Errors
/// [`WireError::TooLarge`] for an object of more than `u32::MAX` vertices or triangles, or a
/// label or object count beyond it.
pub fn encode<'a>(objects: impl Iterator<Item = ShownObject<'a>>) -> Result<Vec<u8>, WireError> {
    let objects: Vec<ShownObject> = objects.collect();
    let size: usize = (objects.iter())
        .map(|o| 64 + o.label.len() + 12 * (o.mesh.positions.len() + o.mesh.triangles.len()))
        .sum();
    let mut out = Vec::with_capacity(16 + size);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&word(objects.len(), || "the object count".into())?);
    for (k, o) in objects.iter().enumerate() {
        out.extend_from_slice(&word(o.mesh.positions.len(), || {
            format!("object {k}'s vertex count")
        })?);
        out.extend_from_slice(&word(o.mesh.triangles.len(), || {
            format!("object {k}'s triangle count")
        })?);
        let m = o.placement.matrix3.to_cols_array();
        let t = o.placement.translation.to_array();
        for x in m.iter().chain(&t) {
            out.extend_from_slice(&(*x as f32).to_le_bytes());
        }
        out.extend_from_slice(&word(o.label.len(), || {
            format!("object {k}'s label length in bytes")
        })?);
        out.extend_from_slice(o.label.as_bytes());
        out.resize(out.len().next_multiple_of(4), 0);
        for p in &o.mesh.positions {
            for x in p.to_array() {
                out.extend_from_slice(&(x as f32).to_le_bytes());
            }
        }
        for t in &o.mesh.triangles {
            for i in t {
                out.extend_from_slice(&i.to_le_bytes());
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives::cube;

    #[test]
    fn a_cube_is_written_as_the_table_says() {
        let mesh = cube(2.0);
        let bytes = encode(std::iter::once(ShownObject {
            label: "box",
            mesh: &mesh,
            placement: glam::DAffine3::from_translation(glam::DVec3::new(1.0, 2.0, 3.0)),
        }))
        .unwrap();
        let word = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
        let float = |at: usize| f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
        assert_eq!(&bytes[..8], MAGIC);
        assert_eq!((word(8), word(12)), (1, 1));
        let (v, t) = (word(16) as usize, word(20) as usize);
        assert_eq!((v, t), (mesh.positions.len(), mesh.triangles.len()));
        assert_eq!((float(24), float(40), float(56)), (1.0, 1.0, 1.0));
        assert_eq!((float(60), float(64), float(68)), (1.0, 2.0, 3.0));
        assert_eq!(word(72), 3);
        assert_eq!(&bytes[76..79], b"box");
        let positions = 80;
        assert_eq!(float(positions), mesh.positions[0].x as f32);
        let triangles = positions + 12 * v;
        assert_eq!(word(triangles + 4), mesh.triangles[0][1]);
        assert_eq!(bytes.len(), triangles + 12 * t);
    }

    #[test]
    fn a_count_beyond_a_word_is_an_error_that_names_it() {
        assert_eq!(word(7, || unreachable!()), Ok(7u32.to_le_bytes()));
        let beyond = u32::MAX as usize + 1;
        let e = word(beyond, || "object 3's vertex count".into()).unwrap_err();
        assert_eq!(
            e,
            WireError::TooLarge {
                what: "object 3's vertex count".into(),
                count: beyond
            }
        );
        assert!(
            e.to_string()
                .contains("object 3's vertex count is 4294967296")
        );
    }
}
