//! Longest-edge bisection of an imprint's inside faces, driven by the height field's error
//! (step 2 of the [height relief](super)).
//!
//! Each inside face is tested: its corners' heights (zero on a boundary loop) interpolated
//! linearly against `H` at the points of a barycentric lattice whose spacing is at most half
//! a pixel. A face that departs by more than the tolerance is refined along its longest-edge
//! propagation path (LEPP): from the face, step across its longest splittable edge to the
//! neighbour until that edge is also the neighbour's longest (a terminal edge), and bisect
//! it in both faces; then test the face again. Edge lengths grow strictly along the path
//! (ties broken by vertex numbers), so the walk ends. A bisection splits both faces of the
//! edge at the same new vertex, so the mesh stays conforming, and a new face keeps its
//! parent's input face, region flag and UV frame (the new corner's UV is the midpoint in
//! that frame). The 3D position and the normal blend of a new vertex are the midpoints of its
//! edge's, which is exact on the piecewise-linear input: both ends lie on one input face (or
//! one input edge).
//!
//! An edge on a boundary loop (an inside face on one side only) is terminal: it is bisected
//! in both its faces, the outside one too (split in two on its own plane), and its new vertex
//! stays on the surface, since the height is zero all along the loop. So no face is left
//! with a long edge it may not split, and the faces outside the units are only ever cut in
//! two where they meet a refined border.
//!
//! # Preconditions
//! The imprint is edge-manifold (every edge has at most two faces) and every inside face has
//! its UV.

use super::departure::departure;
use super::{Field, HeightError, HeightOptions};
use crate::index::OptIndex;
use crate::mesh::Vec3;
use crate::texture::imprint::Imprint;
use glam::DVec2;
use rustc_hash::FxHashMap;

/// The refined imprint: per vertex its base position, normal blend, height and whether it is
/// pinned to the surface (on a boundary loop); per face its corners and what it inherits.
pub(super) struct Refined {
    pub positions: Vec<Vec3>,
    pub normal: Vec<Vec3>,
    pub height: Vec<f64>,
    pub pinned: Vec<bool>,
    pub triangles: Vec<[u32; 3]>,
    pub face_uv: Vec<Option<[DVec2; 3]>>,
    pub inside: Vec<bool>,
    pub origin: Vec<u32>,
}

/// An undirected edge, lower vertex first.
fn key(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

struct Refiner<'a> {
    out: Refined,
    /// The faces on each edge ([`OptIndex::NONE`] for a missing side).
    edges: FxHashMap<(u32, u32), [OptIndex; 2]>,
    field: &'a dyn Field,
    tolerance: f64,
    min_edge: f64,
    spacing: f64,
    max_faces: usize,
}

/// Refines the inside faces of `im` (with `normal`, the normal blend per vertex) until they
/// follow `field` within the tolerance; see the module docs.
///
/// # Errors
/// [`HeightError::TooManyFaces`].
pub(super) fn refine(
    im: &Imprint,
    normal: Vec<Vec3>,
    field: &dyn Field,
    options: &HeightOptions,
) -> Result<Refined, HeightError> {
    let mut r = Refiner::new(im, normal, field, options);
    let mut queue: Vec<u32> = (0..im.mesh.triangles.len() as u32)
        .filter(|&f| im.inside[f as usize] && im.face_uv[f as usize].is_some())
        .rev()
        .collect();
    // A face whose propagation path ended elsewhere is unchanged: it still needs its split,
    // without a second test.
    let mut known: Option<(u32, [u32; 3])> = None;
    while let Some(f) = queue.pop() {
        let unchanged = known == Some((f, r.out.triangles[f as usize]));
        if !unchanged && !r.needs_split(f) {
            continue;
        }
        if r.out.triangles.len() + 4 > r.max_faces {
            return Err(HeightError::TooManyFaces {
                tolerance: options.tolerance,
                limit: options.max_faces,
            });
        }
        let before = r.out.triangles.len() as u32;
        let corners = r.out.triangles[f as usize];
        r.split_along_path(f);
        known = Some((f, corners));
        queue.extend(before..r.out.triangles.len() as u32);
        queue.push(f);
    }
    Ok(r.out)
}

