//! One footprint triangulated by itself: steps 3 to 5 of the [footprints](super).
//!
//! The patch's boundary vertices (the outline's crossings with the mesh's edges and its
//! corners, shared with the outside faces) and its rings' corners go into a constrained
//! Delaunay triangulation in UV (Chew 1989, spade), constrained by the boundary and ring edges.
//! The input's vertices under the patch are left out where the surface does without them: each
//! is tested against the triangle of the triangulation that holds it in UV, lifted to 3D, and
//! those farther than the chordal tolerance from it are put in and the triangulation made
//! again (a few rounds, then all that are left). The triangles reached from the left of the
//! boundary edges without crossing one are the patch, each with its level (one more across a
//! ring edge from its right to its left), and each takes the input face under its UV centroid.
//!
//! # Complexity
//!
//! O(k log k) per triangulation of k points, at most [`ROUNDS`] + 1 of them; one point location
//! per input vertex under the patch and round.
//!
//! # Errors
//!
//! None: `None` when the patch cannot be made so (a boundary edge split, two points with one
//! UV, a level that disagrees, a walk that leaves the triangulation); the caller keeps the
//! imprint's faces, or imprints the rings.

use super::{Locator, NEW, Patch, PatchOut, lift};
use crate::mesh::{Mesh, Vec3};
use crate::texture::imprint::{Imprint, VertexOrigin};
use glam::DVec2;
use rustc_hash::{FxHashMap, FxHashSet};
use spade::handles::{FixedFaceHandle, FixedVertexHandle};
use spade::{ConstrainedDelaunayTriangulation, Point2, PositionInTriangulation, Triangulation};

type Cdt = ConstrainedDelaunayTriangulation<Point2<f64>>;

/// Rounds of putting back the input vertices that the surface needs, before all that are still
/// left out go in.
pub(super) const ROUNDS: usize = 3;

/// What triangulating one patch reads.
pub(super) struct Context<'a> {
    pub im: &'a Imprint,
    pub input: &'a Mesh,
    /// The inset rings, each with its filled side on its left.
    pub rings: &'a [&'a [DVec2]],
    pub locator: &'a Locator,
    /// The directed edges of the imprint's boundary loops.
    pub loop_edges: &'a FxHashSet<(u32, u32)>,
    /// The imprint's snapping distance in UV.
    pub eps: f64,
    /// How far the patch's surface may depart from an input vertex left out.
    pub tolerance: f64,
}

/// The patch's boundary and the points that are not its rings' corners: the boundary edges
/// (imprint vertices, directed with the patch on their left), and every imprint vertex to put
/// into the triangulation with its UV.
struct Frame {
    boundary: Vec<(u32, u32)>,
    fixed: Vec<(u32, DVec2)>,
    /// The input's vertices under the patch, off its boundary, with their UVs.
    under: Vec<(u32, DVec2)>,
}

/// Steps 3 to 5 for one patch (see the [module documentation](self)).
pub(super) fn triangulate(ctx: &Context, patch: &Patch) -> Option<PatchOut> {
    let frame = frame(ctx, patch)?;
    let mut kept: Vec<(u32, DVec2)> = Vec::new();
    for round in 0..=ROUNDS {
        let built = Built::new(ctx, patch, &frame, &kept)?;
        let missing: Vec<(u32, DVec2)> = (frame.under.iter())
            .filter(|(v, _)| !built.handle.contains_key(v))
            .filter(|&&(v, q)| round == ROUNDS || built.departs(ctx, v, q))
            .copied()
            .collect();
        if missing.is_empty() {
            return built.finish(ctx, patch, &frame);
        }
        kept.extend(missing);
    }
    Built::new(ctx, patch, &frame, &kept)?.finish(ctx, patch, &frame)
}

/// The boundary edges of `patch` and its vertices by kind.
fn frame(ctx: &Context, patch: &Patch) -> Option<Frame> {
    let im = ctx.im;
    let mut boundary: Vec<(u32, u32)> = Vec::new();
    let mut on_loop: FxHashSet<u32> = FxHashSet::default();
    for &f in &patch.faces {
        let t = im.mesh.triangles[f as usize];
        for k in 0..3 {
            let edge = (t[k], t[(k + 1) % 3]);
            if ctx.loop_edges.contains(&edge) {
                boundary.push(edge);
                on_loop.insert(edge.0);
                on_loop.insert(edge.1);
            }
        }
    }
    let mut seen: FxHashSet<u32> = FxHashSet::default();
    let (mut fixed, mut under) = (Vec::new(), Vec::new());
    for &f in &patch.faces {
        let t = im.mesh.triangles[f as usize];
        let uv = im.face_uv[f as usize]?;
        for k in 0..3 {
            if !seen.insert(t[k]) {
                continue;
            }
            if on_loop.contains(&t[k]) {
                fixed.push((t[k], uv[k]));
            } else if matches!(im.vertex_origin[t[k] as usize], VertexOrigin::Vertex(_)) {
                under.push((t[k], uv[k]));
            }
        }
    }
    Some(Frame {
        boundary,
        fixed,
        under,
    })
}

