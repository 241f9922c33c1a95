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

pub mod suggestion;

use crate::pipeline::session::ShownObject;

/// The format's magic.
pub const MAGIC: &[u8; 8] = b"TABBYMSH";
/// The format's version.
pub const VERSION: u32 = 1;

/// The objects in the binary form above.
pub fn encode<'a>(objects: impl Iterator<Item = ShownObject<'a>>) -> Vec<u8> {
    let objects: Vec<ShownObject> = objects.collect();
    let size: usize = (objects.iter())
        .map(|o| 64 + o.label.len() + 12 * (o.mesh.positions.len() + o.mesh.triangles.len()))
        .sum();
    let mut out = Vec::with_capacity(16 + size);
    out.extend_from_slice(MAGIC);
    let u32_le = |out: &mut Vec<u8>, x: usize| {
        out.extend_from_slice(&u32::try_from(x).unwrap_or(u32::MAX).to_le_bytes());
    };
    u32_le(&mut out, VERSION as usize);
    u32_le(&mut out, objects.len());
    for o in &objects {
        u32_le(&mut out, o.mesh.positions.len());
        u32_le(&mut out, o.mesh.triangles.len());
        let m = o.placement.matrix3.to_cols_array();
        let t = o.placement.translation.to_array();
        for x in m.iter().chain(&t) {
            out.extend_from_slice(&(*x as f32).to_le_bytes());
        }
        u32_le(&mut out, o.label.len());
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
    out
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
        }));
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
}
