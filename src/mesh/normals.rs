//! Angle-weighted vertex normals.
//!
//! Each triangle adds its unit normal, weighted by its interior angle at the corner, to each of
//! its three vertices; the sums are normalized. Unlike area weighting, the result does not
//! change when a face is split into more triangles (Thürmer and Wüthrich 1998).
//!
//! # References
//! G. Thürmer, C. A. Wüthrich, "Computing vertex normals from polygonal facets", Journal of
//! Graphics Tools 3(1), 1998.
//!
//! # Complexity
//! O(n) in the number of triangles.

use super::{Mesh, Vec3};

/// The angle-weighted normal of every vertex; a vertex that no non-degenerate triangle uses
/// gets the zero vector.
pub fn vertex_normals(mesh: &Mesh) -> Vec<Vec3> {
    let mut sum = vec![Vec3::ZERO; mesh.positions.len()];
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let n = mesh.face_cross(t).normalize_or_zero();
        if n == Vec3::ZERO {
            continue;
        }
        let p = mesh.corners(t);
        for k in 0..3 {
            let e1 = p[(k + 1) % 3] - p[k];
            let e2 = p[(k + 2) % 3] - p[k];
            sum[tri[k] as usize] += n * e1.angle_between(e2);
        }
    }
    sum.into_iter().map(Vec3::normalize_or_zero).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives;

    #[test]
    fn cube_corners_point_along_the_diagonal() {
        let cube = primitives::cube(2.0);
        let centre = Vec3::splat(1.0);
        for (p, n) in cube.positions.iter().zip(vertex_normals(&cube)) {
            let expected = (*p - centre).normalize();
            assert!(n.distance(expected) < 1e-12, "{n} vs {expected}");
        }
    }

    #[test]
    fn sphere_normals_are_radial() {
        let s = primitives::uv_sphere(3.0, 16, 32);
        for (p, n) in s.positions.iter().zip(vertex_normals(&s)) {
            assert!(n.dot(p.normalize()) > 0.99);
        }
    }
}
