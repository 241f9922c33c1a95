//! Edge collapses that undo the refinement where the image does not need it (step 3 of the
//! [height relief](super)).
//!
//! Longest-edge bisection refines along propagation paths, so it splits faces that the image
//! alone would leave whole (a neighbour's longest edge, the grading around a steep rim, the
//! nearly flat top of a dot). This pass takes them back by half-edge collapses `v → w` that
//! keep every test the refinement made true.
//!
//! # Method
//! A vertex `v` may go when it is off every boundary loop and every face around it is inside,
//! on one input face (so the faces that replace its star lie on the same plane of the input,
//! and the base surface does not move), with one UV for `v` (no seam runs through its star).
//! It is collapsed into a neighbour `w`, shortest edge first, when every face of the new star:
//! 1. keeps its orientation in UV and is no worse a sliver than the worst face of the old star
//!    or [`MIN_QUALITY`] (quality `4√3·area / Σ side²`, 1 for an equilateral face);
//! 2. departs from the image's height by at most the tolerance on the same barycentric lattice
//!    as the refinement's test (at most half a pixel apart);
//! 3. turns by less than 90° from the face it replaces once both are displaced, so no face
//!    flips on the raised surface;
//!
//! and the link condition holds (the only vertices adjacent to both `v` and `w` are the two
//! opposite the edge), so the mesh stays a closed 2-manifold. The tests are made in that
//! order over the whole new star, the costly height test last. Passes over the vertices, each
//! sorted by its shortest edge, repeat until one removes fewer than 1% of the vertices it
//! tried, or after [`MAX_PASSES`]; a pass after the first tries only the vertices whose star
//! a collapse changed (the others would fail as they did).
//!
//! Faces outside the units, boundary loops and their vertices are never touched: a collapse
//! only rewrites faces of an interior vertex's star, which are all inside. The compaction at
//! the end drops the removed faces and vertices and keeps every other face's corners (by
//! position) and order.
//!
//! # References
//! H. Hoppe, "Progressive meshes", SIGGRAPH 1996 (edge collapses, the link condition as in
//! T. Dey, H. Edelsbrunner, S. Guha, D. Nekhayev, "Topology preserving edge contraction",
//! 1999); M. Garland, P. Heckbert, "Surface simplification using quadric error metrics",
//! SIGGRAPH 1997 (greedy collapses; here with a direct bound on the height error instead of a
//! quadric, as in Garland and Heckbert's terrain work cited by the [height relief](super)).
//!
//! # Complexity
//! A collapse test costs the samples of the new star's faces, each capped at
//! [`MAX_SAMPLES_PER_SIDE`](super::MAX_SAMPLES_PER_SIDE)² (a larger face is refused); a pass sorts and tests every
//! candidate once. Memory: one face list per vertex.

use super::Field;
use super::departure::departure;
use super::refine::Refined;
use crate::index::OptIndex;
use crate::mesh::Vec3;
use glam::DVec2;

/// The sliver bound every new face must meet, unless the star it replaces already had a worse
/// face (quality `4√3·area / Σ side²`).
pub const MIN_QUALITY: f64 = 0.2;

/// The most passes over the vertices.
pub const MAX_PASSES: usize = 6;

/// The triangle quality `4√3·area / Σ side²` of the UV triangle `t` (signed by its
/// orientation).
fn quality(t: [DVec2; 3]) -> f64 {
    let twice_area = (t[1] - t[0]).perp_dot(t[2] - t[0]);
    let sides =
        t[0].distance_squared(t[1]) + t[1].distance_squared(t[2]) + t[2].distance_squared(t[0]);
    if sides > 0.0 {
        2.0 * 3f64.sqrt() * twice_area / sides
    } else {
        0.0
    }
}

struct Simplifier<'a> {
    out: Refined,
    /// Per vertex, the faces around it (live ones; dead faces are removed as they die).
    star: Vec<Vec<u32>>,
    dead: Vec<bool>,
    removed: Vec<bool>,
    /// Per vertex, whether its star changed since it was last tried.
    changed: Vec<bool>,
    field: &'a dyn Field,
    tolerance: f64,
    spacing: f64,
}