/// The faces on each edge of `triangles` (the second [`OptIndex::NONE`] on a border edge).
fn edge_faces(triangles: &[[u32; 3]]) -> FxHashMap<(u32, u32), [OptIndex; 2]> {
    let mut edges: FxHashMap<(u32, u32), [OptIndex; 2]> = FxHashMap::default();
    for (f, t) in triangles.iter().enumerate() {
        for k in 0..3 {
            let e = edges
                .entry(key(t[k], t[(k + 1) % 3]))
                .or_insert([OptIndex::NONE; 2]);
            let slot = usize::from(e[0].is_some());
            e[slot] = OptIndex::some(f as u32);
        }
    }
    edges
}

impl<'a> Refiner<'a> {
    /// The refiner of `im`'s inside faces, every vertex's height sampled (zero on a boundary
    /// loop and where no inside face gives it a UV).
    fn new(
        im: &Imprint,
        normal: Vec<Vec3>,
        field: &'a dyn Field,
        options: &HeightOptions,
    ) -> Refiner<'a> {
        let nv = im.mesh.positions.len();
        let mut pinned = vec![false; nv];
        for lp in &im.boundary_loops {
            for &v in lp {
                pinned[v as usize] = true;
            }
        }
        let mut uv: Vec<Option<DVec2>> = vec![None; nv];
        for (f, t) in im.mesh.triangles.iter().enumerate() {
            if let (true, Some(c)) = (im.inside[f], im.face_uv[f]) {
                for k in 0..3 {
                    uv[t[k] as usize].get_or_insert(c[k]);
                }
            }
        }
        let height: Vec<f64> = (0..nv)
            .map(|v| match uv[v] {
                Some(p) if !pinned[v] => field.height(p),
                _ => 0.0,
            })
            .collect();
        let pixel = if field.pixel().is_finite() {
            field.pixel()
        } else {
            1.0
        };
        Refiner {
            out: Refined {
                positions: im.mesh.positions.clone(),
                normal,
                height,
                pinned,
                triangles: im.mesh.triangles.clone(),
                face_uv: im.face_uv.clone(),
                inside: im.inside.clone(),
                origin: im.face_origin.clone(),
            },
            edges: edge_faces(&im.mesh.triangles),
            field,
            tolerance: options.tolerance,
            min_edge: options.min_edge_pixels * pixel,
            spacing: 0.5 * pixel,
            max_faces: options.max_faces,
        }
    }
}

