//! Edge and vertex adjacency of a triangle mesh, built by sorting rather than hashing.
//!
//! [`Adjacency::new`] finds every undirected edge of a [`Mesh`], the faces on each edge and the
//! direction each traverses it, the neighbour of every face across each of its sides where the
//! edge is manifold, and the faces around every vertex. The mesh may be anything the welder
//! produces: open, non-manifold, inconsistently oriented or with duplicate triangles.
//!
//! # Notation
//!
//! Side `k` of face `f` (for `k` in `0..3`) is the directed segment from corner `k` to corner
//! `(k + 1) % 3` of `mesh.triangles[f]`. An *edge* is an unordered pair of vertices `[lo, hi]`
//! with `lo < hi` that at least one side runs along; a side is *forward* when it runs from `lo`
//! to `hi`. An edge is a *boundary* edge with one side on it, *manifold* with two and
//! *non-manifold* with more.
//!
//! # Representation
//!
//! Everything is flat `u32` arrays in compressed-row form, with no per-element allocation:
//!
//! - `edges[e]` is the vertex pair of edge `e`; edges are sorted by `(lo, hi)`, so the edge
//!   between two vertices is found by binary search ([`Adjacency::find_edge`]).
//! - `edge_sides[edge_start[e]..edge_start[e + 1]]` are the sides on edge `e` as [`FaceSide`]s
//!   (face, side index and direction packed in one `u32`), in increasing face order.
//! - `face_edges[f][k]` is the edge under side `k` of face `f`.
//! - `neighbours[f][k]` is the face across side `k` when that edge is manifold, else
//!   [`NO_FACE`]. The two faces of a manifold edge are neighbours whether or not they traverse
//!   it in opposite directions (see [`Adjacency::is_consistent`]).
//! - `vertex_faces[vertex_start[v]..vertex_start[v + 1]]` are the faces using vertex `v`, in
//!   increasing order.
//!
//! # Complexity
//!
//! Linear in the size of the mesh: sides are bucketed by their lower vertex with a counting
//! sort, and only each vertex's few sides are sorted by the upper vertex. For `F` triangles the
//! arrays take about `64 F` bytes, plus `24 F` bytes of scratch during construction.
//!
//! # Preconditions
//!
//! Every index is below `mesh.positions.len()` ([`Mesh::sanity_check`]) and the mesh has fewer
//! than [`MAX_TRIANGLES`] triangles. A triangle that uses one vertex twice (which the welder
//! removes) gives an edge whose two vertices are equal; nothing else breaks.

use super::Mesh;

/// The value of [`Adjacency::neighbour`]'s slots that hold no face.
pub const NO_FACE: u32 = crate::index::NONE_RAW;

/// The largest number of triangles an [`Adjacency`] can index: 2²⁹, about 537 million, which
/// would be more than 6 GB of triangle indices alone.
pub const MAX_TRIANGLES: usize = 1 << 29;

/// One side of one face, packed in a `u32`: the face, the side index `k` (the side runs from
/// corner `k` to corner `(k + 1) % 3`) and whether it runs from the edge's lower vertex to its
/// higher one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FaceSide(u32);

impl FaceSide {
    /// Packs a side.
    pub fn new(face: u32, side: u8, forward: bool) -> FaceSide {
        debug_assert!((face as usize) < MAX_TRIANGLES && side < 3);
        FaceSide(face << 3 | (side as u32) << 1 | forward as u32)
    }

    /// The face.
    pub fn face(self) -> u32 {
        self.0 >> 3
    }

    /// Which side of the face: it runs from corner `side()` to corner `(side() + 1) % 3`.
    pub fn side(self) -> usize {
        (self.0 >> 1 & 3) as usize
    }

    /// Whether the side runs from the edge's lower vertex to its higher one.
    pub fn is_forward(self) -> bool {
        self.0 & 1 == 1
    }
}

/// The adjacency of a mesh; see the [module documentation](self) for the representation.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Adjacency {
    edges: Vec<[u32; 2]>,
    edge_start: Vec<u32>,
    edge_sides: Vec<FaceSide>,
    face_edges: Vec<[u32; 3]>,
    neighbours: Vec<[u32; 3]>,
    vertex_start: Vec<u32>,
    vertex_faces: Vec<u32>,
}

/// A prefix sum over bucket counts stored at `start[b + 1]`, in place.
fn prefix_sum(start: &mut [u32]) {
    let mut total = 0u32;
    for s in start.iter_mut() {
        total += *s;
        *s = total;
    }
}

