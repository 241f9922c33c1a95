//! One closed cutter per connected union of units: the patch pushed out and pushed in.
//!
//! Notation: `p` a patch vertex on the surface, `n` its blended unit normal (outward), `m` the
//! margin, `D` the cutter's depth (the largest wall thickness under the patch plus `m`). The
//! outer cap is `p + m·n` with the patch's winding, the inner cap `p − D·n` with the winding
//! reversed, and every patch boundary edge `(a, b)` (inside on its left) gets the wall quad
//! `(b⁺, a⁺, a⁻)`, `(b⁺, a⁻, b⁻)`, which pairs each of its edges with the opposite direction of
//! its neighbour: the cutter is closed and oriented by construction.

use crate::mesh::bvh::Bvh;
use crate::mesh::{Mesh, Vec3};

/// The distances along a ray at which it crosses `mesh`, beyond `t_min`, sorted.
pub(super) fn ray_hits(mesh: &Mesh, bvh: &Bvh, origin: Vec3, dir: Vec3, t_min: f64) -> Vec<f64> {
    let t_max = f64::INFINITY;
    let mut hits = Vec::new();
    bvh.for_each_on_ray(origin, dir, t_max, |f| {
        let [a, b, c] = mesh.corners(f as usize);
        if let Some(t) = ray_triangle(origin, dir, a, b, c)
            && t > t_min
        {
            hits.push(t);
        }
    });
    hits.sort_by(f64::total_cmp);
    // A ray through a shared edge or vertex meets every face there at the same distance.
    hits.dedup_by(|x, y| (*x - *y).abs() <= t_min);
    hits
}

/// The distance `t ≥ 0` at which `origin + t·dir` meets the triangle `abc` (its closed
/// interior), by the Möller–Trumbore test; `None` when it misses or runs parallel.
fn ray_triangle(origin: Vec3, dir: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<f64> {
    let (e1, e2) = (b - a, c - a);
    let p = dir.cross(e2);
    let det = e1.dot(p);
    let scale = e1.length() * e2.length() * dir.length();
    if det.abs() <= 1e-14 * scale {
        return None;
    }
    let inv = 1.0 / det;
    let s = origin - a;
    let u = s.dot(p) * inv;
    let q = s.cross(e1);
    let v = dir.dot(q) * inv;
    const SLACK: f64 = 1e-12;
    if u < -SLACK || v < -SLACK || u + v > 1.0 + SLACK {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t >= 0.0).then_some(t)
}

/// A patch to turn into a cutter: its faces (triangles of the imprinted mesh), its boundary
/// loops, the imprinted positions, and the unit direction the cutter runs along at each
/// imprinted vertex.
pub(super) struct Patch<'a> {
    pub positions: &'a [Vec3],
    pub direction: &'a dyn Fn(u32) -> Vec3,
    pub faces: Vec<[u32; 3]>,
    pub loops: Vec<&'a [u32]>,
}

/// The cutter of `patch` with outer offset `margin` and depth `depth`.
pub(super) fn build(patch: &Patch, margin: f64, depth: f64) -> Mesh {
    let mut local = rustc_hash::FxHashMap::<u32, u32>::default();
    let mut order = Vec::new();
    for t in &patch.faces {
        for &v in t {
            local.entry(v).or_insert_with(|| {
                order.push(v);
                order.len() as u32 - 1
            });
        }
    }
    let k = order.len() as u32;
    let mut positions = Vec::with_capacity(2 * order.len());
    for &v in &order {
        let (p, n) = (patch.positions[v as usize], (patch.direction)(v));
        positions.push(p + margin * n);
    }
    for &v in &order {
        let (p, n) = (patch.positions[v as usize], (patch.direction)(v));
        positions.push(p - depth * n);
    }
    let outer = |v: u32| local[&v];
    let inner = |v: u32| local[&v] + k;
    let mut triangles = Vec::with_capacity(2 * patch.faces.len());
    for t in &patch.faces {
        triangles.push(t.map(outer));
        triangles.push([inner(t[0]), inner(t[2]), inner(t[1])]);
    }
    for lp in &patch.loops {
        for i in 0..lp.len() {
            let (a, b) = (lp[i], lp[(i + 1) % lp.len()]);
            triangles.push([outer(b), outer(a), inner(a)]);
            triangles.push([outer(b), inner(a), inner(b)]);
        }
    }
    Mesh::new(positions, triangles)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives;

    #[test]
    fn a_ray_through_a_cube_meets_it_twice_even_through_a_shared_edge() {
        let cube = primitives::cube(2.0);
        let bvh = Bvh::new(&cube);
        let o = Vec3::new(0.7, 0.6, -1.0);
        let hits = ray_hits(&cube, &bvh, o, Vec3::Z, 1e-9);
        assert_eq!(hits.len(), 2, "{hits:?}");
        assert!((hits[0] - 1.0).abs() < 1e-12 && (hits[1] - 3.0).abs() < 1e-12);
        // Along the bottom face's diagonal, shared by its two triangles.
        let hits = ray_hits(&cube, &bvh, Vec3::new(1.0, 1.0, -1.0), Vec3::Z, 1e-9);
        assert_eq!(hits.len(), 2, "{hits:?}");
        // A ray that misses.
        assert!(ray_hits(&cube, &bvh, Vec3::new(3.0, 1.0, -1.0), Vec3::Z, 1e-9).is_empty());
    }

    #[test]
    fn a_square_patch_makes_a_closed_box() {
        let positions = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        let lp = [0u32, 1, 2, 3];
        let patch = Patch {
            positions: &positions,
            direction: &|_| Vec3::Z,
            faces: vec![[0, 1, 2], [0, 2, 3]],
            loops: vec![&lp],
        };
        let cutter = build(&patch, 0.1, 0.5);
        let report = crate::mesh::validate::validate(&cutter, &Default::default());
        assert!(report.is_strictly_clean(), "{:?}", report.errors());
        assert!((cutter.signed_volume() - 0.6).abs() < 1e-12);
    }
}
