//! Which faces of a mesh are not faces of another: what an edit changed.
//!
//! An edit that keeps most of a mesh (texturing a patch of it) leaves the untouched faces with
//! byte-identical corner positions. [`changed_faces`] finds them by those positions alone, so
//! the caller need not track the faces through the edit, and the result can be handed to
//! [`super::validate_changed`] so that only the changed faces are searched for new
//! intersections.
//!
//! # Method
//!
//! A face is keyed by the bits of its nine coordinates, its corners rotated to start at the
//! least (so a face read from another starting corner is the same face; a reversed face is a
//! different one). The input's keys are hashed, and sorted with their faces; an output face is
//! unchanged when an input face has its hash *and* the same nine coordinates, compared
//! exactly. A hash collision can only make a face count as changed, never the reverse.
//!
//! # Complexity
//!
//! `O(F log F)` for the sort of the input's `F` hashes, in parallel, and a binary search per
//! output face. Memory: 12 bytes per input face.

use crate::mesh::{Mesh, Vec3};
use rayon::prelude::*;
use std::hash::Hasher;

/// A face's corners as coordinate bits, rotated to start at the least corner.
fn key(corners: [Vec3; 3]) -> [[u64; 3]; 3] {
    let bits = corners.map(|p| p.to_array().map(f64::to_bits));
    let first = (0..3).min_by_key(|&i| bits[i]).unwrap_or(0);
    [0, 1, 2].map(|k| bits[(first + k) % 3])
}

fn hash(key: &[[u64; 3]; 3]) -> u64 {
    let mut h = rustc_hash::FxHasher::default();
    for w in key.iter().flatten() {
        h.write_u64(*w);
    }
    h.finish()
}

/// Per face of `output`, whether no face of `input` has exactly its corner positions, in the
/// same cyclic order. See the [module documentation](self).
pub fn changed_faces(input: &Mesh, output: &Mesh) -> Vec<bool> {
    let mut known: Vec<(u64, u32)> = (0..input.triangles.len())
        .into_par_iter()
        .map(|f| (hash(&key(input.corners(f))), f as u32))
        .collect();
    known.par_sort_unstable();
    (0..output.triangles.len())
        .into_par_iter()
        .map(|f| {
            let k = key(output.corners(f));
            let h = hash(&k);
            let from = known.partition_point(|&(x, _)| x < h);
            !known[from..]
                .iter()
                .take_while(|&&(x, _)| x == h)
                .any(|&(_, g)| key(input.corners(g as usize)) == k)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives;

    #[test]
    fn moved_reversed_and_new_faces_are_changed_and_rotated_ones_are_not() {
        let input = primitives::cube(1.0);
        let mut output = input.clone();
        // Face 0 read from another corner: the same face.
        let [a, b, c] = output.triangles[0];
        output.triangles[0] = [b, c, a];
        // Face 1 reversed.
        let [a, b, c] = output.triangles[1];
        output.triangles[1] = [a, c, b];
        // Vertex 7 moved by one unit in the last place: its faces change.
        let moved = output.positions[7];
        output.positions[7] = Vec3::new(moved.x.next_up(), moved.y, moved.z);
        let changed = changed_faces(&input, &output);
        for (f, t) in output.triangles.iter().enumerate() {
            let want = f == 1 || t.contains(&7);
            assert_eq!(changed[f], want, "face {f}");
        }
        // A face added on new vertices.
        output.positions.push(Vec3::splat(2.0));
        output.triangles.push([0, 1, 8]);
        assert!(changed_faces(&input, &output)[12]);
    }
}