/// The edges of `mesh` (lower vertex first, sorted) with the start of each edge's sides in the
/// third vector, grouped by edge: the sides are bucketed by their lower vertex (a counting
/// sort), keyed by the higher one, and each bucket sorted and cut into edges.
fn edges_of(mesh: &Mesh) -> (Vec<[u32; 2]>, Vec<u32>, Vec<FaceSide>) {
    let faces = mesh.triangles.len();
    let vertices = mesh.positions.len();
    let mut start = vec![0u32; vertices + 1];
    for tri in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            start[a.min(b) as usize + 1] += 1;
        }
    }
    prefix_sum(&mut start);
    let mut fill = start.clone();
    let mut keyed = vec![0u64; 3 * faces];
    for (f, tri) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            let (lo, hi) = (a.min(b), a.max(b));
            let side = FaceSide::new(f as u32, k as u8, a <= b);
            let slot = &mut fill[lo as usize];
            keyed[*slot as usize] = (hi as u64) << 32 | side.0 as u64;
            *slot += 1;
        }
    }
    drop(fill);
    let mut edges = Vec::with_capacity(3 * faces / 2 + 1);
    let mut edge_start = Vec::with_capacity(3 * faces / 2 + 2);
    for lo in 0..vertices {
        let bucket = &mut keyed[start[lo] as usize..start[lo + 1] as usize];
        bucket.sort_unstable();
        let mut previous = None;
        for (i, &key) in bucket.iter().enumerate() {
            let hi = (key >> 32) as u32;
            if previous != Some(hi) {
                previous = Some(hi);
                edges.push([lo as u32, hi]);
                edge_start.push(start[lo] + i as u32);
            }
        }
    }
    edge_start.push(3 * faces as u32);
    let edge_sides = keyed.iter().map(|&k| FaceSide(k as u32)).collect();
    (edges, edge_start, edge_sides)
}

/// The faces around each vertex (CSR: the first vector starts each vertex's run in the second).
fn faces_by_vertex(mesh: &Mesh) -> (Vec<u32>, Vec<u32>) {
    let mut vertex_start = vec![0u32; mesh.positions.len() + 1];
    for tri in &mesh.triangles {
        for &v in tri {
            vertex_start[v as usize + 1] += 1;
        }
    }
    prefix_sum(&mut vertex_start);
    let mut fill = vertex_start.clone();
    let mut vertex_faces = vec![0u32; 3 * mesh.triangles.len()];
    for (f, tri) in mesh.triangles.iter().enumerate() {
        for &v in tri {
            let slot = &mut fill[v as usize];
            vertex_faces[*slot as usize] = f as u32;
            *slot += 1;
        }
    }
    (vertex_start, vertex_faces)
}

impl Adjacency {
    /// Builds the adjacency of `mesh`.
    ///
    /// # Panics
    ///
    /// If the mesh has [`MAX_TRIANGLES`] triangles or more, or an index out of range: both are
    /// broken invariants of [`Mesh`], which the readers reject first.
    pub fn new(mesh: &Mesh) -> Adjacency {
        let faces = mesh.triangles.len();
        assert!(
            faces < MAX_TRIANGLES,
            "{faces} triangles is more than an adjacency holds"
        );
        let (edges, edge_start, edge_sides) = edges_of(mesh);
        let mut face_edges = vec![[0u32; 3]; faces];
        let mut neighbours = vec![[NO_FACE; 3]; faces];
        for e in 0..edges.len() {
            let sides = &edge_sides[edge_start[e] as usize..edge_start[e + 1] as usize];
            for s in sides {
                face_edges[s.face() as usize][s.side()] = e as u32;
            }
            if let [s, t] = *sides {
                neighbours[s.face() as usize][s.side()] = t.face();
                neighbours[t.face() as usize][t.side()] = s.face();
            }
        }
        let (vertex_start, vertex_faces) = faces_by_vertex(mesh);

        Adjacency {
            edges,
            edge_start,
            edge_sides,
            face_edges,
            neighbours,
            vertex_start,
            vertex_faces,
        }
    }

    /// The number of faces.
    pub fn face_count(&self) -> usize {
        self.face_edges.len()
    }

    /// The number of vertices (used or not).
    pub fn vertex_count(&self) -> usize {
        self.vertex_start.len().saturating_sub(1)
    }

    /// The number of undirected edges.
    pub fn edge_count(&self) -> usize {
        self.edges.len()
    }

    /// All edges as `[lo, hi]` vertex pairs, sorted; an edge's index is its place here.
    pub fn edges(&self) -> &[[u32; 2]] {
        &self.edges
    }

