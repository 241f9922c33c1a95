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
//! Splittable edges are those with an inside face on both sides; the boundary loops, where
//! the height is zero, are never split, so the faces outside the units are never touched.
//!
//! # Preconditions
//! The imprint is edge-manifold (every edge has at most two faces) and every inside face has
//! its UV.

use super::{HeightError, HeightField, HeightOptions, MAX_SAMPLES_PER_SIDE};
use crate::mesh::Vec3;
use crate::texture::imprint::Imprint;
use glam::DVec2;
use rustc_hash::FxHashMap;

/// No face: the second side of an edge with one face.
const NO_FACE: u32 = u32::MAX;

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
    /// The inside faces on each edge of an inside face.
    edges: FxHashMap<(u32, u32), [u32; 2]>,
    field: &'a HeightField<'a>,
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
    field: &HeightField,
    options: &HeightOptions,
) -> Result<Refined, HeightError> {
    let nv = im.mesh.positions.len();
    let mut pinned = vec![false; nv];
    for lp in &im.boundary_loops {
        for &v in lp {
            pinned[v as usize] = true;
        }
    }
    let mut uv: Vec<Option<DVec2>> = vec![None; nv];
    let mut edges: FxHashMap<(u32, u32), [u32; 2]> = FxHashMap::default();
    for (f, t) in im.mesh.triangles.iter().enumerate() {
        let (true, Some(c)) = (im.inside[f], im.face_uv[f]) else {
            continue;
        };
        for k in 0..3 {
            uv[t[k] as usize].get_or_insert(c[k]);
            let e = edges
                .entry(key(t[k], t[(k + 1) % 3]))
                .or_insert([NO_FACE; 2]);
            let slot = usize::from(e[0] != NO_FACE);
            e[slot] = f as u32;
        }
    }
    let height: Vec<f64> = (0..nv)
        .map(|v| match uv[v] {
            Some(p) if !pinned[v] => field.height(p),
            _ => 0.0,
        })
        .collect();
    let pixel = if field.pixel.is_finite() {
        field.pixel
    } else {
        1.0
    };
    let mut r = Refiner {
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
        edges,
        field,
        tolerance: options.tolerance,
        min_edge: options.min_edge_pixels * pixel,
        spacing: 0.5 * pixel,
        max_faces: options.max_faces,
    };
    let mut queue: Vec<u32> = (0..im.mesh.triangles.len() as u32)
        .filter(|&f| im.inside[f as usize] && im.face_uv[f as usize].is_some())
        .rev()
        .collect();
    while let Some(f) = queue.pop() {
        if !r.needs_split(f) {
            continue;
        }
        if r.out.triangles.len() + 4 > r.max_faces {
            return Err(HeightError::TooManyFaces {
                tolerance: options.tolerance,
                limit: options.max_faces,
            });
        }
        let before = r.out.triangles.len() as u32;
        r.split_along_path(f);
        queue.push(f);
        queue.extend(before..r.out.triangles.len() as u32);
    }
    Ok(r.out)
}

