//! A region as a mesh of its own: validation, corner classes, boundary loops and topology.
//!
//! # Notation
//!
//! Local face `f` is region entry `f`; its corner `k` is *corner* `3f + k`. A *class* is a set
//! of corners that are one point of the flattened chart: the corners of one vertex that can be
//! reached from each other across uncut manifold edges ([`corner_classes`]). Without cuts, a
//! manifold region has exactly one class per vertex.

use super::{ChartError, TopologyKind};
use crate::mesh::adjacency::Adjacency;
use crate::mesh::{Mesh, Vec3};

/// A validated region as its own mesh, with its topology.
#[derive(Clone, Debug)]
pub struct Region {
    /// For each local face, the mesh face.
    pub faces: Vec<u32>,
    /// For each local vertex, the mesh vertex.
    pub vertices: Vec<u32>,
    /// The region with local vertex indices.
    pub mesh: Mesh,
    /// The adjacency of `mesh`.
    pub adjacency: Adjacency,
    /// For each local vertex, whether it lies on a boundary loop.
    pub on_boundary: Vec<bool>,
    /// The boundary loops as local vertices, each in the direction its faces traverse it.
    pub loops: Vec<Vec<u32>>,
    /// V − E + F.
    pub euler: i64,
    /// The classification.
    pub kind: TopologyKind,
    /// For each local face, whether it is a sliver (see `SLIVER_QUALITY`).
    pub sliver: Vec<bool>,
}

/// Disjoint sets over corners, with path halving.
struct UnionFind(Vec<u32>);

impl UnionFind {
    fn find(&mut self, mut x: u32) -> u32 {
        while self.0[x as usize] != x {
            let up = self.0[self.0[x as usize] as usize];
            self.0[x as usize] = up;
            x = up;
        }
        x
    }

    fn union(&mut self, a: u32, b: u32) {
        let (a, b) = (self.find(a), self.find(b));
        if a != b {
            self.0[a.max(b) as usize] = a.min(b);
        }
    }
}

/// The classes of corners joined across every manifold edge for which `cut(edge)` is false.
/// Returns the class of every corner and the number of classes; classes are numbered in the
/// order of their first corner.
pub fn corner_classes(
    mesh: &Mesh,
    adjacency: &Adjacency,
    cut: impl Fn(u32) -> bool,
) -> (Vec<u32>, usize) {
    let corners = 3 * mesh.triangles.len();
    let mut sets = UnionFind((0..corners as u32).collect());
    for e in 0..adjacency.edge_count() as u32 {
        if cut(e) {
            continue;
        }
        if let [s, t] = *adjacency.edge_sides(e) {
            let (f, g) = (s.face(), t.face());
            let (tf, tg) = (mesh.triangles[f as usize], mesh.triangles[g as usize]);
            for k in [s.side(), (s.side() + 1) % 3] {
                if let Some(m) = tg.iter().position(|&v| v == tf[k]) {
                    sets.union(3 * f + k as u32, 3 * g + m as u32);
                }
            }
        }
    }
    let mut of_root: Vec<Option<u32>> = vec![None; corners];
    let mut count = 0u32;
    let class = (0..corners as u32)
        .map(|c| {
            *of_root[sets.find(c) as usize].get_or_insert_with(|| {
                count += 1;
                count - 1
            })
        })
        .collect();
    (class, count as usize)
}

/// The open sides (on boundary edges, or on edges for which `cut` is true) chained into loops
/// of classes. Each loop lists classes in the direction the faces traverse the sides. Returns
/// `None` when a class has two open sides leaving it, which a manifold region cut along a
/// graph of edges never has.
pub fn boundary_loops(
    adjacency: &Adjacency,
    class: &[u32],
    classes: usize,
    cut: impl Fn(u32) -> bool,
) -> Option<Vec<Vec<u32>>> {
    let mut next: Vec<Option<u32>> = vec![None; classes];
    let mut open = 0usize;
    for e in 0..adjacency.edge_count() as u32 {
        if adjacency.edge_valence(e) != 1 && !cut(e) {
            continue;
        }
        for s in adjacency.edge_sides(e) {
            let (f, k) = (s.face() as usize, s.side());
            let from = class[3 * f + k];
            let to = class[3 * f + (k + 1) % 3];
            if next[from as usize].replace(to).is_some() {
                return None;
            }
            open += 1;
        }
    }
    let mut seen = vec![false; classes];
    let mut loops = Vec::new();
    let mut walked = 0usize;
    for start in 0..classes as u32 {
        if next[start as usize].is_none() || seen[start as usize] {
            continue;
        }
        let mut ring = Vec::new();
        let mut c = start;
        while !seen[c as usize] {
            seen[c as usize] = true;
            ring.push(c);
            c = next[c as usize]?;
        }
        if c != start {
            return None;
        }
        walked += ring.len();
        loops.push(ring);
    }
    (walked == open).then_some(loops)
}