    /// The vertices of edge `e`, lower first.
    pub fn edge(&self, e: u32) -> [u32; 2] {
        self.edges[e as usize]
    }

    /// The edge between vertices `a` and `b`, if any side runs along it.
    pub fn find_edge(&self, a: u32, b: u32) -> Option<u32> {
        let key = [a.min(b), a.max(b)];
        self.edges.binary_search(&key).ok().map(|e| e as u32)
    }

    /// The sides on edge `e`, in increasing face order.
    pub fn edge_sides(&self, e: u32) -> &[FaceSide] {
        let e = e as usize;
        &self.edge_sides[self.edge_start[e] as usize..self.edge_start[e + 1] as usize]
    }

    /// How many sides lie on edge `e` (1: boundary, 2: manifold, more: non-manifold).
    pub fn edge_valence(&self, e: u32) -> usize {
        let e = e as usize;
        (self.edge_start[e + 1] - self.edge_start[e]) as usize
    }

    /// Whether edge `e` has exactly one face.
    pub fn is_boundary(&self, e: u32) -> bool {
        self.edge_valence(e) == 1
    }

    /// Whether edge `e` has exactly two faces.
    pub fn is_manifold(&self, e: u32) -> bool {
        self.edge_valence(e) == 2
    }

    /// Whether edge `e` is manifold and its two faces traverse it in opposite directions.
    pub fn is_consistent(&self, e: u32) -> bool {
        matches!(self.edge_sides(e), [s, t] if s.is_forward() != t.is_forward())
    }

    /// The edges under the sides of face `f`: entry `k` is under side `k`.
    pub fn face_edges(&self, f: u32) -> [u32; 3] {
        self.face_edges[f as usize]
    }

    /// The faces across the sides of face `f` where the edge is manifold, else [`NO_FACE`].
    pub fn neighbours(&self, f: u32) -> [u32; 3] {
        self.neighbours[f as usize]
    }

    /// The face across side `k` of face `f`, if that edge is manifold.
    pub fn neighbour(&self, f: u32, k: usize) -> Option<u32> {
        let g = self.neighbours[f as usize][k];
        (g != NO_FACE).then_some(g)
    }

    /// The faces that use vertex `v`, in increasing order.
    pub fn vertex_faces(&self, v: u32) -> &[u32] {
        let v = v as usize;
        &self.vertex_faces[self.vertex_start[v] as usize..self.vertex_start[v + 1] as usize]
    }