/// A patch's triangulation with its constraints.
struct Built {
    cdt: Cdt,
    /// Per triangulation vertex: its imprint vertex, or `NEW + i` for new vertex `i`.
    key: Vec<u32>,
    handle: FxHashMap<u32, FixedVertexHandle>,
    /// The new vertices (ring corners off the imprint's vertices), lifted to the surface.
    vertices: Vec<(Vec3, VertexOrigin)>,
    /// The ring edges as triangulation vertex pairs, directed with the ring's filled side on
    /// their left.
    ring_edges: FxHashSet<(usize, usize)>,
}

impl Built {
    /// The triangulation of the frame's fixed points, the input vertices `kept` and the rings'
    /// corners, with the boundary and ring edges as constraints.
    fn new(ctx: &Context, patch: &Patch, frame: &Frame, kept: &[(u32, DVec2)]) -> Option<Built> {
        let mut b = Built {
            cdt: Cdt::new(),
            key: Vec::new(),
            handle: FxHashMap::default(),
            vertices: Vec::new(),
            ring_edges: FxHashSet::default(),
        };
        for &(v, q) in frame.fixed.iter().chain(kept) {
            let h = b.insert(q, v)?;
            b.handle.insert(v, h);
        }
        let rings = (patch.rings.iter())
            .map(|&r| b.ring_corners(ctx, ctx.rings[r]))
            .collect::<Option<Vec<_>>>()?;
        for &(a, c) in &frame.boundary {
            if b.cdt.try_add_constraint(b.handle[&a], b.handle[&c]).len() != 1 {
                return None;
            }
        }
        for hs in &rings {
            for i in 0..hs.len() {
                let edges = b.cdt.try_add_constraint(hs[i], hs[(i + 1) % hs.len()]);
                if edges.is_empty() {
                    return None;
                }
                for e in edges {
                    let [from, to] = b.cdt.directed_edge(e).vertices();
                    b.ring_edges.insert((from.fix().index(), to.fix().index()));
                }
            }
        }
        // A boundary edge must still be one edge: a point put in on it would be a crack.
        (frame.boundary.iter())
            .all(|(a, c)| (b.cdt.get_edge_from_neighbors(b.handle[a], b.handle[c])).is_some())
            .then_some(b)
    }

    /// Inserts `p` with key `k`; `None` when another point already has its UV.
    fn insert(&mut self, p: DVec2, k: u32) -> Option<FixedVertexHandle> {
        let h = self.cdt.insert(Point2::new(p.x, p.y)).ok()?;
        if h.index() < self.key.len() {
            return (self.key[h.index()] == k).then_some(h);
        }
        self.key.push(k);
        Some(h)
    }

    /// The handles of a ring's corners: each the imprint vertex within ε of it in the face it
    /// falls in, or a new vertex lifted from that face; `None` when a corner falls in no
    /// inside face or the ring keeps fewer than three.
    fn ring_corners(&mut self, ctx: &Context, ring: &[DVec2]) -> Option<Vec<FixedVertexHandle>> {
        let im = ctx.im;
        let mut hs: Vec<FixedVertexHandle> = Vec::with_capacity(ring.len());
        for &q in ring {
            let f = ctx.locator.face_at(im, q)?;
            let t = im.mesh.triangles[f as usize];
            let uv = im.face_uv[f as usize]?;
            let h = match (0..3).find(|&k| uv[k].distance(q) <= ctx.eps) {
                Some(k) => match self.handle.get(&t[k]) {
                    Some(&h) => h,
                    None => {
                        let h = self.insert(uv[k], t[k])?;
                        self.handle.insert(t[k], h);
                        h
                    }
                },
                None => {
                    let k = NEW + self.vertices.len() as u32;
                    let h = self.insert(q, k)?;
                    if h.index() == self.key.len() - 1 && self.key[h.index()] == k {
                        self.vertices.push(lift(im, ctx.input, f, q));
                    }
                    h
                }
            };
            if hs.last() != Some(&h) {
                hs.push(h);
            }
        }
        if hs.len() > 1 && hs.first() == hs.last() {
            hs.pop();
        }
        (hs.len() >= 3).then_some(hs)
    }