impl Refiner<'_> {
    /// The UV of face `f`'s corners.
    fn uv(&self, f: u32) -> [DVec2; 3] {
        self.out.face_uv[f as usize].unwrap_or([DVec2::ZERO; 3])
    }

    /// Whether face `f` departs from the field by more than the tolerance and may be split.
    fn needs_split(&self, f: u32) -> bool {
        let uv = self.uv(f);
        let longest = (0..3)
            .map(|k| uv[k].distance(uv[(k + 1) % 3]))
            .fold(0.0, f64::max);
        if !(longest > self.min_edge) {
            return false;
        }
        let n = (longest / self.spacing).ceil().max(2.0);
        if n > MAX_SAMPLES_PER_SIDE as f64 {
            return true;
        }
        let n = n as usize;
        let t = self.out.triangles[f as usize];
        let z = t.map(|v| self.out.height[v as usize]);
        for i in 0..=n {
            for j in 0..=n - i {
                let (a, b) = (i as f64 / n as f64, j as f64 / n as f64);
                let c = 1.0 - a - b;
                let p = uv[0] * a + uv[1] * b + uv[2] * c;
                let linear = z[0] * a + z[1] * b + z[2] * c;
                if (self.field.height(p) - linear).abs() > self.tolerance {
                    return true;
                }
            }
        }
        false
    }

    /// The length of edge `(a, b)` in 3D, with the edge as a tie-breaker.
    fn rank(&self, a: u32, b: u32) -> (f64, (u32, u32)) {
        let p = &self.out.positions;
        (p[a as usize].distance(p[b as usize]), key(a, b))
    }

    /// The longest edge of `f` with an inside face on its other side, and that face.
    fn longest_splittable(&self, f: u32) -> Option<((u32, u32), u32)> {
        let t = self.out.triangles[f as usize];
        (0..3)
            .filter_map(|k| {
                let e = key(t[k], t[(k + 1) % 3]);
                let faces = self.edges.get(&e)?;
                let other = if faces[0] == f { faces[1] } else { faces[0] };
                (other != NO_FACE).then_some((e, other))
            })
            .max_by(|x, y| {
                let (rx, ry) = (self.rank(x.0.0, x.0.1), self.rank(y.0.0, y.0.1));
                rx.0.total_cmp(&ry.0).then(rx.1.cmp(&ry.1))
            })
    }

    /// Bisects the terminal edge of `f`'s longest-edge propagation path, or puts a vertex at
    /// `f`'s centroid when none of its edges may be split.
    fn split_along_path(&mut self, f: u32) {
        let mut at = f;
        loop {
            let Some((edge, other)) = self.longest_splittable(at) else {
                self.split_centroid(at);
                return;
            };
            match self.longest_splittable(other) {
                Some((e, _)) if e == edge => {
                    self.bisect(edge, [at, other]);
                    return;
                }
                _ => at = other,
            }
        }
    }

    /// A new vertex: the blend of vertices `from` with `weights`, its UV `uv`.
    fn vertex(&mut self, from: &[u32], uv: DVec2) -> u32 {
        let w = 1.0 / from.len() as f64;
        let sum = |v: &[Vec3]| from.iter().map(|&i| v[i as usize]).sum::<Vec3>() * w;
        let position = sum(&self.out.positions);
        let normal = sum(&self.out.normal);
        let o = &mut self.out;
        o.positions.push(position);
        o.normal.push(normal);
        o.height.push(self.field.height(uv));
        o.pinned.push(false);
        (o.positions.len() - 1) as u32
    }

    /// Replaces face `f` by `corners` with `uv`, or adds it as a new face like `f`.
    fn set_face(&mut self, f: Option<u32>, like: u32, corners: [u32; 3], uv: [DVec2; 3]) -> u32 {
        let o = &mut self.out;
        match f {
            Some(f) => {
                o.triangles[f as usize] = corners;
                o.face_uv[f as usize] = Some(uv);
                f
            }
            None => {
                o.triangles.push(corners);
                o.face_uv.push(Some(uv));
                o.inside.push(true);
                o.origin.push(o.origin[like as usize]);
                (o.triangles.len() - 1) as u32
            }
        }
    }

    /// Moves edge `e`'s entry for face `from` to face `to`, or adds it.
    fn relink(&mut self, e: (u32, u32), from: u32, to: u32) {
        let faces = self.edges.entry(e).or_insert([NO_FACE; 2]);
        if let Some(slot) = faces.iter().position(|&g| g == from) {
            faces[slot] = to;
        } else if let Some(slot) = faces.iter().position(|&g| g == NO_FACE) {
            faces[slot] = to;
        }
    }

    /// Splits edge `(a, b)` at its midpoint in both its faces.
    fn bisect(&mut self, (a, b): (u32, u32), faces: [u32; 2]) {
        let mut m = None;
        self.edges.remove(&(a, b));
        for g in faces {
            let t = self.out.triangles[g as usize];
            let uv = self.uv(g);
            let Some(k) = (0..3).find(|&k| key(t[k], t[(k + 1) % 3]) == (a, b)) else {
                continue;
            };
            let (x, y, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            let (ux, uy, uc) = (uv[k], uv[(k + 1) % 3], uv[(k + 2) % 3]);
            let um = (ux + uy) * 0.5;
            let v = *m.get_or_insert_with(|| self.vertex(&[x, y], um));
            self.set_face(Some(g), g, [x, v, c], [ux, um, uc]);
            let h = self.set_face(None, g, [v, y, c], [um, uy, uc]);
            self.relink(key(y, c), g, h);
            self.relink(key(x, v), NO_FACE, g);
            self.relink(key(v, y), NO_FACE, h);
            self.relink(key(v, c), NO_FACE, g);
            self.relink(key(v, c), NO_FACE, h);
        }
    }

    /// Splits face `f` into three at its centroid.
    fn split_centroid(&mut self, f: u32) {
        let [a, b, c] = self.out.triangles[f as usize];
        let [ua, ub, uc] = self.uv(f);
        let um = (ua + ub + uc) / 3.0;
        let m = self.vertex(&[a, b, c], um);
        self.set_face(Some(f), f, [a, b, m], [ua, ub, um]);
        let g = self.set_face(None, f, [b, c, m], [ub, uc, um]);
        let h = self.set_face(None, f, [c, a, m], [uc, ua, um]);
        self.relink(key(b, c), f, g);
        self.relink(key(c, a), f, h);
        for (e, x, y) in [(key(a, m), f, h), (key(b, m), f, g), (key(c, m), g, h)] {
            self.relink(e, NO_FACE, x);
            self.relink(e, NO_FACE, y);
        }
    }
}