/// Collapses the inside faces of `refined` back where the field allows; see the module docs.
pub(super) fn simplify(refined: Refined, field: &dyn Field, tolerance: f64) -> Refined {
    let nv = refined.positions.len();
    let mut star = vec![Vec::new(); nv];
    for (f, t) in refined.triangles.iter().enumerate() {
        for &v in t {
            star[v as usize].push(f as u32);
        }
    }
    let pixel = if field.pixel().is_finite() {
        field.pixel()
    } else {
        1.0
    };
    let mut s = Simplifier {
        changed: vec![true; nv],
        dead: vec![false; refined.triangles.len()],
        removed: vec![false; nv],
        out: refined,
        star,
        field,
        tolerance,
        spacing: 0.5 * pixel,
    };
    for _ in 0..MAX_PASSES {
        // A vertex whose star has not changed since it last failed would fail again.
        let mut order: Vec<(f64, u32)> = (0..nv as u32)
            .filter(|&v| s.changed[v as usize] && s.movable(v).is_some())
            .map(|v| (s.shortest(v), v))
            .collect();
        for &(_, v) in &order {
            s.changed[v as usize] = false;
        }
        order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let tried = order.len();
        let mut done = 0;
        for (_, v) in order {
            if s.try_collapse(v) {
                done += 1;
            }
        }
        if done * 100 < tried.max(1) {
            break;
        }
    }
    s.compact()
}