    /// The 3D position of triangulation vertex `h`.
    fn position(&self, im: &Imprint, h: FixedVertexHandle) -> Vec3 {
        let k = self.key[h.index()];
        if k >= NEW {
            self.vertices[(k - NEW) as usize].0
        } else {
            im.mesh.positions[k as usize]
        }
    }

    /// Whether the triangle that holds input vertex `v` (UV `q`) in the triangulation, lifted
    /// to 3D, passes farther than the tolerance from `v`.
    fn departs(&self, ctx: &Context, v: u32, q: DVec2) -> bool {
        let face = match self.cdt.locate(Point2::new(q.x, q.y)) {
            PositionInTriangulation::OnFace(f) => f,
            PositionInTriangulation::OnEdge(e) => match self.cdt.directed_edge(e).face().as_inner()
            {
                Some(f) => f.fix(),
                None => return true,
            },
            PositionInTriangulation::OnVertex(h) => {
                let p = ctx.im.mesh.positions[v as usize];
                return p.distance(self.position(ctx.im, h)) > ctx.tolerance;
            }
            _ => return true,
        };
        let vs = self.cdt.face(face).vertices();
        let uv = vs.map(|h| {
            let p = h.position();
            DVec2::new(p.x, p.y)
        });
        let w = super::uv_barycentric(&uv, q);
        let [a, b, c] = vs.map(|h| self.position(ctx.im, h.fix()));
        let on_triangle = a * w[0] + b * w[1] + c * w[2];
        on_triangle.distance(ctx.im.mesh.positions[v as usize]) > ctx.tolerance
    }

    /// Steps 4 and 5: the triangles of the patch with their levels and input faces.
    fn finish(self, ctx: &Context, patch: &Patch, frame: &Frame) -> Option<PatchOut> {
        let level = self.levels(frame)?;
        let mut out = PatchOut {
            vertices: Vec::new(),
            tris: Vec::new(),
            uvs: Vec::new(),
            levels: Vec::new(),
            origins: Vec::new(),
        };
        for face in self.cdt.inner_faces() {
            let l = level[face.fix().index()];
            if l == 0 {
                continue;
            }
            let vs = face.vertices();
            let uv = vs.map(|h| {
                let p = h.position();
                DVec2::new(p.x, p.y)
            });
            let centroid = (uv[0] + uv[1] + uv[2]) / 3.0;
            let under = ctx
                .locator
                .face_at(ctx.im, centroid)
                .unwrap_or(patch.faces[0]);
            out.tris.push(vs.map(|h| self.key[h.fix().index()]));
            out.uvs.push(uv);
            out.levels.push(l);
            out.origins.push(ctx.im.face_origin[under as usize]);
        }
        out.vertices = self.vertices;
        Some(out)
    }

    /// Per triangulation face: its level, 0 outside the patch. From the left of every boundary
    /// edge, across anything but the boundary: one more across a ring edge from its right to
    /// its left, one less the other way.
    fn levels(&self, frame: &Frame) -> Option<Vec<u32>> {
        let cdt = &self.cdt;
        let boundary: FxHashSet<(usize, usize)> = (frame.boundary.iter())
            .map(|(a, b)| (self.handle[a].index(), self.handle[b].index()))
            .collect();
        let mut level: Vec<u32> = vec![0; cdt.num_all_faces()];
        let mut stack: Vec<FixedFaceHandle<spade::handles::InnerTag>> = Vec::new();
        for &(a, b) in &frame.boundary {
            let e = cdt.get_edge_from_neighbors(self.handle[&a], self.handle[&b])?;
            let f = e.face().as_inner()?.fix();
            if level[f.index()] == 0 {
                level[f.index()] = 1;
                stack.push(f);
            }
        }
        while let Some(f) = stack.pop() {
            for e in cdt.face(f).adjacent_edges() {
                let [from, to] = e.vertices().map(|v| v.fix().index());
                if boundary.contains(&(from, to)) {
                    continue;
                }
                let g = e.rev().face().as_inner()?.fix();
                let next = if self.ring_edges.contains(&(to, from)) {
                    level[f.index()] + 1
                } else if self.ring_edges.contains(&(from, to)) {
                    level[f.index()].checked_sub(1).filter(|&l| l > 0)?
                } else {
                    level[f.index()]
                };
                if level[g.index()] == 0 {
                    level[g.index()] = next;
                    stack.push(g);
                } else if level[g.index()] != next {
                    return None;
                }
            }
        }
        Some(level)
    }
}
