//! The combinatorial checks: vertex fans, duplicate triangles and connected components with
//! their volume and genus.
//!
//! # Definitions
//!
//! - A vertex's *fans* are the classes of its corners (a face at the vertex) joined across the
//!   manifold edges at the vertex; a vertex with more than one fan is non-manifold. Two solids
//!   touching at a vertex, a cone of faces around a fin (an edge with more than two faces), and
//!   an open surface whose boundary passes the vertex twice all have such vertices.
//! - Two faces are *duplicates* when they use the same three vertices, in either winding.
//! - A *component* is a class of faces joined across edges (of any valence), so two solids that
//!   share only a vertex are two components, and two that share an edge are one.
//! - The genus of a component is `g` in `V − E + F = 2 − 2g`, and is given only for a closed,
//!   manifold, consistently oriented component, where it is well defined.
//!
//! # Complexity
//!
//! Linear: union–find with path halving over faces (components) and over the `3 F` corners
//! (fans), near-constant time per union.

use crate::mesh::Mesh;
use crate::mesh::adjacency::Adjacency;

/// Union–find over `0..n` with path halving, smaller index as the root.
struct DisjointSets {
    parent: Vec<u32>,
}

impl DisjointSets {
    fn new(n: usize) -> DisjointSets {
        DisjointSets {
            parent: (0..n as u32).collect(),
        }
    }

    fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let grand = self.parent[self.parent[x as usize] as usize];
            self.parent[x as usize] = grand;
            x = grand;
        }
        x
    }

    fn union(&mut self, a: u32, b: u32) {
        let (a, b) = (self.find(a), self.find(b));
        if a != b {
            let (lo, hi) = (a.min(b), a.max(b));
            self.parent[hi as usize] = lo;
        }
    }
}

/// The number of fans around every vertex (0 for an unused vertex).
pub fn vertex_fans(mesh: &Mesh, adj: &Adjacency) -> Vec<u32> {
    let mut corners = DisjointSets::new(3 * mesh.triangles.len());
    for e in 0..adj.edge_count() as u32 {
        let &[s, t] = adj.edge_sides(e) else { continue };
        let (f, k) = (s.face(), s.side() as u32);
        let (g, j) = (t.face(), t.side() as u32);
        // The corners of f at the start and end of side k, and the corners of g at the same
        // two vertices: g's side j runs the same way (inconsistent) or the other way.
        let (f_start, f_end) = (3 * f + k, 3 * f + (k + 1) % 3);
        let (g_start, g_end) = (3 * g + j, 3 * g + (j + 1) % 3);
        if s.is_forward() == t.is_forward() {
            corners.union(f_start, g_start);
            corners.union(f_end, g_end);
        } else {
            corners.union(f_start, g_end);
            corners.union(f_end, g_start);
        }
    }
    let mut fans = vec![0u32; mesh.positions.len()];
    for (f, tri) in mesh.triangles.iter().enumerate() {
        for (k, &v) in tri.iter().enumerate() {
            let c = (3 * f + k) as u32;
            if corners.find(c) == c {
                fans[v as usize] += 1;
            }
        }
    }
    fans
}

/// The duplicate triangles: pairs `[first, later]` where `later` uses the same vertices as the
/// lowest-numbered face `first` of its group, sorted by `later`.
pub fn duplicate_triangles(mesh: &Mesh, adj: &Adjacency) -> Vec<[u32; 2]> {
    let mut found = Vec::new();
    let mut opposite: Vec<(u32, u32)> = Vec::new();
    for e in 0..adj.edge_count() as u32 {
        let sides = adj.edge_sides(e);
        if sides.len() < 2 {
            continue;
        }
        // Faces with the same vertex set share all three edges: look at the lowest only.
        opposite.clear();
        for s in sides {
            let f = s.face();
            if adj.face_edges(f).iter().min() == Some(&e) {
                opposite.push((mesh.triangles[f as usize][(s.side() + 2) % 3], f));
            }
        }
        opposite.sort_unstable();
        for run in opposite.chunk_by(|x, y| x.0 == y.0) {
            for &(_, later) in &run[1..] {
                found.push([run[0].1, later]);
            }
        }
    }
    found.sort_unstable_by_key(|p| (p[1], p[0]));
    found
}