/// The quality 4√3·area / Σ edge² of a triangle: 1 when equilateral, 0 when degenerate.
pub fn quality(p: [Vec3; 3]) -> f64 {
    let area2 = (p[1] - p[0]).cross(p[2] - p[0]).length();
    let edges =
        p[0].distance_squared(p[1]) + p[1].distance_squared(p[2]) + p[2].distance_squared(p[0]);
    if edges > 0.0 {
        2.0 * 3f64.sqrt() * area2 / edges
    } else {
        0.0
    }
}

impl Region {
    /// Validates `region` against `mesh` and builds its local mesh and topology.
    pub fn new(mesh: &Mesh, region: &[u32]) -> Result<Region, ChartError> {
        check_faces(mesh, region)?;
        let (vertices, sub) = local_mesh(mesh, region);
        let adjacency = Adjacency::new(&sub);
        check_edges(&adjacency, &vertices, region)?;
        check_connected(&adjacency, region)?;
        let (class, classes) = corner_classes(&sub, &adjacency, |_| false);
        let (vertices, sub, adjacency, class, classes) = if classes == vertices.len() {
            (vertices, sub, adjacency, class, classes)
        } else {
            let (vertices, sub) = split_fans(&sub, &vertices, &class, classes);
            let adjacency = Adjacency::new(&sub);
            let (class, classes) = corner_classes(&sub, &adjacency, |_| false);
            (vertices, sub, adjacency, class, classes)
        };
        let sliver: Vec<bool> = (0..sub.triangles.len())
            .map(|f| quality(sub.corners(f)) < super::SLIVER_QUALITY)
            .collect();
        if sliver.iter().all(|&s| s) {
            return Err(ChartError::NoArea {
                faces: region.len(),
            });
        }
        let loops = vertex_loops(&sub, &adjacency, &vertices, &class, classes)?;
        let mut on_boundary = vec![false; vertices.len()];
        for &v in loops.iter().flatten() {
            on_boundary[v as usize] = true;
        }
        let euler = vertices.len() as i64 - adjacency.edge_count() as i64 + region.len() as i64;
        let kind = topology_kind(loops.len(), euler)?;
        Ok(Region {
            faces: region.to_vec(),
            vertices,
            mesh: sub,
            adjacency,
            on_boundary,
            loops,
            euler,
            kind,
            sliver,
        })
    }
}

/// Checks that `region` lists faces of `mesh`, each once, with three distinct corners.
fn check_faces(mesh: &Mesh, region: &[u32]) -> Result<(), ChartError> {
    if region.is_empty() {
        return Err(ChartError::EmptyRegion);
    }
    let mut listed = vec![false; mesh.triangles.len()];
    for (position, &face) in region.iter().enumerate() {
        let slot = listed
            .get_mut(face as usize)
            .ok_or(ChartError::FaceOutOfRange {
                position,
                face,
                faces: mesh.triangles.len(),
            })?;
        if *slot {
            return Err(ChartError::DuplicateFace { face });
        }
        *slot = true;
        let [a, b, c] = mesh.triangles[face as usize];
        if a == b || b == c || c == a {
            return Err(ChartError::RepeatedVertex { face });
        }
    }
    Ok(())
}

/// The region as a mesh of its own: its vertices (mesh vertices in order of first use) and the
/// local mesh.
fn local_mesh(mesh: &Mesh, region: &[u32]) -> (Vec<u32>, Mesh) {
    let (local, vertices) = mesh.sub_mesh(region.iter().map(|&f| f as usize));
    (vertices, local)
}

