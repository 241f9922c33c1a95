//! Regions: which faces of a welded mesh a texture covers.
//!
//! The hints format names a region four ways, and each has a selector here:
//! - [`all`]: every face;
//! - [`faces`]: triangles listed by their index in the file (before welding), mapped to the
//!   welded mesh through [`Welded::face_origin`](crate::mesh::weld::Welded::face_origin);
//! - [`within`]: the faces reached from a surface point within a distance measured *along the
//!   surface* (Dijkstra over faces, each entered at the nearest point of its edge), so the far
//!   side of a thin wall is not included;
//! - [`smooth`]: a flood fill from a seed face across edges whose dihedral angle (the angle
//!   between the two faces' normals) stays under a limit;
//! - [`paint::paint`]: brush strokes on the surface, included and excluded, on top of another
//!   method's faces.
//!
//! Every selector returns faces that are edge-connected to the seed (the chart needs one
//! piece), in increasing index order, with a [`RegionReport`] of the method, the face count,
//! the area and the border length.
//!
//! # Preconditions
//!
//! The mesh is welded ([`crate::mesh::weld`]) and `adjacency` was built from it.
//!
//! # Complexity
//!
//! [`all`], [`faces`] and [`smooth`] are linear in the mesh; [`within`] is O(n log n) in the
//! vertices it reaches.
//!
//! # Errors
//!
//! [`RegionError`]: an index out of range, a region with no face left.

pub mod auto;
pub mod curvature;
pub mod distortion;
pub mod features;
pub mod field;
pub mod paint;

use crate::mesh::adjacency::Adjacency;
use crate::mesh::{Mesh, Vec3};
use features::face_distances;
use serde::Serialize;
use std::cmp::Ordering;

/// How a region was found, and how large it is.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RegionReport {
    /// `all`, `faces`, `within` or `smooth`, with what `auto` stood for in parentheses.
    pub method: String,
    /// The number of faces.
    pub faces: usize,
    /// The area, in the model's unit squared.
    pub area: f64,
    /// The total length of the edges with one side in the region.
    pub border_length: f64,
    /// For `auto`: how the region was found.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub auto: Option<auto::AutoReport>,
}

/// Why a region cannot be selected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RegionError {
    /// A listed face index is past the file's last triangle.
    #[error("face {face} (entry {position}) is out of range: the object has {faces} triangles")]
    FaceOutOfRange {
        /// The position in the list.
        position: usize,
        /// The index given.
        face: u32,
        /// The number of triangles in the file.
        faces: usize,
    },
    /// Every listed face was a zero-area sliver that welding removed.
    #[error("every listed face has zero area; none is left to texture")]
    NothingLeft,
    /// A painted region cannot be made.
    #[error(transparent)]
    Paint(#[from] paint::PaintError),
    /// The automatic region's field could not be solved (a degenerate mesh).
    #[error("the automatic region's harmonic field cannot be solved: {reason}")]
    Solver {
        /// The solver's message.
        reason: String,
    },
}

/// Every face.
pub fn all(mesh: &Mesh) -> Vec<u32> {
    (0..mesh.triangles.len() as u32).collect()
}

/// The welded faces that come from the file triangles `listed`. `face_origin[f]` is the file
/// index of welded face `f`, and `file_faces` the file's triangle count. Triangles that welding
/// removed are skipped. The result is not reduced to one connected piece: the user listed it.
///
/// # Errors
/// [`RegionError::FaceOutOfRange`] for an index at or past `file_faces`;
/// [`RegionError::NothingLeft`] when none of the listed triangles survived welding.
pub fn faces(
    listed: &[u32],
    face_origin: &[u32],
    file_faces: usize,
) -> Result<Vec<u32>, RegionError> {
    if let Some((position, &face)) = listed
        .iter()
        .enumerate()
        .find(|(_, f)| **f as usize >= file_faces)
    {
        return Err(RegionError::FaceOutOfRange {
            position,
            face,
            faces: file_faces,
        });
    }
    let mut wanted = vec![false; file_faces];
    for &f in listed {
        wanted[f as usize] = true;
    }
    let out: Vec<u32> = (0..face_origin.len() as u32)
        .filter(|&f| wanted[face_origin[f as usize] as usize])
        .collect();
    if out.is_empty() {
        return Err(RegionError::NothingLeft);
    }
    Ok(out)
}

/// A Dijkstra queue entry, ordered so that the smallest distance pops first.
#[derive(PartialEq)]
struct Entry(f64, u32);

impl Eq for Entry {}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

