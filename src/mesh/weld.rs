//! Welding: merging vertices that lie at the same position, so that adjacency exists.
//!
//! STL stores every triangle with its own three corners, and many OBJ exporters repeat a
//! position for each texture coordinate or normal it carries. Welding maps every vertex to the
//! first earlier vertex within a tolerance of it (relative to the model's size), then drops the
//! triangles that lose their area by it: a triangle two of whose corners became one vertex.
//!
//! # Algorithm
//! Exact copies are merged first by hashing their bits. The distinct positions are then
//! visited in input order and hashed into a grid whose cells are 64 tolerances wide. A vertex looks for a representative within the tolerance among the cells its
//! tolerance box touches (nearly always one), and otherwise becomes one. The result does not
//! depend on anything but the input order, so it is deterministic.
//!
//! # Complexity
//! O(n) expected time and memory in the number of vertices.
//!
//! # Preconditions
//! Positions are finite (readers reject anything else). Triangles may index any vertex.

use super::{Mesh, Vec3};
use crate::index::OptIndex;
use rayon::prelude::*;
use rustc_hash::FxHashMap;

/// How [`weld`] decides that two vertices are one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WeldOptions {
    /// Vertices closer than this fraction of the bounding box's diagonal merge.
    /// Default: 1e-7 (0.02 µm on a 200 mm part: far below any printer, far above the rounding
    /// of a float32 STL near its origin).
    pub relative_tolerance: f64,
}

impl WeldOptions {
    /// The documented defaults.
    pub const DEFAULT: WeldOptions = WeldOptions {
        relative_tolerance: 1e-7,
    };
}

impl Default for WeldOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A welded mesh and what welding did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Welded {
    /// The welded mesh: no two vertices within the tolerance, no unreferenced vertex, and no
    /// triangle that uses one vertex twice. Vertices keep the order of their first use.
    pub mesh: Mesh,
    /// For each triangle of `mesh`, the index of the input triangle it came from.
    pub face_origin: Vec<u32>,
    /// How many input vertices merged into others.
    pub merged_vertices: usize,
    /// Input triangles removed because two of their corners welded into one (zero-area
    /// slivers), in input order.
    pub removed_slivers: Vec<u32>,
}

/// Grid cells are this many tolerances wide, so that a vertex's tolerance box nearly always
/// lies in one cell.
const CELL_IN_TOLERANCES: f64 = 64.0;

/// Merges vertices of `mesh` that lie within the tolerance of each other and removes the
/// triangles that collapse.
pub fn weld(mesh: &Mesh, options: &WeldOptions) -> Welded {
    let tolerance = options.relative_tolerance * mesh.bounds().diagonal();
    // Exact copies are the common case (every STL corner appears about six times), and a hash
    // of the bits finds them cheaply; only the distinct positions go through the grid.
    let mut representative = cluster_exact(&mesh.positions);
    if tolerance > 0.0 {
        let distinct: Vec<u32> = (0..representative.len() as u32)
            .filter(|&i| representative[i as usize] == i)
            .collect();
        let points: Vec<Vec3> = distinct
            .iter()
            .map(|&i| mesh.positions[i as usize])
            .collect();
        let near = cluster(&points, tolerance);
        let mut slot = vec![0u32; mesh.positions.len()];
        for (k, &i) in distinct.iter().enumerate() {
            slot[i as usize] = k as u32;
        }
        for r in representative.iter_mut() {
            *r = distinct[near[slot[*r as usize] as usize] as usize];
        }
    }

    // Keep the triangles that still have three distinct corners, and number the vertices they
    // use in order of first use.
    let mut new_index = vec![OptIndex::NONE; mesh.positions.len()];
    let mut positions = Vec::new();
    let mut triangles = Vec::with_capacity(mesh.triangles.len());
    let mut face_origin = Vec::with_capacity(mesh.triangles.len());
    let mut removed_slivers = Vec::new();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let [a, b, c] = tri.map(|v| representative[v as usize]);
        if a == b || b == c || c == a {
            removed_slivers.push(t as u32);
            continue;
        }
        let out = [a, b, c].map(|v| {
            let slot = &mut new_index[v as usize];
            slot.get().unwrap_or_else(|| {
                let k = positions.len() as u32;
                *slot = OptIndex::some(k);
                positions.push(mesh.positions[v as usize]);
                k
            })
        });
        triangles.push(out);
        face_origin.push(t as u32);
    }
    let representatives = representative
        .iter()
        .enumerate()
        .filter(|&(i, &r)| i as u32 == r)
        .count();
    Welded {
        mesh: Mesh::new(positions, triangles),
        face_origin,
        merged_vertices: mesh.positions.len() - representatives,
        removed_slivers,
    }
}

