//! Step 5 of the imprint: the level of every output face, and the boundary loops.
//!
//! A face's level is the number of nested rings around it: 0 outside every unit, 1 inside a
//! unit, 2 inside its first inset ring, and so on (the winding number of all rings, since every
//! ring runs with its filled side on its left). Seeds are the small triangles that hold a ring
//! piece as an edge: the ring's level when the piece runs counter-clockwise around them, one
//! less otherwise. A flood fill over the region's output faces spreads each seed's level
//! without crossing a ring edge. A component that no ring touches (a region face set wholly
//! inside or outside every unit) is decided by the winding number of one UV point, with exact
//! orientation predicates.

use super::{Imprint, VertexOrigin, classify::coord};
use crate::mesh::adjacency::Adjacency;
use crate::mesh::{Mesh, Vec3};
use glam::DVec2;
use robust::orient2d;
use rustc_hash::{FxHashMap, FxHashSet};

/// The output faces as they are assembled.
#[derive(Debug, Default)]
pub(super) struct Assembled {
    pub triangles: Vec<[u32; 3]>,
    pub face_origin: Vec<u32>,
    pub face_uv: Vec<Option<[DVec2; 3]>>,
    pub labels: Vec<Option<u32>>,
    /// Ring edges, directed with the inside on the left.
    pub boundary: Vec<[u32; 2]>,
}

impl Assembled {
    pub fn push(&mut self, t: [u32; 3], origin: u32, uv: Option<[DVec2; 3]>, label: Option<u32>) {
        self.triangles.push(t);
        self.face_origin.push(origin);
        self.face_uv.push(uv);
        self.labels.push(if uv.is_some() { label } else { Some(0) });
    }

    pub fn finish(
        self,
        positions: Vec<Vec3>,
        origin: Vec<VertexOrigin>,
        rings: &[Vec<DVec2>],
    ) -> Imprint {
        let mesh = Mesh::new(positions, self.triangles);
        let adjacency = Adjacency::new(&mesh);
        let walls: FxHashSet<[u32; 2]> = self
            .boundary
            .iter()
            .map(|&[a, b]| [a.min(b), a.max(b)])
            .collect();
        let in_region: Vec<bool> = self.face_uv.iter().map(Option::is_some).collect();
        let mut labels = self.labels;
        let n = mesh.triangles.len();
        let mut stack: Vec<u32> = (0..n as u32)
            .filter(|&f| in_region[f as usize] && labels[f as usize].is_some())
            .collect();
        let spread = |stack: &mut Vec<u32>, labels: &mut Vec<Option<u32>>| {
            while let Some(f) = stack.pop() {
                let l = labels[f as usize];
                let t = mesh.triangles[f as usize];
                for k in 0..3 {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    if walls.contains(&[a.min(b), a.max(b)]) {
                        continue;
                    }
                    if let Some(g) = adjacency.neighbour(f, k)
                        && in_region[g as usize]
                        && labels[g as usize].is_none()
                    {
                        labels[g as usize] = l;
                        stack.push(g);
                    }
                }
            }
        };
        spread(&mut stack, &mut labels);
        for f in 0..n {
            if labels[f].is_none() {
                let uv = self.face_uv[f].unwrap_or([DVec2::ZERO; 3]);
                let centroid = (uv[0] + uv[1] + uv[2]) / 3.0;
                labels[f] = Some(winding(rings, centroid).max(0) as u32);
                stack.push(f as u32);
                spread(&mut stack, &mut labels);
            }
        }
        let level: Vec<u32> = labels.iter().map(|l| l.unwrap_or(0)).collect();
        let inside: Vec<bool> = level.iter().map(|&l| l > 0).collect();
        let boundary_loops = loops(&mesh, &adjacency, &inside);
        Imprint {
            mesh,
            inside,
            level,
            in_region,
            face_origin: self.face_origin,
            face_uv: self.face_uv,
            vertex_origin: origin,
            boundary_loops,
        }
    }
}

/// The winding number of the rings around `p`, from exact orientation signs.
pub(crate) fn winding(rings: &[Vec<DVec2>], p: DVec2) -> i32 {
    let mut w = 0;
    for ring in rings {
        let n = ring.len();
        for i in 0..n {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            if a.y <= p.y {
                if b.y > p.y && orient2d(coord(a), coord(b), coord(p)) > 0.0 {
                    w += 1;
                }
            } else if b.y <= p.y && orient2d(coord(a), coord(b), coord(p)) < 0.0 {
                w -= 1;
            }
        }
    }
    w
}

/// The edges of inside faces whose other side is not inside, chained into cycles.
pub(crate) fn loops(mesh: &Mesh, adjacency: &Adjacency, inside: &[bool]) -> Vec<Vec<u32>> {
    let mut next: FxHashMap<u32, Vec<u32>> = FxHashMap::default();
    let mut count = 0usize;
    for (f, t) in mesh.triangles.iter().enumerate() {
        if !inside[f] {
            continue;
        }
        for k in 0..3 {
            let across = adjacency.neighbour(f as u32, k);
            if across.is_none_or(|g| !inside[g as usize]) {
                next.entry(t[k]).or_default().push(t[(k + 1) % 3]);
                count += 1;
            }
        }
    }
    let mut starts: Vec<u32> = next.keys().copied().collect();
    starts.sort_unstable();
    let mut out = Vec::new();
    let mut used = 0;
    for s in starts {
        while next.get(&s).is_some_and(|v| !v.is_empty()) {
            let mut cycle = vec![s];
            let mut at = s;
            while let Some(b) = next.get_mut(&at).and_then(Vec::pop) {
                used += 1;
                if b == s {
                    break;
                }
                cycle.push(b);
                at = b;
            }
            out.push(cycle);
        }
    }
    debug_assert_eq!(used, count);
    out
}