/// The faces within `radius` along the surface of `point`, which lies on face `seed`.
///
/// A face's distance is that of the path that enters it: from the point where it reached the
/// previous face, straight to the nearest point of the shared edge (a greedy unfolding, which
/// bounds the geodesic distance from above and is exact across flat faces). Large faces count
/// from the edge they are entered by, not their corners, so a coarse plate works as well as a
/// fine sphere; the far side of a thin wall is as far as the way round its rim.
pub fn within(mesh: &Mesh, adjacency: &Adjacency, seed: u32, point: Vec3, radius: f64) -> Vec<u32> {
    let dist = face_distances(mesh, adjacency, seed, point, radius, |_| false).0;
    (0..mesh.triangles.len() as u32)
        .filter(|&f| dist[f as usize] <= radius)
        .collect()
}

/// `faces` with its pinches filled: where the region's faces around a vertex form more than
/// one fan (two pieces touching at a corner, which no chart can flatten), every face around
/// that vertex joins the region. Repeats until no pinch is left; sorted face indices.
pub fn fill_pinches(mesh: &Mesh, adjacency: &Adjacency, faces: &[u32]) -> Vec<u32> {
    let mut member = vec![false; mesh.triangles.len()];
    for &f in faces {
        member[f as usize] = true;
    }
    let mut candidates: Vec<u32> = faces
        .iter()
        .flat_map(|&f| mesh.triangles[f as usize])
        .collect();
    candidates.sort_unstable();
    candidates.dedup();
    while !candidates.is_empty() {
        let mut next = Vec::new();
        for &v in &candidates {
            if fans(mesh, adjacency, v, &member) > 1 {
                for &f in adjacency.vertex_faces(v) {
                    if !member[f as usize] {
                        member[f as usize] = true;
                        next.extend(mesh.triangles[f as usize]);
                    }
                }
            }
        }
        next.sort_unstable();
        next.dedup();
        candidates = next;
    }
    (0..mesh.triangles.len() as u32)
        .filter(|&f| member[f as usize])
        .collect()
}

/// How many fans the member faces around vertex `v` form, joined across their shared edges.
fn fans(mesh: &Mesh, adjacency: &Adjacency, v: u32, member: &[bool]) -> usize {
    let around: Vec<u32> = adjacency
        .vertex_faces(v)
        .iter()
        .copied()
        .filter(|&f| member[f as usize])
        .collect();
    let mut seen = vec![false; around.len()];
    let mut count = 0;
    for start in 0..around.len() {
        if seen[start] {
            continue;
        }
        count += 1;
        seen[start] = true;
        let mut stack = vec![around[start]];
        while let Some(f) = stack.pop() {
            for (k, g) in adjacency.neighbours(f).into_iter().enumerate() {
                let t = mesh.triangles[f as usize];
                // Only across the two sides of f that meet at v.
                if t[k] != v && t[(k + 1) % 3] != v {
                    continue;
                }
                if let Some(i) = around.iter().position(|&h| h == g)
                    && !seen[i]
                {
                    seen[i] = true;
                    stack.push(g);
                }
            }
        }
    }
    count
}

/// The faces reached from `seed` across manifold edges whose dihedral angle is at most
/// `max_angle_degrees`.
pub fn smooth(mesh: &Mesh, adjacency: &Adjacency, seed: u32, max_angle_degrees: f64) -> Vec<u32> {
    let cos_limit = max_angle_degrees.to_radians().cos();
    let normals: Vec<Vec3> = (0..mesh.triangles.len())
        .map(|t| mesh.face_cross(t).normalize_or_zero())
        .collect();
    grow(mesh, adjacency, seed, |f, from| {
        normals[f as usize].dot(normals[from as usize]) >= cos_limit - 1e-12
    })
}

/// A flood fill from `seed` across manifold, consistently wound edges to neighbours `f`
/// (reached from `from`) that `accept(f, from)`; sorted face indices.
fn grow(
    mesh: &Mesh,
    adjacency: &Adjacency,
    seed: u32,
    accept: impl Fn(u32, u32) -> bool,
) -> Vec<u32> {
    let mut taken = vec![false; mesh.triangles.len()];
    taken[seed as usize] = true;
    let mut stack = vec![seed];
    while let Some(f) = stack.pop() {
        for e in adjacency.face_edges(f) {
            if !(adjacency.is_manifold(e) && adjacency.is_consistent(e)) {
                continue;
            }
            for side in adjacency.edge_sides(e) {
                let g = side.face();
                if !taken[g as usize] && accept(g, f) {
                    taken[g as usize] = true;
                    stack.push(g);
                }
            }
        }
    }
    (0..mesh.triangles.len() as u32)
        .filter(|&f| taken[f as usize])
        .collect()
}

