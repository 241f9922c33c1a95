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

/// The loop of a face's boundary in the triangulation: corner `k`, then side `k`'s points from
/// corner `k` to corner `k + 1`, for each `k`.
struct FaceLoop {
    ring: Vec<FixedVertexHandle>,
    /// Where side `k` starts in `ring` (at corner `k`).
    side_start: [usize; 3],
    /// How many shared points side `k` has.
    points: [usize; 3],
    /// Whether side `k` runs from its lower mesh vertex to its higher one.
    forward: [bool; 3],
}

impl FaceLoop {
    /// The position along side `k` (0 at corner `k`, `points + 1` at corner `k + 1`) of its
    /// shared point `i` (in canonical order).
    fn local(&self, k: usize, i: u32) -> usize {
        if self.forward[k] {
            i as usize + 1
        } else {
            self.points[k] - i as usize
        }
    }

    /// Where `r` sits along side `k`, if it is on it.
    fn on_side(&self, r: Ref, k: usize) -> Option<usize> {
        match r {
            Ref::Corner(j) if j as usize == k => Some(0),
            Ref::Corner(j) if j as usize == (k + 1) % 3 => Some(self.points[k] + 1),
            Ref::Side(s, i) if s as usize == k => Some(self.local(k, i)),
            _ => None,
        }
    }

    /// The vertex at position `l` along side `k`.
    fn at(&self, k: usize, l: usize) -> FixedVertexHandle {
        self.ring[(self.side_start[k] + l) % self.ring.len()]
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
    let face_loop = b.face_loop(c, v, &sides)?;
    let mut interior = Vec::with_capacity(cut.interior.len());
    for &p in &cut.interior {
        let key = LOCAL + b.out.local_uv.len() as u32;
        b.out.local_uv.push(p);
        interior.push(b.insert(p, key)?);
    }
    let ring = &face_loop.ring;
    for i in 0..ring.len() {
        b.cdt
            .add_constraint_and_split(ring[i], ring[(i + 1) % ring.len()], |p| p);
        b.adopt_new_vertices();
    }
    b.add_pieces(cut, &face_loop, &interior);
    check_sides_intact(&b.cdt, ring);
    collect(b)
}

impl Builder {
    /// Inserts the face's corners and its sides' shared points, in loop order.
    fn face_loop(
        &mut self,
        c: &[DVec2; 3],
        v: &[u32; 3],
        sides: &[SidePoints; 3],
    ) -> Result<FaceLoop, TriangulateError> {
        let mut face_loop = FaceLoop {
            ring: Vec::new(),
            side_start: [0; 3],
            points: [0, 1, 2].map(|k| sides[k].t.len()),
            forward: [0, 1, 2].map(|k| v[k] < v[(k + 1) % 3]),
        };
        for k in 0..3 {
            face_loop.side_start[k] = face_loop.ring.len();
            face_loop.ring.push(self.insert(c[k], v[k])?);
            let k1 = (k + 1) % 3;
            let forward = face_loop.forward[k];
            let (lo, hi) = if forward {
                (c[k], c[k1])
            } else {
                (c[k1], c[k])
            };
            let n = sides[k].t.len();
            for step in 0..n {
                let i = if forward { step } else { n - 1 - step };
                let t = sides[k].t[i];
                let h = self.insert(lo.lerp(hi, t), sides[k].first + i as u32)?;
                face_loop.ring.push(h);
            }
        }
        Ok(face_loop)
    }

    /// The boundary pieces of `cut` as constraints, each recorded directed with the level on
    /// its left; a piece along a side runs over the loop's own edges.
    fn add_pieces(&mut self, cut: &FaceCut, face_loop: &FaceLoop, interior: &[FixedVertexHandle]) {
        let handle_of = |r: Ref| -> FixedVertexHandle {
            match r {
                Ref::Corner(j) => face_loop.ring[face_loop.side_start[j as usize]],
                Ref::Side(k, i) => face_loop.at(k as usize, face_loop.local(k as usize, i)),
                Ref::Interior(i) => interior[i as usize],
            }
        };
        for &([r1, r2], level) in &cut.pieces {
            let along = (0..3)
                .find_map(|k| Some((k, face_loop.on_side(r1, k)?, face_loop.on_side(r2, k)?)));
            if let Some((k, l1, l2)) = along {
                let at = |l: usize| self.key[face_loop.at(k, l).index()];
                if l1 < l2 {
                    (l1..l2).for_each(|l| self.out.dirs.push(([at(l), at(l + 1)], level)));
                } else {
                    (l2..l1).for_each(|l| self.out.dirs.push(([at(l + 1), at(l)], level)));
                }
                continue;
            }
            let edges = self
                .cdt
                .add_constraint_and_split(handle_of(r1), handle_of(r2), |p| p);
            self.adopt_new_vertices();
            for e in edges {
                let [from, to] = self.cdt.directed_edge(e).vertices();
                let dir = [self.key[from.fix().index()], self.key[to.fix().index()]];
                self.out.dirs.push((dir, level));
            }
        }
    }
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