    /// Panics when the adjacency contradicts `mesh`: for tests.
    pub fn sanity_check(&self, mesh: &Mesh) {
        assert_eq!(self.face_count(), mesh.triangles.len());
        assert_eq!(self.vertex_count(), mesh.positions.len());
        assert!(
            self.edges.windows(2).all(|w| w[0] < w[1]),
            "edges not sorted"
        );
        let mut sides = 0;
        for e in 0..self.edge_count() as u32 {
            let [lo, hi] = self.edge(e);
            assert!(lo <= hi);
            assert!(self.edge_valence(e) >= 1);
            for s in self.edge_sides(e) {
                sides += 1;
                let tri = mesh.triangles[s.face() as usize];
                let (a, b) = (tri[s.side()], tri[(s.side() + 1) % 3]);
                assert_eq!([a.min(b), a.max(b)], [lo, hi], "side {s:?} not on edge {e}");
                assert_eq!(s.is_forward(), a <= b, "side {s:?} has the wrong direction");
                assert_eq!(self.face_edges(s.face())[s.side()], e);
            }
        }
        assert_eq!(sides, 3 * mesh.triangles.len());
        for f in 0..self.face_count() as u32 {
            for k in 0..3 {
                let e = self.face_edges(f)[k];
                match self.neighbour(f, k) {
                    Some(g) => {
                        assert!(self.is_manifold(e));
                        assert!(self.edge_sides(e).iter().any(|s| s.face() == g));
                    }
                    None => assert!(!self.is_manifold(e)),
                }
            }
        }
        for v in 0..self.vertex_count() as u32 {
            let faces = self.vertex_faces(v);
            assert!(faces.windows(2).all(|w| w[0] <= w[1]));
            for &f in faces {
                assert!(mesh.triangles[f as usize].contains(&v));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{Vec3, primitives};

    fn two_triangles(second: [u32; 3]) -> Mesh {
        Mesh::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::ONE],
            vec![[0, 1, 2], second],
        )
    }

    #[test]
    fn closed_primitives_have_two_consistent_faces_on_every_edge() {
        for mesh in [
            primitives::cube(2.0),
            primitives::uv_sphere(1.0, 12, 20),
            primitives::cylinder(1.0, 3.0, 16, 4),
        ] {
            let adj = Adjacency::new(&mesh);
            adj.sanity_check(&mesh);
            // A closed triangle mesh has 3F/2 edges.
            assert_eq!(2 * adj.edge_count(), 3 * mesh.triangles.len());
            for e in 0..adj.edge_count() as u32 {
                assert!(adj.is_manifold(e));
                assert!(adj.is_consistent(e));
            }
            for f in 0..adj.face_count() as u32 {
                assert!(adj.neighbours(f).iter().all(|&g| g != NO_FACE && g != f));
            }
        }
    }

    #[test]
    fn cube_vertex_stars_and_edge_lookup() {
        let mesh = primitives::cube(1.0);
        let adj = Adjacency::new(&mesh);
        let star: usize = (0..8).map(|v| adj.vertex_faces(v).len()).sum();
        assert_eq!(star, 36);
        // Vertex 0 is in faces 0, 4 and 8 only.
        assert_eq!(adj.vertex_faces(0), &[0, 4, 8]);
        let e = adj
            .find_edge(2, 1)
            .expect("the diagonal of the bottom face");
        assert_eq!(adj.edge(e), [1, 2]);
        let faces: Vec<u32> = adj.edge_sides(e).iter().map(|s| s.face()).collect();
        assert_eq!(faces, [0, 1]);
        assert_eq!(adj.find_edge(0, 7), None);
    }

    #[test]
    fn open_mesh_has_boundary_edges_without_neighbours() {
        let mut mesh = primitives::cube(1.0);
        mesh.triangles.remove(3);
        let adj = Adjacency::new(&mesh);
        adj.sanity_check(&mesh);
        let boundary: Vec<u32> = (0..adj.edge_count() as u32)
            .filter(|&e| adj.is_boundary(e))
            .collect();
        assert_eq!(boundary.len(), 3);
        let open: usize = (0..adj.face_count() as u32)
            .map(|f| adj.neighbours(f).iter().filter(|&&g| g == NO_FACE).count())
            .sum();
        assert_eq!(open, 3);
    }

    #[test]
    fn same_direction_on_a_shared_edge_is_inconsistent() {
        // [0, 1, 2] and [1, 2, 3] both run from 1 to 2.
        let mesh = two_triangles([1, 2, 3]);
        let adj = Adjacency::new(&mesh);
        adj.sanity_check(&mesh);
        let e = adj.find_edge(1, 2).expect("shared edge");
        assert!(adj.is_manifold(e) && !adj.is_consistent(e));
        assert_eq!(adj.neighbour(0, 1), Some(1));
        let flipped = two_triangles([2, 1, 3]);
        let adj = Adjacency::new(&flipped);
        let e = adj.find_edge(1, 2).expect("shared edge");
        assert!(adj.is_consistent(e));
    }

    #[test]
    fn three_faces_on_an_edge_are_non_manifold_and_not_neighbours() {
        let mesh = Mesh::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z, -Vec3::Y],
            vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]],
        );
        let adj = Adjacency::new(&mesh);
        adj.sanity_check(&mesh);
        let e = adj.find_edge(0, 1).expect("the fin edge");
        assert_eq!(adj.edge_valence(e), 3);
        assert!(!adj.is_manifold(e) && !adj.is_consistent(e));
        for f in 0..3 {
            assert_eq!(adj.neighbour(f, 0), None);
        }
    }

    #[test]
    fn duplicate_triangles_share_all_three_edges() {
        let mesh = two_triangles([0, 1, 2]);
        let adj = Adjacency::new(&mesh);
        adj.sanity_check(&mesh);
        assert_eq!(adj.edge_count(), 3);
        for e in 0..3 {
            assert!(adj.is_manifold(e) && !adj.is_consistent(e));
        }
    }

    #[test]
    fn repeated_vertex_and_unused_vertex_do_not_break_it() {
        let mesh = Mesh::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z],
            vec![[0, 0, 1], [0, 1, 2]],
        );
        let adj = Adjacency::new(&mesh);
        adj.sanity_check(&mesh);
        assert!(adj.find_edge(0, 0).is_some());
        assert!(adj.vertex_faces(3).is_empty());
        let empty = Adjacency::new(&Mesh::default());
        assert_eq!(
            (empty.edge_count(), empty.face_count(), empty.vertex_count()),
            (0, 0, 0)
        );
    }
}