/// One connected component of a mesh.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Component {
    /// The lowest face index in the component; components are listed in this order.
    pub first_face: u32,
    /// How many faces.
    pub faces: usize,
    /// How many vertices its faces use.
    pub vertices: usize,
    /// How many edges its faces have.
    pub edges: usize,
    /// Whether no edge of it has one face only.
    pub closed: bool,
    /// Whether every edge has at most two faces and every vertex one fan.
    pub manifold: bool,
    /// Whether every manifold edge is traversed once in each direction.
    pub oriented: bool,
    /// The signed volume enclosed: positive when wound outward, negative for a cavity or an
    /// inverted shell; meaningful only when `closed`.
    pub volume: f64,
    /// `V − E + F`.
    pub euler_characteristic: i64,
    /// The genus, when the component is a closed, manifold, oriented surface.
    pub genus: Option<u32>,
}

/// The component of every face, numbered in order of their lowest face.
pub fn face_components(mesh: &Mesh, adj: &Adjacency) -> (Vec<u32>, usize) {
    let mut sets = DisjointSets::new(mesh.triangles.len());
    for e in 0..adj.edge_count() as u32 {
        let sides = adj.edge_sides(e);
        for s in &sides[1..] {
            sets.union(sides[0].face(), s.face());
        }
    }
    // Roots are the lowest face of each set, so numbering roots in face order numbers the
    // components by their first face.
    let mut label = vec![0; mesh.triangles.len()];
    let mut count = 0u32;
    for f in 0..mesh.triangles.len() as u32 {
        let root = sets.find(f);
        if root == f {
            label[f as usize] = count;
            count += 1;
        } else {
            label[f as usize] = label[root as usize];
        }
    }
    (label, count as usize)
}

/// The components of `mesh` with their statistics; `fans` is [`vertex_fans`]'s result.
pub fn components(mesh: &Mesh, adj: &Adjacency, fans: &[u32]) -> (Vec<u32>, Vec<Component>) {
    let (label, count) = face_components(mesh, adj);
    let mut out: Vec<Component> = (0..count)
        .map(|_| Component {
            // Lowered to the component's first face below (each component has one).
            first_face: mesh.triangles.len() as u32,
            faces: 0,
            vertices: 0,
            edges: 0,
            closed: true,
            manifold: true,
            oriented: true,
            volume: 0.0,
            euler_characteristic: 0,
            genus: None,
        })
        .collect();
    let bounds = mesh.bounds();
    let origin = if bounds.is_empty() {
        crate::mesh::Vec3::ZERO
    } else {
        0.5 * (bounds.min + bounds.max)
    };
    for (f, tri) in mesh.triangles.iter().enumerate() {
        let c = &mut out[label[f] as usize];
        c.first_face = c.first_face.min(f as u32);
        c.faces += 1;
        let [a, b, d] = tri.map(|v| mesh.positions[v as usize] - origin);
        c.volume += a.dot(b.cross(d)) / 6.0;
    }
    for e in 0..adj.edge_count() as u32 {
        let c = &mut out[label[adj.edge_sides(e)[0].face() as usize] as usize];
        c.edges += 1;
        match adj.edge_valence(e) {
            1 => c.closed = false,
            2 => c.oriented &= adj.is_consistent(e),
            _ => c.manifold = false,
        }
    }
    let mut seen: Vec<u32> = Vec::new();
    for v in 0..adj.vertex_count() as u32 {
        let faces = adj.vertex_faces(v);
        let Some(&first) = faces.first() else {
            continue;
        };
        let c0 = label[first as usize];
        if faces.iter().all(|&f| label[f as usize] == c0) {
            let c = &mut out[c0 as usize];
            c.vertices += 1;
            c.manifold &= fans[v as usize] <= 1;
        } else {
            // A vertex shared by several components: each has its own fans there, so the
            // vertex is manifold for a component when that component has one fan at it. The
            // fans split exactly along component lines, so count per component.
            seen.clear();
            seen.extend(faces.iter().map(|&f| label[f as usize]));
            seen.sort_unstable();
            seen.dedup();
            let total = fans[v as usize] as usize;
            for &ci in &seen {
                let c = &mut out[ci as usize];
                c.vertices += 1;
                if total > seen.len() {
                    c.manifold &= fans_in_component(mesh, adj, v, ci, &label) <= 1;
                }
            }
        }
    }
    for c in &mut out {
        c.euler_characteristic = c.vertices as i64 - c.edges as i64 + c.faces as i64;
        let chi = c.euler_characteristic;
        if c.closed && c.manifold && c.oriented && chi <= 2 && chi % 2 == 0 {
            c.genus = Some(((2 - chi) / 2) as u32);
        }
    }
    (label, out)
}

