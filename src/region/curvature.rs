//! Principal curvatures per face, from the normal cycle's curvature measure.
//!
//! A fillet is tangent to the faces it rounds off: no edge turns by much, and it has no
//! Gaussian curvature to tell it from a cylinder's side. What differs is its principal
//! curvatures, the eigenvalues of the surface's shape operator: (1/R, 0) on a cylinder of
//! radius R, (1/r, about 1/R) on a fillet of radius r along its rim, (0, 0) on a plane. This
//! module estimates them on every face.
//!
//! # Method
//!
//! Cohen-Steiner and Morvan's anisotropic curvature measure of the normal cycle, over the
//! face `f` with each edge shared half and half between its two faces:
//!
//! `T(f) = 1/|f| · Σ over the edges e of f of β(e) · |e|/2 · ê êᵀ`,
//!
//! where `β(e)` is the signed dihedral angle (positive where convex) and `ê` the edge's unit
//! direction. Restricted to the face's plane, `T` is a symmetric 2×2 matrix whose eigenvalues
//! are the principal curvatures (the eigenvector of each is the direction of the *other*,
//! which the pair does not need). It is exact on a cylinder's quads and on a sphere's
//! equilateral faces. Edges the caller calls sharp (creases) are left out: a fold is curvature
//! of neither face, so a face on a cylinder's rim keeps the cylinder's curvatures. The area is
//! at least half the longest edge times a given width, so that a sliver's tiny area does not
//! turn a small angle into a sharp bend.
//!
//! # References
//!
//! - D. Cohen-Steiner, J.-M. Morvan, "Restricted Delaunay triangulations and normal cycle",
//!   Symposium on Computational Geometry 2003, §5 (the anisotropic curvature measure).
//!
//! # Complexity
//!
//! Linear in the mesh.
//!
//! # Preconditions
//!
//! A welded mesh, its adjacency and its [`Features`].

use super::features::Features;
use crate::mesh::adjacency::Adjacency;
use crate::mesh::{Mesh, Vec3};

/// Per face, the principal curvatures `[high, low]` (signed, positive where convex; one over
/// a length), leaving out the edges that are `sharp`, with faces at least `min_width` wide
/// (see the module's doc). A zero-area face gets `[0, 0]`.
pub fn face_curvatures(
    mesh: &Mesh,
    adjacency: &Adjacency,
    features: &Features,
    min_width: f64,
    sharp: impl Fn(u32) -> bool,
) -> Vec<[f64; 2]> {
    (0..mesh.triangles.len())
        .map(|f| {
            let n = features.normals[f];
            if n == Vec3::ZERO {
                return [0.0, 0.0];
            }
            let (t1, t2) = n.any_orthonormal_pair();
            // The tensor in the face's plane: [a, b; b, c].
            let (mut a, mut b, mut c) = (0.0, 0.0, 0.0);
            let mut longest = 0.0f64;
            for e in adjacency.face_edges(f as u32) {
                let [p, q] = adjacency.edge(e).map(|v| mesh.positions[v as usize]);
                let d = q - p;
                let len = d.length();
                longest = longest.max(len);
                let beta = features.dihedral[e as usize];
                if beta == 0.0 || len == 0.0 || sharp(e) {
                    continue;
                }
                let (x, y) = (d.dot(t1) / len, d.dot(t2) / len);
                let w = beta * len / 2.0;
                a += w * x * x;
                b += w * x * y;
                c += w * y * y;
            }
            let area = (mesh.face_cross(f).length() / 2.0).max(longest * min_width / 2.0);
            if area <= 0.0 {
                return [0.0, 0.0];
            }
            let (a, b, c) = (a / area, b / area, c / area);
            let mean = (a + c) / 2.0;
            let spread = (((a - c) / 2.0).powi(2) + b * b).sqrt();
            [mean + spread, mean - spread]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives::{cylinder, icosphere};
    use crate::region::tests::welded;

    #[test]
    fn a_cylinder_side_curves_by_one_over_its_radius_across_and_not_along() {
        let (m, a) = welded(&cylinder(10.0, 30.0, 96, 10));
        let f = Features::new(&m, &a);
        let k = face_curvatures(&m, &a, &f, 0.0, |e| f.dihedral[e as usize].abs() > 0.5);
        let mut side = 0;
        for (t, [hi, lo]) in k.iter().enumerate() {
            if f.normals[t].z.abs() < 1e-9 {
                side += 1;
                // The facets turn by 2π/96 over a chord of 2·10·sin(π/96).
                let expected =
                    (std::f64::consts::TAU / 96.0) / (20.0 * (std::f64::consts::PI / 96.0).sin());
                assert!((hi - expected).abs() < 1e-9, "{hi}");
                assert!(lo.abs() < 1e-9, "{lo}");
            }
        }
        assert_eq!(side, 96 * 10 * 2);
    }

    #[test]
    fn a_sphere_curves_alike_in_every_direction() {
        let (m, a) = welded(&icosphere(5.0, 3));
        let f = Features::new(&m, &a);
        let k = face_curvatures(&m, &a, &f, 0.0, |_| false);
        for [hi, lo] in k {
            // Within the spread of the icosphere's face sizes and shapes.
            assert!((hi * 5.0 - 1.0).abs() < 0.15, "{hi}");
            assert!((lo * 5.0 - 1.0).abs() < 0.15, "{lo}");
        }
    }
}