impl Refiner<'_> {
    /// The UV of face `f`'s corners.
    fn uv(&self, f: u32) -> [DVec2; 3] {
        self.out.face_uv[f as usize].unwrap_or([DVec2::ZERO; 3])
    }

    /// Whether face `f` departs from the field by more than the tolerance and may be split.
    fn needs_split(&self, f: u32) -> bool {
        if !self.out.inside[f as usize] || self.out.face_uv[f as usize].is_none() {
            return false;
        }
        let uv = self.uv(f);
        let longest = (0..3)
            .map(|k| uv[k].distance(uv[(k + 1) % 3]))
            .fold(0.0, f64::max);
        if longest.is_nan() || longest <= self.min_edge {
            return false;
        }
        let t = self.out.triangles[f as usize];
        let z = t.map(|v| self.out.height[v as usize]);
        departure(self.field, uv, z, self.spacing, self.tolerance).unwrap_or(true)
    }

    /// The length of edge `(a, b)` in 3D, with the edge as a tie-breaker.
    fn rank(&self, a: u32, b: u32) -> (f64, (u32, u32)) {
        let p = &self.out.positions;
        (p[a as usize].distance(p[b as usize]), key(a, b))
    }

    /// The longest edge of `f`, and the face on its other side, if any.
    fn longest(&self, f: u32) -> ((u32, u32), Option<u32>) {
        let t = self.out.triangles[f as usize];
        let (_, edge) = (0..3)
            .map(|k| self.rank(t[k], t[(k + 1) % 3]))
            .max_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)))
            .unwrap_or((0.0, key(t[0], t[1])));
        let other = self.edges.get(&edge).and_then(|faces| {
            let g = if faces[0].get() == Some(f) {
                faces[1]
            } else {
                faces[0]
            };
            g.get()
        });
        (edge, other)
    }

    /// Bisects the terminal edge of `f`'s longest-edge propagation path: the first edge on it
    /// that is the longest of the inside faces on both its sides, or that has an inside face
    /// on one side only.
    fn split_along_path(&mut self, f: u32) {
        let mut at = f;
        loop {
            let (edge, other) = self.longest(at);
            match other {
                Some(o) if self.out.inside[o as usize] => {
                    if self.longest(o).0 == edge {
                        self.bisect(edge, &[at, o], false);
                        return;
                    }
                    at = o;
                }
                Some(o) => {
                    self.bisect(edge, &[at, o], true);
                    return;
                }
                None => {
                    self.bisect(edge, &[at], true);
                    return;
                }
            }
        }
    }

    /// A new vertex at the midpoint of `from`, its UV `uv`; on a boundary loop (`pinned`) it
    /// stays on the surface.
    fn vertex(&mut self, from: [u32; 2], uv: DVec2, pinned: bool) -> u32 {
        let mid = |v: &[Vec3]| (v[from[0] as usize] + v[from[1] as usize]) * 0.5;
        let position = mid(&self.out.positions);
        let normal = mid(&self.out.normal);
        let height = if pinned { 0.0 } else { self.field.height(uv) };
        let o = &mut self.out;
        o.positions.push(position);
        o.normal.push(normal);
        o.height.push(height);
        o.pinned.push(pinned);
        (o.positions.len() - 1) as u32
    }

    /// Replaces face `f` by `corners` with `uv`, or adds it as a new face like `f`.
    fn set_face(
        &mut self,
        f: Option<u32>,
        like: u32,
        corners: [u32; 3],
        uv: Option<[DVec2; 3]>,
    ) -> u32 {
        let o = &mut self.out;
        match f {
            Some(f) => {
                o.triangles[f as usize] = corners;
                o.face_uv[f as usize] = uv;
                f
            }
            None => {
                o.triangles.push(corners);
                o.face_uv.push(uv);
                o.inside.push(o.inside[like as usize]);
                o.origin.push(o.origin[like as usize]);
                (o.triangles.len() - 1) as u32
            }
        }
    }

    /// Moves edge `e`'s entry for face `from` (none: a free side) to face `to`, or adds it.
    fn relink(&mut self, e: (u32, u32), from: Option<u32>, to: u32) {
        let faces = self.edges.entry(e).or_insert([OptIndex::NONE; 2]);
        let to = OptIndex::some(to);
        if let Some(slot) = faces.iter().position(|&g| g.get() == from) {
            faces[slot] = to;
        } else if let Some(slot) = faces.iter().position(|g| g.is_none()) {
            faces[slot] = to;
        }
    }

    /// Splits edge `(a, b)` at its midpoint in `faces`, the faces on it; a `border` edge (an
    /// inside face on one side only) gets a vertex that stays on the surface.
    fn bisect(&mut self, (a, b): (u32, u32), faces: &[u32], border: bool) {
        let mut m = None;
        self.edges.remove(&(a, b));
        for &g in faces {
            let t = self.out.triangles[g as usize];
            let Some(k) = (0..3).find(|&k| key(t[k], t[(k + 1) % 3]) == (a, b)) else {
                continue;
            };
            let (x, y, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            let uv = self.out.face_uv[g as usize];
            let turn = |q: [DVec2; 3]| (q[k], q[(k + 1) % 3], q[(k + 2) % 3]);
            let um = uv.map(|q| {
                let (ux, uy, _) = turn(q);
                (ux + uy) * 0.5
            });
            let v = match m {
                Some(v) => v,
                None => {
                    let v = self.vertex([x, y], um.unwrap_or(DVec2::ZERO), border);
                    m = Some(v);
                    v
                }
            };
            let (first, second) = match (uv, um) {
                (Some(q), Some(um)) => {
                    let (ux, uy, uc) = turn(q);
                    (Some([ux, um, uc]), Some([um, uy, uc]))
                }
                _ => (None, None),
            };
            self.set_face(Some(g), g, [x, v, c], first);
            let h = self.set_face(None, g, [v, y, c], second);
            self.relink(key(y, c), Some(g), h);
            self.relink(key(x, v), None, g);
            self.relink(key(v, y), None, h);
            self.relink(key(v, c), None, g);
            self.relink(key(v, c), None, h);
        }
    }
}
