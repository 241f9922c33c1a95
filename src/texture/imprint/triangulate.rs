//! Step 3 of the imprint, per cut face: a constrained Delaunay triangulation of its corners,
//! the shared points on its sides and the unit vertices inside it, with the split sides and the
//! boundary pieces as constraints; triangles outside the loop of split sides are dropped.
//!
//! A constraint split that lands on a side would create a vertex the neighbouring face does not
//! have (a crack). The pieces never cross a side by construction, so such a split is a bug in
//! step 1: [`check_sides_intact`] asserts it away.

use super::Ref;
use super::classify::FaceCut;
use glam::DVec2;
use rustc_hash::FxHashMap;
use spade::handles::FixedVertexHandle;
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

/// Keys at or above this are vertices local to the face (index = key − `LOCAL`).
pub(super) const LOCAL: u32 = 1 << 31;

/// The triangles of one cut face, in keys (global vertex ids, or `LOCAL + i`).
#[derive(Debug, Default)]
pub(super) struct FaceOut {
    pub tris: Vec<[u32; 3]>,
    pub uvs: Vec<[DVec2; 3]>,
    /// Per triangle: its level when it touches a boundary piece (the piece's level on its
    /// left, one less on its right).
    pub labels: Vec<Option<u32>>,
    /// Unit-boundary edges, directed with the inside on the left, and the level on their left.
    pub dirs: Vec<([u32; 2], u32)>,
    /// The UV of each local vertex.
    pub local_uv: Vec<DVec2>,
}

/// Why a face could not be triangulated (both come from the input, not from a bug).
#[derive(Debug)]
pub(super) enum TriangulateError {
    /// A UV too large or too small for the CDT.
    OutOfRange,
    /// Two different cut points with the same UV.
    Coincident,
}

type Cdt = ConstrainedDelaunayTriangulation<Point2<f64>>;

/// The shared points of one side: canonical `t`s (ascending) and the global id of the first.
#[derive(Clone, Copy, Debug)]
pub(super) struct SidePoints<'a> {
    pub t: &'a [f64],
    pub first: u32,
}

struct Builder {
    cdt: Cdt,
    key: Vec<u32>,
    out: FaceOut,
}

impl Builder {
    fn insert(&mut self, p: DVec2, key: u32) -> Result<FixedVertexHandle, TriangulateError> {
        let h = self
            .cdt
            .insert(Point2::new(p.x, p.y))
            .map_err(|_| TriangulateError::OutOfRange)?;
        if h.index() < self.key.len() {
            if self.key[h.index()] != key {
                return Err(TriangulateError::Coincident);
            }
        } else {
            self.key.push(key);
        }
        Ok(h)
    }

    /// Gives keys to the vertices a constraint split created.
    fn adopt_new_vertices(&mut self) {
        while self.key.len() < self.cdt.num_vertices() {
            let h = FixedVertexHandle::from_index(self.key.len());
            let p = self.cdt.vertex(h).position();
            self.key.push(LOCAL + self.out.local_uv.len() as u32);
            self.out.local_uv.push(DVec2::new(p.x, p.y));
        }
    }
}

/// Triangulates face (`c`, `v`) with the shared side points `sides` and its cut.
pub(super) fn triangulate(
    c: &[DVec2; 3],
    v: &[u32; 3],
    sides: [SidePoints; 3],
    cut: &FaceCut,
) -> Result<FaceOut, TriangulateError> {
    let mut b = Builder {
        cdt: Cdt::new(),
        key: Vec::new(),
        out: FaceOut::default(),
    };
    // The loop: corner k, then side k's points from corner k to corner k + 1.
    let mut ring: Vec<FixedVertexHandle> = Vec::new();
    let mut side_start = [0usize; 3];
    for k in 0..3 {
        side_start[k] = ring.len();
        ring.push(b.insert(c[k], v[k])?);
        let k1 = (k + 1) % 3;
        let forward = v[k] < v[k1];
        let (lo, hi) = if forward {
            (c[k], c[k1])
        } else {
            (c[k1], c[k])
        };
        let n = sides[k].t.len();
        for step in 0..n {
            let i = if forward { step } else { n - 1 - step };
            let t = sides[k].t[i];
            ring.push(b.insert(lo.lerp(hi, t), sides[k].first + i as u32)?);
        }
    }
    let mut interior = Vec::with_capacity(cut.interior.len());
    for &p in &cut.interior {
        let key = LOCAL + b.out.local_uv.len() as u32;
        b.out.local_uv.push(p);
        interior.push(b.insert(p, key)?);
    }
    let len = ring.len();
    for i in 0..len {
        b.cdt
            .add_constraint_and_split(ring[i], ring[(i + 1) % len], |p| p);
        b.adopt_new_vertices();
    }
    // Where a reference sits on the loop: (side, local position 0..=n+1 along it).
    let n_of = |k: usize| sides[k].t.len();
    let local_of = |k: usize, i: u32| {
        let forward = v[k] < v[(k + 1) % 3];
        if forward {
            i as usize + 1
        } else {
            n_of(k) - i as usize
        }
    };
    let on_side = |r: Ref, k: usize| -> Option<usize> {
        match r {
            Ref::Corner(j) if j as usize == k => Some(0),
            Ref::Corner(j) if j as usize == (k + 1) % 3 => Some(n_of(k) + 1),
            Ref::Side(s, i) if s as usize == k => Some(local_of(k, i)),
            _ => None,
        }
    };
    let handle_of = |r: Ref| -> FixedVertexHandle {
        match r {
            Ref::Corner(j) => ring[side_start[j as usize]],
            Ref::Side(k, i) => ring[side_start[k as usize] + local_of(k as usize, i)],
            Ref::Interior(i) => interior[i as usize],
        }
    };
    for &([r1, r2], level) in &cut.pieces {
        if let Some((k, l1, l2)) = (0..3).find_map(|k| Some((k, on_side(r1, k)?, on_side(r2, k)?)))
        {
            // A piece along a side runs over the loop's own edges.
            let at = |l: usize| b.key[ring[(side_start[k] + l) % len].index()];
            if l1 < l2 {
                (l1..l2).for_each(|l| b.out.dirs.push(([at(l), at(l + 1)], level)));
            } else {
                (l2..l1).for_each(|l| b.out.dirs.push(([at(l + 1), at(l)], level)));
            }
            continue;
        }
        let edges = b
            .cdt
            .add_constraint_and_split(handle_of(r1), handle_of(r2), |p| p);
        b.adopt_new_vertices();
        for e in edges {
            let [from, to] = b.cdt.directed_edge(e).vertices();
            b.out
                .dirs
                .push(([b.key[from.fix().index()], b.key[to.fix().index()]], level));
        }
    }
    check_sides_intact(&b.cdt, &ring);
    collect(b)
}

