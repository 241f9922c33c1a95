//! What region selection measures on the surface: per-edge dihedral angles and curvatures,
//! per-vertex angle deficits, and geodesic distances from the demonstration.
//!
//! The angle deficit `K(v) = 2π − Σ corner angles at v` is the Gaussian curvature concentrated
//! at a vertex (zero on a plane, a cylinder or a fold). The signed dihedral angle of an edge is
//! the angle between its two faces' normals, positive where the surface is convex across it;
//! dividing it by the lesser height of the two faces over the edge estimates the normal curvature
//! across the edge, which tells a fillet from the flat face it rounds off even though both
//! have no Gaussian curvature.
//!
//! # Complexity
//!
//! [`Features::new`] is linear in the mesh; [`face_distances`] is O(n log n).

use super::Entry;
use crate::mesh::adjacency::Adjacency;
use crate::mesh::{Mesh, Vec3};
use std::collections::BinaryHeap;
use std::f64::consts::TAU;

/// Surface measures of a welded mesh.
pub struct Features {
    /// The unit normal of every face (zero for a zero-area face).
    pub normals: Vec<Vec3>,
    /// The centroid of every face.
    pub centroids: Vec<Vec3>,
    /// Per edge: the signed dihedral angle in radians, positive where convex; zero on boundary
    /// and non-manifold edges and next to zero-area faces.
    pub dihedral: Vec<f64>,
    /// Per edge: the lesser height of its two faces over it (zero where the dihedral angle is),
    /// the width the bend can spread over; the dihedral angle over it estimates the curvature
    /// across the edge.
    pub width: Vec<f64>,
    /// Per vertex: the angle deficit; zero on a vertex of a boundary or non-manifold edge.
    pub deficit: Vec<f64>,
    /// Per edge: its length.
    pub length: Vec<f64>,
}

impl Features {
    /// Measures `mesh`, whose adjacency is `adjacency`.
    pub fn new(mesh: &Mesh, adjacency: &Adjacency) -> Features {
        let faces = mesh.triangles.len();
        let normals: Vec<Vec3> = (0..faces)
            .map(|f| mesh.face_cross(f).normalize_or_zero())
            .collect();
        let centroids: Vec<Vec3> = (0..faces)
            .map(|f| mesh.corners(f).iter().sum::<Vec3>() / 3.0)
            .collect();
        let edges = adjacency.edge_count();
        let mut dihedral = vec![0.0; edges];
        let mut width = vec![0.0; edges];
        let mut length = vec![0.0; edges];
        let mut open = vec![false; mesh.positions.len()];
        for e in 0..edges as u32 {
            let [a, b] = adjacency.edge(e);
            length[e as usize] = (mesh.positions[a as usize] - mesh.positions[b as usize]).length();
            let [s, t] = adjacency.edge_sides(e) else {
                open[a as usize] = true;
                open[b as usize] = true;
                continue;
            };
            let (f, g) = (s.face() as usize, t.face() as usize);
            let (nf, ng) = (normals[f], normals[g]);
            if nf == Vec3::ZERO || ng == Vec3::ZERO {
                continue;
            }
            let angle = nf.cross(ng).length().atan2(nf.dot(ng));
            // Convex when g's far corner lies behind f's plane.
            let far = mesh.positions[mesh.triangles[g][(t.side() + 2) % 3] as usize];
            let below = (far - mesh.positions[a as usize]).dot(nf);
            let signed = if below <= 0.0 { angle } else { -angle };
            dihedral[e as usize] = signed;
            let len = length[e as usize];
            if len > 0.0 {
                let height = |t: usize| mesh.face_cross(t).length() / len;
                width[e as usize] = height(f).min(height(g));
            }
        }
        let mut deficit = vec![TAU; mesh.positions.len()];
        for t in 0..faces {
            let p = mesh.corners(t);
            for k in 0..3 {
                let e1 = p[(k + 1) % 3] - p[k];
                let e2 = p[(k + 2) % 3] - p[k];
                deficit[mesh.triangles[t][k] as usize] -= e1.angle_between(e2);
            }
        }
        for (v, d) in deficit.iter_mut().enumerate() {
            if open[v] || adjacency.vertex_faces(v as u32).is_empty() {
                *d = 0.0;
            }
        }
        Features {
            normals,
            centroids,
            dihedral,
            width,
            deficit,
            length,
        }
    }
}

/// The distance along the surface from `point` on face `seed` to every face, each face entered
/// at the nearest point of the edge it is reached by (as [`super::within`] measures), up to
/// `limit` (farther faces get infinity), never crossing the edges that are `blocked`. Also
/// returns each face's entry point.
pub fn face_distances(
    mesh: &Mesh,
    adjacency: &Adjacency,
    seed: u32,
    point: Vec3,
    limit: f64,
    blocked: impl Fn(u32) -> bool,
) -> (Vec<f64>, Vec<Vec3>) {
    let mut dist = vec![f64::INFINITY; mesh.triangles.len()];
    let mut entry = vec![point; mesh.triangles.len()];
    dist[seed as usize] = 0.0;
    let mut heap = BinaryHeap::new();
    heap.push(Entry(0.0, seed));
    while let Some(Entry(d, f)) = heap.pop() {
        if d > dist[f as usize] {
            continue;
        }
        let q = entry[f as usize];
        let t = mesh.triangles[f as usize];
        for k in 0..3 {
            let Some(g) = adjacency.neighbour(f, k) else {
                continue;
            };
            if blocked(adjacency.face_edges(f)[k]) {
                continue;
            }
            let (a, b) = (
                mesh.positions[t[k] as usize],
                mesh.positions[t[(k + 1) % 3] as usize],
            );
            let p = closest_on_segment(q, a, b);
            let nd = d + (p - q).length();
            if nd <= limit && nd < dist[g as usize] {
                dist[g as usize] = nd;
                entry[g as usize] = p;
                heap.push(Entry(nd, g));
            }
        }
    }
    (dist, entry)
}