/// The report of a region found by `method`.
pub fn report(mesh: &Mesh, adjacency: &Adjacency, region: &[u32], method: String) -> RegionReport {
    let mut member = vec![false; mesh.triangles.len()];
    let mut area = 0.0;
    for &f in region {
        member[f as usize] = true;
        area += mesh.face_cross(f as usize).length() / 2.0;
    }
    let border_length = (0..adjacency.edge_count() as u32)
        .filter(|&e| {
            adjacency
                .edge_sides(e)
                .iter()
                .filter(|s| member[s.face() as usize])
                .count()
                == 1
        })
        .map(|e| {
            let [a, b] = adjacency.edge(e);
            (mesh.positions[a as usize] - mesh.positions[b as usize]).length()
        })
        .sum();
    RegionReport {
        method,
        faces: region.len(),
        area,
        border_length,
        auto: None,
    }
}

/// The faces with `member` reached from `seed` across manifold edges, sorted; the seed alone
/// when it is not a member.
fn connected(adjacency: &Adjacency, seed: u32, member: &[bool]) -> Vec<u32> {
    if !member[seed as usize] {
        return vec![seed];
    }
    let mut taken = vec![false; member.len()];
    taken[seed as usize] = true;
    let mut stack = vec![seed];
    while let Some(f) = stack.pop() {
        for k in 0..3 {
            if let Some(g) = adjacency.neighbour(f, k)
                && member[g as usize]
                && !taken[g as usize]
            {
                taken[g as usize] = true;
                stack.push(g);
            }
        }
    }
    (0..member.len() as u32)
        .filter(|&f| taken[f as usize])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives::{cube, cylinder};
    use crate::mesh::weld::{WeldOptions, weld};

    /// A mesh welded, with its adjacency (for the region modules' tests).
    pub(super) fn welded(mesh: &Mesh) -> (Mesh, Adjacency) {
        let m = weld(mesh, &WeldOptions::DEFAULT).mesh;
        let a = Adjacency::new(&m);
        (m, a)
    }

    /// The centroid of face `f`.
    pub(super) fn centre(m: &Mesh, f: u32) -> Vec3 {
        m.corners(f as usize).iter().sum::<Vec3>() / 3.0
    }

    #[test]
    fn smooth_stops_at_cube_edges() {
        let (m, a) = welded(&cube(10.0));
        let side = smooth(&m, &a, 0, 30.0);
        assert_eq!(side.len(), 2, "one square side of two triangles");
        assert_eq!(smooth(&m, &a, 0, 90.0).len(), 12);
    }

    #[test]
    fn smooth_takes_a_cylinder_side_without_caps() {
        let (m, a) = welded(&cylinder(10.0, 20.0, 48, 4));
        let seed = (0..m.triangles.len() as u32)
            .find(|&f| m.face_cross(f as usize).normalize().z.abs() < 1e-9)
            .unwrap();
        let side = smooth(&m, &a, seed, 30.0);
        assert!(
            side.iter()
                .all(|&f| m.face_cross(f as usize).normalize().z.abs() < 1e-9)
        );
        assert_eq!(side.len(), 48 * 4 * 2);
    }

    #[test]
    fn within_measures_along_the_surface() {
        let (m, a) = welded(&cylinder(10.0, 40.0, 64, 40));
        // A point on the side at mid height; its far side is 20 mm away in space but ~31 mm
        // along the surface.
        let p = Vec3::new(10.0, 0.0, 20.0);
        let seed = (0..m.triangles.len() as u32)
            .min_by(|&f, &g| {
                (centre(&m, f) - p)
                    .length()
                    .total_cmp(&(centre(&m, g) - p).length())
            })
            .unwrap();
        let region = within(&m, &a, seed, p, 25.0);
        assert!(!region.is_empty());
        for &f in &region {
            let c = centre(&m, f);
            assert!(c.x > -9.0, "face {f} at {c} is on the far side");
        }
        let report = report(&m, &a, &region, "within".into());
        assert_eq!(report.faces, region.len());
        assert!(report.border_length > 0.0 && report.area > 0.0);
    }

    #[test]
    fn pinched_regions_are_filled_at_the_pinch() {
        // Two opposite triangles of a fan around the centre of a subdivided square touch only
        // at the centre.
        let mesh = Mesh::new(
            vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
                Vec3::new(-1.0, 0.0, 0.0),
                Vec3::new(0.0, -1.0, 0.0),
            ],
            vec![[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]],
        );
        let a = Adjacency::new(&mesh);
        assert_eq!(fill_pinches(&mesh, &a, &[0, 2]), vec![0, 1, 2, 3]);
        assert_eq!(fill_pinches(&mesh, &a, &[0, 1]), vec![0, 1]);
    }

    #[test]
    fn listed_faces_map_through_welding_and_refuse_bad_indices() {
        let origin = [0, 1, 3];
        assert_eq!(faces(&[1, 3], &origin, 4).unwrap(), vec![1, 2]);
        assert_eq!(faces(&[2], &origin, 4), Err(RegionError::NothingLeft));
        assert!(matches!(
            faces(&[0, 9], &origin, 4),
            Err(RegionError::FaceOutOfRange {
                position: 1,
                face: 9,
                ..
            })
        ));
    }
}