/// Panics when a side of the face lost an edge of its loop to a constraint split: that split
/// put a vertex on the side that the neighbouring face lacks, a crack.
pub(super) fn check_sides_intact(cdt: &Cdt, ring: &[FixedVertexHandle]) {
    for i in 0..ring.len() {
        let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
        assert!(
            cdt.get_edge_from_neighbors(a, b).is_some(),
            "imprint bug: a constraint split a face side between loop points {i} and {} \
             (a crack)",
            (i + 1) % ring.len()
        );
    }
}

/// Keeps the triangles inside the loop (not reachable from the outer face without crossing a
/// constraint) and labels those that touch a directed boundary piece.
fn collect(b: Builder) -> Result<FaceOut, TriangulateError> {
    let Builder { cdt, key, mut out } = b;
    let mut outside = vec![false; cdt.num_all_faces()];
    let mut stack = Vec::new();
    for face in cdt.inner_faces() {
        let seeded = face
            .adjacent_edges()
            .iter()
            .any(|e| e.rev().face().is_outer() && !cdt.is_constraint_edge(e.as_undirected().fix()));
        if seeded {
            outside[face.fix().index()] = true;
            stack.push(face.fix());
        }
    }
    while let Some(f) = stack.pop() {
        for e in cdt.face(f).adjacent_edges() {
            if cdt.is_constraint_edge(e.as_undirected().fix()) {
                continue;
            }
            if let Some(g) = e.rev().face().as_inner() {
                let g = g.fix();
                if !outside[g.index()] {
                    outside[g.index()] = true;
                    stack.push(g);
                }
            }
        }
    }
    let dirs: FxHashMap<[u32; 2], u32> = out.dirs.iter().copied().collect();
    for face in cdt.inner_faces() {
        if outside[face.fix().index()] {
            continue;
        }
        let vs = face.vertices();
        let k = vs.map(|h| key[h.fix().index()]);
        let uv = vs.map(|h| {
            let p = h.position();
            DVec2::new(p.x, p.y)
        });
        let mut label = None;
        for i in 0..3 {
            let (a, b) = (k[i], k[(i + 1) % 3]);
            if let Some(&level) = dirs.get(&[a, b]) {
                label = Some(level);
            } else if let Some(&level) = dirs.get(&[b, a]) {
                label = label.or(Some(level - 1));
            }
        }
        out.tris.push(k);
        out.uvs.push(uv);
        out.labels.push(label);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[should_panic(expected = "a crack")]
    fn a_constraint_split_on_a_side_is_caught() {
        // A triangle's loop, then a constraint from outside the face across its bottom side:
        // the split lands on the side.
        let mut cdt = Cdt::new();
        let ring: Vec<_> = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)]
            .iter()
            .map(|&(x, y)| cdt.insert(Point2::new(x, y)).unwrap())
            .collect();
        for i in 0..3 {
            cdt.add_constraint_and_split(ring[i], ring[(i + 1) % 3], |p| p);
        }
        let a = cdt.insert(Point2::new(0.5, -0.5)).unwrap();
        let b = cdt.insert(Point2::new(0.2, 0.2)).unwrap();
        cdt.add_constraint_and_split(a, b, |p| p);
        check_sides_intact(&cdt, &ring);
    }

    #[test]
    fn an_intact_loop_passes_the_crack_check() {
        let mut cdt = Cdt::new();
        let ring: Vec<_> = [(0.0, 0.0), (0.5, 0.0), (1.0, 0.0), (0.0, 1.0)]
            .iter()
            .map(|&(x, y)| cdt.insert(Point2::new(x, y)).unwrap())
            .collect();
        for i in 0..4 {
            cdt.add_constraint_and_split(ring[i], ring[(i + 1) % 4], |p| p);
        }
        let b = cdt.insert(Point2::new(0.2, 0.2)).unwrap();
        cdt.add_constraint_and_split(ring[1], b, |p| p);
        check_sides_intact(&cdt, &ring);
    }
}