/// The point of segment `ab` nearest `q`.
pub fn closest_on_segment(q: Vec3, a: Vec3, b: Vec3) -> Vec3 {
    let ab = b - a;
    let len2 = ab.length_squared();
    if len2 == 0.0 {
        return a;
    }
    a + ab * ((q - a).dot(ab) / len2).clamp(0.0, 1.0)
}

/// The distance of every vertex from the seed, from the face distances: the least over the
/// vertex's faces of the face's distance plus the straight way from its entry point.
pub fn vertex_distances(mesh: &Mesh, face_dist: &[f64], entry: &[Vec3]) -> Vec<f64> {
    let mut dist = vec![f64::INFINITY; mesh.positions.len()];
    for (f, t) in mesh.triangles.iter().enumerate() {
        if !face_dist[f].is_finite() {
            continue;
        }
        for &v in t {
            let d = face_dist[f] + (mesh.positions[v as usize] - entry[f]).length();
            if d < dist[v as usize] {
                dist[v as usize] = d;
            }
        }
    }
    dist
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives::{cube, cylinder, uv_sphere};
    use crate::region::tests::{centre, welded};
    use std::f64::consts::{FRAC_PI_2, PI};

    fn measured(mesh: &Mesh) -> (Mesh, Adjacency, Features) {
        let (m, a) = welded(mesh);
        let f = Features::new(&m, &a);
        (m, a, f)
    }

    #[test]
    fn deficits_sum_to_four_pi_on_closed_genus_zero_meshes() {
        for mesh in [cube(3.0), uv_sphere(5.0, 12, 24), cylinder(4.0, 9.0, 32, 3)] {
            let (_, _, f) = measured(&mesh);
            let sum: f64 = f.deficit.iter().sum();
            assert!((sum - 2.0 * TAU).abs() < 1e-9, "Gauss–Bonnet: {sum}");
        }
    }

    #[test]
    fn a_cube_is_convex_at_right_angles_and_flat_across_its_diagonals() {
        let (_, _, f) = measured(&cube(2.0));
        let mut right = 0;
        for &d in &f.dihedral {
            if (d - FRAC_PI_2).abs() < 1e-12 {
                right += 1;
            } else {
                assert!(d.abs() < 1e-12, "{d}");
            }
        }
        assert_eq!(right, 12);
    }

    #[test]
    fn the_inside_of_a_box_is_concave() {
        let mut inside = cube(2.0);
        for t in &mut inside.triangles {
            t.swap(1, 2);
        }
        let (_, _, f) = measured(&inside);
        assert!(f.dihedral.iter().all(|&d| d <= 1e-12));
        assert!(f.dihedral.iter().any(|&d| (d + FRAC_PI_2).abs() < 1e-12));
    }

    #[test]
    fn a_cylinder_side_turns_by_its_facet_angle_across_vertical_edges() {
        let (m, a, f) = measured(&cylinder(10.0, 5.0, 200, 1));
        let mut seen = 0;
        for e in 0..a.edge_count() as u32 {
            let [p, q] = a.edge(e).map(|v| m.positions[v as usize]);
            if (p.z - q.z).abs() > 4.0 && (p.x - q.x).abs() + (p.y - q.y).abs() < 1e-9 {
                seen += 1;
                let d = f.dihedral[e as usize];
                assert!((d - TAU / 200.0).abs() < 1e-9, "{d}");
                assert!(f.width[e as usize] > 0.0);
            }
        }
        assert_eq!(seen, 200);
        assert!(
            f.dihedral
                .iter()
                .all(|&d| (-1e-12..=PI / 2.0 + 1e-9).contains(&d))
        );
    }

    #[test]
    fn distances_grow_along_the_surface() {
        let (m, a) = welded(&cylinder(5.0, 20.0, 48, 20));
        let p = Vec3::new(5.0, 0.0, 10.0);
        let seed = (0..m.triangles.len() as u32)
            .min_by(|&f, &g| {
                (centre(&m, f) - p)
                    .length()
                    .total_cmp(&(centre(&m, g) - p).length())
            })
            .unwrap();
        let (d, entry) = face_distances(&m, &a, seed, p, f64::INFINITY, |_| false);
        let v = vertex_distances(&m, &d, &entry);
        // The vertex at the opposite side of the same height: half the circumference away,
        // within the greedy unfolding's overestimate.
        let opposite = m
            .positions
            .iter()
            .position(|q| (q.x + 5.0).abs() < 1e-9 && (q.z - 10.0).abs() < 1e-9)
            .unwrap();
        assert!((v[opposite] - 5.0 * PI).abs() < 0.5, "{}", v[opposite]);
        let limited = face_distances(&m, &a, seed, p, 3.0, |_| false).0;
        assert!(limited.iter().all(|&x| x.is_infinite() || x <= 3.0));
    }
}