/// Checks that every edge of the local mesh has at most two faces, consistently wound.
fn check_edges(adjacency: &Adjacency, vertices: &[u32], region: &[u32]) -> Result<(), ChartError> {
    for e in 0..adjacency.edge_count() as u32 {
        let [a, b] = adjacency.edge(e).map(|v| vertices[v as usize]);
        let sides = adjacency.edge_sides(e);
        if sides.len() > 2 {
            return Err(ChartError::NonManifoldEdge {
                a: a.min(b),
                b: a.max(b),
                faces: sides.len(),
            });
        }
        if sides.len() == 2 && !adjacency.is_consistent(e) {
            return Err(ChartError::InconsistentWinding {
                f: region[sides[0].face() as usize],
                g: region[sides[1].face() as usize],
                a: a.min(b),
                b: a.max(b),
            });
        }
    }

    Ok(())
}

/// The local mesh with one vertex per corner class: a vertex where separate fans of region
/// faces meet (the region touches itself at a point) becomes one vertex per fan, all standing
/// for the same mesh vertex. This opens the region at that point, as a cut does along edges;
/// no edge changes, since two fans share none.
fn split_fans(sub: &Mesh, vertices: &[u32], class: &[u32], classes: usize) -> (Vec<u32>, Mesh) {
    let mut split = vec![0u32; classes];
    let mut positions = vec![Vec3::ZERO; classes];
    for (c, &k) in class.iter().enumerate() {
        let v = sub.triangles[c / 3][c % 3] as usize;
        split[k as usize] = vertices[v];
        positions[k as usize] = sub.positions[v];
    }
    let triangles = (0..sub.triangles.len())
        .map(|f| [0, 1, 2].map(|k| class[3 * f + k]))
        .collect();
    (split, Mesh::new(positions, triangles))
}

/// The boundary loops as loops of local vertices.
fn vertex_loops(
    sub: &Mesh,
    adjacency: &Adjacency,
    vertices: &[u32],
    class: &[u32],
    classes: usize,
) -> Result<Vec<Vec<u32>>, ChartError> {
    // One class per vertex, so loops of classes are loops of vertices.
    let class_vertex = {
        let mut cv = vec![0u32; classes];
        for (c, &k) in class.iter().enumerate() {
            cv[k as usize] = sub.triangles[c / 3][c % 3];
        }
        cv
    };
    let loops: Vec<Vec<u32>> = boundary_loops(adjacency, class, classes, |_| false)
        .ok_or(ChartError::NonManifoldVertex {
            vertex: vertices[0],
            fans: 2,
        })?
        .into_iter()
        .map(|l| l.into_iter().map(|c| class_vertex[c as usize]).collect())
        .collect();
    Ok(loops)
}

/// The topology of a region with `loops` boundary loops and Euler characteristic `euler`.
fn topology_kind(loops: usize, euler: i64) -> Result<TopologyKind, ChartError> {
    let genus2 = 2 - euler - loops as i64;
    let kind = match (loops, euler) {
        (1, 1) => TopologyKind::Disk,
        (2, 0) => TopologyKind::Annulus,
        (0, 2) => TopologyKind::Closed,
        (n, e) if n >= 3 && e == 2 - n as i64 => TopologyKind::MultiplyConnected { loops: n },
        (n, _) if genus2 > 0 && genus2.rem_euclid(2) == 0 => TopologyKind::Handles {
            loops: n,
            genus: (genus2 / 2) as usize,
        },
        _ => {
            return Err(ChartError::UnsupportedTopology {
                loops,
                euler,
                genus: genus2 / 2,
            });
        }
    };
    Ok(kind)
}

impl Region {
    /// The number of local vertices.
    pub fn vertex_count(&self) -> usize {
        self.vertices.len()
    }
}

/// Breadth-first search across manifold edges from the first face.
fn check_connected(adjacency: &Adjacency, region: &[u32]) -> Result<(), ChartError> {
    let n = adjacency.face_count();
    let mut component: Vec<Option<u32>> = vec![None; n];
    let mut components = 0u32;
    let mut stray = None;
    let mut queue = Vec::new();
    for start in 0..n {
        if component[start].is_some() {
            continue;
        }
        if components == 1 && stray.is_none() {
            stray = Some(start);
        }
        component[start] = Some(components);
        queue.push(start as u32);
        while let Some(f) = queue.pop() {
            for g in adjacency.neighbours(f) {
                if g != crate::mesh::adjacency::NO_FACE && component[g as usize].is_none() {
                    component[g as usize] = Some(components);
                    queue.push(g);
                }
            }
        }
        components += 1;
    }
    match stray {
        Some(face) => Err(ChartError::NotConnected {
            first: region[0],
            face: region[face],
            components: components as usize,
        }),
        None => Ok(()),
    }
}