/// The pairs of distinct vertices of `mesh` that its triangles use and that lie within
/// `tolerance` of each other (exact copies included), each `[lo, hi]`, ascending: what
/// [`weld`] with that tolerance would merge. The used vertices are sorted by cells
/// `CELL_IN_TOLERANCES` tolerances wide and each looks in the cells its tolerance box
/// touches (nearly always its own), in parallel: O(n log n).
pub fn near_pairs(mesh: &Mesh, tolerance: f64) -> Vec<[u32; 2]> {
    let mut used = vec![false; mesh.positions.len()];
    for t in &mesh.triangles {
        t.iter().for_each(|&v| used[v as usize] = true);
    }
    let cell_size = (tolerance * CELL_IN_TOLERANCES).max(f64::MIN_POSITIVE);
    let cell_of = |p: Vec3| p.to_array().map(|x| (x / cell_size).floor() as i64);
    let mut sorted: Vec<([i64; 3], u32)> = (0..mesh.positions.len() as u32)
        .filter(|&v| used[v as usize])
        .map(|v| (cell_of(mesh.positions[v as usize]), v))
        .collect();
    sorted.par_sort_unstable();
    let tolerance2 = tolerance * tolerance;
    let mut pairs: Vec<[u32; 2]> = sorted
        .par_iter()
        .flat_map_iter(|&(_, v)| {
            let p = mesh.positions[v as usize];
            let (lo, hi) = (
                cell_of(p - Vec3::splat(tolerance)),
                cell_of(p + Vec3::splat(tolerance)),
            );
            let mut found = Vec::new();
            for x in lo[0]..=hi[0] {
                for y in lo[1]..=hi[1] {
                    for z in lo[2]..=hi[2] {
                        let key = [x, y, z];
                        let start = sorted.partition_point(|e| e.0 < key);
                        found.extend(
                            sorted[start..]
                                .iter()
                                .take_while(|e| e.0 == key)
                                .filter(|&&(_, w)| {
                                    w > v
                                        && mesh.positions[w as usize].distance_squared(p)
                                            <= tolerance2
                                })
                                .map(|&(_, w)| [v, w]),
                        );
                    }
                }
            }
            found
        })
        .collect();
    pairs.sort_unstable();
    pairs
}

/// For each vertex, the index of the first vertex at exactly the same position.
fn cluster_exact(positions: &[Vec3]) -> Vec<u32> {
    let mut first: FxHashMap<[u64; 3], u32> = FxHashMap::default();
    positions
        .iter()
        .enumerate()
        .map(|(i, p)| {
            // Adding 0.0 turns -0.0 into +0.0, so that both have one key.
            let key = [p.x + 0.0, p.y + 0.0, p.z + 0.0].map(f64::to_bits);
            *first.entry(key).or_insert(i as u32)
        })
        .collect()
}