impl Simplifier<'_> {
    /// The UV of `v` in face `f`.
    fn uv_in(&self, f: u32, v: u32) -> Option<DVec2> {
        let t = self.out.triangles[f as usize];
        let k = t.iter().position(|&x| x == v)?;
        self.out.face_uv[f as usize].map(|q| q[k])
    }

    /// `v`'s one UV if it may be removed: off the boundary loops, its star inside, on one
    /// input face and in one UV frame.
    fn movable(&self, v: u32) -> Option<DVec2> {
        if self.removed[v as usize] || self.out.pinned[v as usize] {
            return None;
        }
        let star = &self.star[v as usize];
        let first = *star.first()?;
        let origin = self.out.origin[first as usize];
        let uv = self.uv_in(first, v)?;
        for &f in star {
            let same = self.out.inside[f as usize]
                && self.out.origin[f as usize] == origin
                && self.uv_in(f, v) == Some(uv);
            if !same {
                return None;
            }
        }
        Some(uv)
    }

    /// The shortest UV edge at `v`.
    fn shortest(&self, v: u32) -> f64 {
        let Some(uv) = self.movable(v) else {
            return f64::INFINITY;
        };
        self.neighbours(v)
            .iter()
            .filter_map(|&(_, w_uv)| Some(uv.distance(w_uv?)))
            .fold(f64::INFINITY, f64::min)
    }

    /// `v`'s neighbours with their UV as `v`'s star sees them.
    fn neighbours(&self, v: u32) -> Vec<(u32, Option<DVec2>)> {
        let mut out: Vec<(u32, Option<DVec2>)> = Vec::new();
        for &f in &self.star[v as usize] {
            for &w in &self.out.triangles[f as usize] {
                if w != v && !out.iter().any(|&(x, _)| x == w) {
                    out.push((w, self.uv_in(f, w)));
                }
            }
        }
        out
    }

    /// The displaced position of vertex `v`.
    fn displaced(&self, v: u32) -> Vec3 {
        let o = &self.out;
        let v = v as usize;
        o.positions[v] + o.height[v] * o.normal[v].normalize_or_zero()
    }

    /// The displaced normal (unnormalised) of a face with corners `t`.
    fn displaced_normal(&self, t: [u32; 3]) -> Vec3 {
        let p = t.map(|v| self.displaced(v));
        (p[1] - p[0]).cross(p[2] - p[0])
    }

    /// Collapses `v` into its nearest neighbour that passes every test; whether it did.
    fn try_collapse(&mut self, v: u32) -> bool {
        let Some(v_uv) = self.movable(v) else {
            return false;
        };
        let mut candidates: Vec<(f64, u32, DVec2)> = self
            .neighbours(v)
            .into_iter()
            .filter_map(|(w, uv)| uv.map(|uv| (uv.distance(v_uv), w, uv)))
            .collect();
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (_, w, w_uv) in candidates {
            if self.collapsible(v, w, w_uv) {
                self.collapse(v, w, w_uv);
                return true;
            }
        }
        false
    }

    /// Whether `v → w` keeps the mesh manifold and passes the tests of the module docs.
    fn collapsible(&self, v: u32, w: u32, w_uv: DVec2) -> bool {
        let star = &self.star[v as usize];
        let shared: Vec<u32> = star
            .iter()
            .copied()
            .filter(|&f| self.out.triangles[f as usize].contains(&w))
            .collect();
        if shared.len() != 2 {
            return false;
        }
        // The link condition: the common neighbours of v and w are the two opposite vertices.
        let opposite: Vec<u32> = shared
            .iter()
            .flat_map(|&f| self.out.triangles[f as usize])
            .filter(|&x| x != v && x != w)
            .collect();
        let around_w: Vec<u32> = self.star[w as usize]
            .iter()
            .flat_map(|&f| self.out.triangles[f as usize])
            .collect();
        for (x, _) in self.neighbours(v) {
            if x != w && !opposite.contains(&x) && around_w.contains(&x) {
                return false;
            }
        }
        // The edge between the opposite vertices is in both links when `v` has three faces
        // and `w` already has a face on them: the collapse would repeat that face.
        if star.len() == 3
            && self.star[w as usize].iter().any(|&g| {
                !shared.contains(&g)
                    && opposite
                        .iter()
                        .all(|x| self.out.triangles[g as usize].contains(x))
            })
        {
            return false;
        }
        let worst = star
            .iter()
            .filter_map(|&f| self.out.face_uv[f as usize].map(quality))
            .fold(f64::INFINITY, f64::min);
        let floor = MIN_QUALITY.min(worst);
        // The new faces, each with its UV, checked for shape and turn first: the height test
        // is the costly one.
        let mut new_faces: Vec<([u32; 3], [DVec2; 3])> = Vec::with_capacity(star.len());
        for &f in star {
            if shared.contains(&f) {
                continue;
            }
            let t = self.out.triangles[f as usize];
            let Some(mut uv) = self.out.face_uv[f as usize] else {
                return false;
            };
            let Some(k) = t.iter().position(|&x| x == v) else {
                return false;
            };
            let mut moved = t;
            moved[k] = w;
            uv[k] = w_uv;
            if quality(uv) < floor
                || self.displaced_normal(moved).dot(self.displaced_normal(t)) <= 0.0
            {
                return false;
            }
            new_faces.push((moved, uv));
        }
        new_faces.iter().all(|&(moved, uv)| {
            let z = moved.map(|x| self.out.height[x as usize]);
            departure(self.field, uv, z, self.spacing, self.tolerance) == Some(false)
        })
    }

    /// Collapses `v` into `w` (the tests passed).
    fn collapse(&mut self, v: u32, w: u32, w_uv: DVec2) {
        let star = std::mem::take(&mut self.star[v as usize]);
        for &f in &star {
            let t = self.out.triangles[f as usize];
            if t.contains(&w) {
                self.dead[f as usize] = true;
                for x in t {
                    if x != v {
                        self.star[x as usize].retain(|&g| g != f);
                    }
                }
                continue;
            }
            if let Some(k) = t.iter().position(|&x| x == v) {
                self.out.triangles[f as usize][k] = w;
                if let Some(q) = self.out.face_uv[f as usize].as_mut() {
                    q[k] = w_uv;
                }
                self.star[w as usize].push(f);
            }
        }
        self.removed[v as usize] = true;
        for &f in &self.star[w as usize] {
            for x in self.out.triangles[f as usize] {
                self.changed[x as usize] = true;
            }
        }
    }

    /// The mesh without the removed faces and vertices, in their order.
    fn compact(self) -> Refined {
        let Simplifier {
            out, dead, removed, ..
        } = self;
        let mut index = vec![OptIndex::NONE; out.positions.len()];
        let mut kept = 0u32;
        for (v, slot) in index.iter_mut().enumerate() {
            if !removed[v] {
                *slot = OptIndex::some(kept);
                kept += 1;
            }
        }
        // A live face's corners are never removed (a collapse rewires or kills every face of
        // the vertex it removes); the check keeps every table aligned all the same.
        let live: Vec<bool> = (dead.iter().zip(&out.triangles))
            .map(|(&d, t)| !d && t.iter().all(|&v| !removed[v as usize]))
            .collect();
        debug_assert_eq!(
            live.iter().filter(|&&l| l).count(),
            dead.iter().filter(|&&d| !d).count(),
            "a live face lost a corner"
        );
        let present: Vec<bool> = removed.iter().map(|r| !r).collect();
        let triangles: Vec<[u32; 3]> = retain(out.triangles, &live)
            .into_iter()
            .filter_map(|t| {
                let [a, b, c] = t.map(|v| index[v as usize].get());
                Some([a?, b?, c?])
            })
            .collect();
        Refined {
            positions: retain(out.positions, &present),
            normal: retain(out.normal, &present),
            height: retain(out.height, &present),
            pinned: retain(out.pinned, &present),
            triangles,
            face_uv: retain(out.face_uv, &live),
            inside: retain(out.inside, &live),
            origin: retain(out.origin, &live),
        }
    }
}

/// The items of `list` whose flag in `keep` is set, in order.
fn retain<T>(list: Vec<T>, keep: &[bool]) -> Vec<T> {
    list.into_iter()
        .zip(keep)
        .filter_map(|(x, &k)| k.then_some(x))
        .collect()
}