/// The number of fans at `v` made of faces of component `ci` (slow path, for vertices shared
/// between components that are also non-manifold within some component).
fn fans_in_component(mesh: &Mesh, adj: &Adjacency, v: u32, ci: u32, label: &[u32]) -> usize {
    let faces: Vec<u32> = adj
        .vertex_faces(v)
        .iter()
        .copied()
        .filter(|&f| label[f as usize] == ci)
        .collect();
    let mut sets = DisjointSets::new(faces.len());
    for (i, &f) in faces.iter().enumerate() {
        let tri = mesh.triangles[f as usize];
        for k in 0..3 {
            // Sides at v: the one starting at v and the one ending at v.
            if tri[k] != v && tri[(k + 1) % 3] != v {
                continue;
            }
            if let Some(g) = adj.neighbour(f, k)
                && let Ok(j) = faces.binary_search(&g)
            {
                sets.union(i as u32, j as u32);
            }
        }
    }
    (0..faces.len() as u32)
        .filter(|&i| sets.find(i) == i)
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{Vec3, primitives};

    #[test]
    fn cube_has_one_fan_per_vertex_and_genus_zero() {
        let mesh = primitives::cube(1.0);
        let adj = Adjacency::new(&mesh);
        let fans = vertex_fans(&mesh, &adj);
        assert!(fans.iter().all(|&n| n == 1));
        let (_, comps) = components(&mesh, &adj, &fans);
        assert_eq!(comps.len(), 1);
        let c = &comps[0];
        assert_eq!((c.vertices, c.edges, c.faces), (8, 18, 12));
        assert_eq!(c.genus, Some(0));
        assert!((c.volume - 1.0).abs() < 1e-12);
        assert!(duplicate_triangles(&mesh, &adj).is_empty());
    }

    #[test]
    fn bow_tie_vertex_has_two_fans() {
        // Two triangles meeting at vertex 0 only.
        let mesh = Mesh::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::Y, -Vec3::X, -Vec3::Y],
            vec![[0, 1, 2], [0, 3, 4]],
        );
        let adj = Adjacency::new(&mesh);
        let fans = vertex_fans(&mesh, &adj);
        assert_eq!(fans, [2, 1, 1, 1, 1]);
        let (label, comps) = components(&mesh, &adj, &fans);
        assert_eq!(label, [0, 1]);
        assert!(
            comps
                .iter()
                .all(|c| c.manifold && !c.closed && c.genus.is_none())
        );
    }

    #[test]
    fn open_strip_folded_back_to_a_vertex_is_one_component_with_two_fans() {
        // Three triangles in a row whose two ends meet at vertex 0 but not along an edge.
        let mesh = Mesh::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::ONE, Vec3::Z],
            vec![[0, 1, 2], [2, 1, 3], [2, 3, 4], [4, 3, 0]],
        );
        let adj = Adjacency::new(&mesh);
        let fans = vertex_fans(&mesh, &adj);
        assert_eq!(fans[0], 2);
        let (_, comps) = components(&mesh, &adj, &fans);
        assert_eq!(comps.len(), 1);
        assert!(!comps[0].manifold);
    }

    #[test]
    fn duplicates_in_either_winding_and_in_threes() {
        let mesh = Mesh::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z],
            vec![[0, 1, 2], [1, 2, 3], [2, 1, 0], [0, 1, 3], [1, 2, 0]],
        );
        let adj = Adjacency::new(&mesh);
        assert_eq!(duplicate_triangles(&mesh, &adj), [[0, 2], [0, 4]]);
    }
}