/// For each vertex, the index of the first earlier representative within `tolerance` of it
/// (itself if there is none).
fn cluster(positions: &[Vec3], tolerance: f64) -> Vec<u32> {
    let cell_size = tolerance * CELL_IN_TOLERANCES;
    let cell_of = |x: f64| (x / cell_size).floor() as i64;
    // Each cell holds a linked list of its representatives: `head[cell]`, then `next[rep]`.
    let mut head: FxHashMap<[i64; 3], u32> = FxHashMap::default();
    let mut next = vec![OptIndex::NONE; positions.len()];
    let mut representative = Vec::with_capacity(positions.len());
    let tolerance2 = tolerance * tolerance;
    for (i, &p) in positions.iter().enumerate() {
        let lo = (p - Vec3::splat(tolerance)).to_array().map(cell_of);
        let hi = (p + Vec3::splat(tolerance)).to_array().map(cell_of);
        let mut found = None;
        'search: for x in lo[0]..=hi[0] {
            for y in lo[1]..=hi[1] {
                for z in lo[2]..=hi[2] {
                    let mut r = head.get(&[x, y, z]).copied();
                    while let Some(rep) = r {
                        if positions[rep as usize].distance_squared(p) <= tolerance2 {
                            found = Some(rep);
                            break 'search;
                        }
                        r = next[rep as usize].get();
                    }
                }
            }
        }
        let found = found.unwrap_or_else(|| {
            let cell = [cell_of(p.x), cell_of(p.y), cell_of(p.z)];
            let before = head.insert(cell, i as u32);
            next[i] = before.into();
            i as u32
        });
        representative.push(found);
    }
    representative
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives;

    /// The mesh with every triangle given its own three vertices, as an STL stores it.
    fn soup(mesh: &Mesh) -> Mesh {
        let mut out = Mesh::default();
        for t in 0..mesh.triangles.len() {
            let base = out.positions.len() as u32;
            out.positions.extend(mesh.corners(t));
            out.triangles.push([base, base + 1, base + 2]);
        }
        out
    }

    #[test]
    fn a_soup_welds_back_to_the_indexed_mesh() {
        let cube = primitives::cube(10.0);
        let w = weld(&soup(&cube), &WeldOptions::DEFAULT);
        w.mesh.sanity_check();
        assert_eq!(w.mesh.positions.len(), 8);
        assert_eq!(w.mesh.triangles.len(), 12);
        assert_eq!(w.merged_vertices, 36 - 8);
        assert!(w.removed_slivers.is_empty());
        assert_eq!(w.face_origin, (0..12).collect::<Vec<_>>());
        // Same triangles, same corners.
        for t in 0..12 {
            assert_eq!(w.mesh.corners(t), cube.corners(t));
        }
    }

    #[test]
    fn near_positions_merge_and_far_ones_do_not() {
        let cube = primitives::cube(10.0);
        let mut s = soup(&cube);
        // The diagonal is about 17.3, so the tolerance is about 1.7e-6.
        s.positions[1] += Vec3::new(1e-7, -1e-7, 0.0);
        s.positions[4] += Vec3::new(1e-4, 0.0, 0.0);
        let w = weld(&s, &WeldOptions::DEFAULT);
        assert_eq!(w.mesh.positions.len(), 9);
    }

    #[test]
    fn positions_near_a_cell_boundary_still_merge() {
        let tolerance = 1e-6;
        let cell = tolerance * CELL_IN_TOLERANCES;
        let a = Vec3::new(cell - 1e-7, 0.5, 0.5);
        let b = Vec3::new(cell + 1e-7, 0.5, 0.5);
        assert_eq!(cluster(&[a, b], tolerance), vec![0, 0]);
    }

    #[test]
    fn collapsed_triangles_are_removed_and_counted() {
        let cube = primitives::cube(1.0);
        let mut m = cube.clone();
        // A sliver between vertices 0 and a copy of 0.
        m.positions.push(m.positions[0]);
        m.triangles.push([0, 8, 1]);
        let w = weld(&m, &WeldOptions::DEFAULT);
        assert_eq!(w.removed_slivers, vec![12]);
        assert_eq!(w.mesh.triangles.len(), 12);
        assert_eq!(w.mesh.positions.len(), 8);
    }

    #[test]
    fn exact_mode_merges_signed_zeros() {
        let r = cluster_exact(&[Vec3::new(0.0, 1.0, 2.0), Vec3::new(-0.0, 1.0, 2.0)]);
        assert_eq!(r, vec![0, 0]);
    }

    #[test]
    fn near_pairs_are_what_a_weld_would_merge() {
        let cube = primitives::cube(10.0);
        let mut m = cube.clone();
        // A copy of corner 0 moved by half the tolerance, one of corner 1 by twice it, and an
        // exact copy of corner 2; an unused vertex beside corner 3 is not a pair.
        let tolerance = 1e-6;
        let (a, b, c) = (m.positions[0], m.positions[1], m.positions[2]);
        m.positions.push(a + Vec3::new(0.5 * tolerance, 0.0, 0.0));
        m.positions.push(b + Vec3::new(0.0, 2.0 * tolerance, 0.0));
        m.positions.push(c);
        m.positions.push(m.positions[3]);
        m.triangles.push([8, 9, 10]);
        assert_eq!(near_pairs(&m, tolerance), vec![[0, 8], [2, 10]]);
        assert!(near_pairs(&cube, tolerance).is_empty());
    }
}
