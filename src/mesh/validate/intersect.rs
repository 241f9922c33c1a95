//! Exact triangle–triangle intersection tests, and the mesh's self-intersections.
//!
//! Every decision is the sign of an orientation determinant (`orient3d`, or `orient2d` in a
//! coordinate plane for coplanar cases), evaluated exactly by Shewchuk's adaptive predicates
//! (the `robust` crate). Triangles are closed sets: touching counts as intersecting.
//!
//! # Notation
//!
//! `o3(a, b, c, d)` is the sign of the orientation of `d` against the plane through `a, b, c`;
//! `o2` the same in two dimensions. `T1 = (a, b, c)` and `T2` are the two triangles. "Coplanar"
//! means all six corners lie in one plane.
//!
//! # The cases
//!
//! - **No shared vertex.** Reject when one triangle lies strictly on one side of the other's
//!   plane. Otherwise, if the triangles are not coplanar, their intersection is a segment of the
//!   line where the planes meet whose ends lie on the boundary of one of them, so they meet iff
//!   some side of one meets the other (six segment–triangle tests). Coplanar triangles are
//!   projected to the coordinate plane where they are not degenerate (an affine bijection of
//!   their plane, which keeps every orientation sign up to one global flip) and tested in 2D.
//! - **One shared vertex `a`**, `T1 = (a, b, c)`, `T2 = (a, d, e)`. Not coplanar: the
//!   intersection lies on the line where the planes meet, which passes through `a`; it is more
//!   than `a` iff side `bc` meets `T2` or side `de` meets `T1`. Coplanar: they overlap beyond `a`
//!   iff the two corner wedges at `a` do, iff one of the four rays from `a` lies in the other's
//!   closed wedge.
//! - **One shared side `ab`**, `T1 = (a, b, c)`, `T2 = (a, b, d)`: beyond the side only if `d` is
//!   in the plane of `T1` and on the same side of `ab` as `c`: a triangle folded flat onto its
//!   neighbour.
//! - **Three shared vertices**: a duplicate triangle, reported as such, not here.
//!
//! Degenerate (zero-area) triangles are left out of the self-intersection search: they are
//! reported on their own, and none of the cases above is defined for them.
//!
//! # References
//!
//! - J. R. Shewchuk, "Adaptive Precision Floating-Point Arithmetic and Fast Robust Geometric
//!   Predicates", Discrete & Computational Geometry 18(3), 1997.
//! - O. Devillers, P. Guigue, "Faster Triangle-Triangle Intersection Tests", INRIA RR-4488,
//!   2002 (the reduction of triangle–triangle tests to orientation signs).

use crate::mesh::{Mesh, Vec3};
use robust::{Coord, Coord3D};

fn c3(p: Vec3) -> Coord3D<f64> {
    Coord3D {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

/// A bound on the relative rounding error of a 3×3 determinant of differences evaluated in
/// `f64` as a cross product and a dot product, against the permanent of the same terms:
/// Shewchuk's `o3derrboundA` is `(7 + 56ε)ε` ≈ 7.8e-16, and the same for the 2×2 case is
/// smaller; a larger bound is as safe and only sends more cases to the exact evaluation.
const FILTER_BOUND: f64 = 1e-15;

/// The exact sign of the orientation of `d` against the plane `a, b, c`, the sign of
/// `robust::orient3d(a, b, c, d)`. A floating-point filter decides almost every case; the
/// adaptive exact evaluation runs only when the filter cannot.
#[inline]
fn o3(a: Vec3, b: Vec3, c: Vec3, d: Vec3) -> i8 {
    let (u, v, w) = (b - a, c - a, d - a);
    // Four points in one coordinate plane (a difference of floats is zero exactly when they
    // are equal): coplanar, exactly, at no cost.
    if (0..3).any(|i| u[i] == 0.0 && v[i] == 0.0 && w[i] == 0.0) {
        return 0;
    }
    let det = w.dot(u.cross(v));
    let permanent = w.abs().dot(Vec3::new(
        (u.y * v.z).abs() + (u.z * v.y).abs(),
        (u.z * v.x).abs() + (u.x * v.z).abs(),
        (u.x * v.y).abs() + (u.y * v.x).abs(),
    ));
    let bound = FILTER_BOUND * permanent;
    // orient3d(a, b, c, d) = det[a − d; b − d; c − d] = −(d − a) · ((b − a) × (c − a)).
    if det > bound {
        -1
    } else if det < -bound {
        1
    } else {
        o3_exact(a, b, c, d)
    }
}

#[cold]
fn o3_exact(a: Vec3, b: Vec3, c: Vec3, d: Vec3) -> i8 {
    sign(robust::orient3d(c3(a), c3(b), c3(c), c3(d)))
}

fn sign(x: f64) -> i8 {
    (x > 0.0) as i8 - (x < 0.0) as i8
}

/// A projection of 3D points to a coordinate plane: which two axes it keeps.
#[derive(Clone, Copy)]
struct Plane(usize, usize);

impl Plane {
    fn of(&self, p: Vec3) -> Coord<f64> {
        Coord {
            x: p[self.0],
            y: p[self.1],
        }
    }

    /// The exact sign of `robust::orient2d` on the projections, filtered like [`o3`].
    #[inline]
    fn o2(&self, a: Vec3, b: Vec3, c: Vec3) -> i8 {
        let (i, j) = (self.0, self.1);
        let (ux, uy, vx, vy) = (b[i] - a[i], b[j] - a[j], c[i] - a[i], c[j] - a[j]);
        let det = ux * vy - uy * vx;
        let bound = FILTER_BOUND * ((ux * vy).abs() + (uy * vx).abs());
        if det > bound {
            1
        } else if det < -bound {
            -1
        } else {
            self.o2_exact(a, b, c)
        }
    }

    #[cold]
    fn o2_exact(&self, a: Vec3, b: Vec3, c: Vec3) -> i8 {
        sign(robust::orient2d(self.of(a), self.of(b), self.of(c)))
    }

    /// A coordinate plane in which the triangle `abc` is not degenerate.
    fn for_triangle(a: Vec3, b: Vec3, c: Vec3) -> Option<Plane> {
        [Plane(0, 1), Plane(1, 2), Plane(2, 0)]
            .into_iter()
            .find(|p| p.o2(a, b, c) != 0)
    }
}

/// Whether the triangle `abc` has zero area, exactly: its corners are collinear iff each of
/// the three coordinate projections is (the components of `(b − a) × (c − a)` are exactly the
/// three projected orientations).
pub fn is_degenerate(a: Vec3, b: Vec3, c: Vec3) -> bool {
    Plane::for_triangle(a, b, c).is_none()
}

/// Whether the closed 2D segments `pq` and `rs` meet.
fn segments_meet_2d(pl: Plane, p: Vec3, q: Vec3, r: Vec3, s: Vec3) -> bool {
    let (d1, d2) = (pl.o2(p, q, r), pl.o2(p, q, s));
    let (d3, d4) = (pl.o2(r, s, p), pl.o2(r, s, q));
    if d1 * d2 < 0 && d3 * d4 < 0 {
        return true;
    }
    let on = |a: Vec3, b: Vec3, x: Vec3, d: i8| {
        d == 0 && {
            let (ax, bx) = (pl.of(a), pl.of(b));
            let x = pl.of(x);
            ax.x.min(bx.x) <= x.x
                && x.x <= ax.x.max(bx.x)
                && ax.y.min(bx.y) <= x.y
                && x.y <= ax.y.max(bx.y)
        }
    };
    on(p, q, r, d1) || on(p, q, s, d2) || on(r, s, p, d3) || on(r, s, q, d4)
}

/// Whether `x` lies in the closed 2D triangle `abc` (not degenerate in `pl`).
fn point_in_triangle_2d(pl: Plane, x: Vec3, a: Vec3, b: Vec3, c: Vec3) -> bool {
    let s = [pl.o2(a, b, x), pl.o2(b, c, x), pl.o2(c, a, x)];
    !(s.contains(&1) && s.contains(&-1))
}

/// Whether the closed 2D segment `pq` meets the closed 2D triangle `abc`.
fn segment_meets_triangle_2d(pl: Plane, p: Vec3, q: Vec3, [a, b, c]: [Vec3; 3]) -> bool {
    point_in_triangle_2d(pl, p, a, b, c)
        || point_in_triangle_2d(pl, q, a, b, c)
        || segments_meet_2d(pl, p, q, a, b)
        || segments_meet_2d(pl, p, q, b, c)
        || segments_meet_2d(pl, p, q, c, a)
}

/// Whether two coplanar closed triangles meet, both non-degenerate in `pl`.
fn coplanar_triangles_meet(pl: Plane, t: [Vec3; 3], u: [Vec3; 3]) -> bool {
    (0..3).any(|i| segment_meets_triangle_2d(pl, t[i], t[(i + 1) % 3], u))
        || point_in_triangle_2d(pl, u[0], t[0], t[1], t[2])
}

/// Whether the closed segment `pq` meets the closed, non-degenerate triangle `t`.
pub fn segment_meets_triangle(p: Vec3, q: Vec3, t: [Vec3; 3]) -> bool {
    let [a, b, c] = t;
    let (sp, sq) = (o3(a, b, c, p), o3(a, b, c, q));
    if sp == sq && sp != 0 {
        return false;
    }
    if sp == 0 && sq == 0 {
        return match Plane::for_triangle(a, b, c) {
            Some(pl) => segment_meets_triangle_2d(pl, p, q, t),
            None => false,
        };
    }
    // The line pq crosses the plane at one point of the segment; it is in the triangle iff the
    // line passes on the same side of all three sides.
    let s = [o3(p, q, a, b), o3(p, q, b, c), o3(p, q, c, a)];
    !(s.contains(&1) && s.contains(&-1))
}

/// Whether two closed, non-degenerate triangles meet (as point sets, sharing nothing assumed).
pub fn triangles_meet(t: [Vec3; 3], u: [Vec3; 3]) -> bool {
    let du = u.map(|q| o3(t[0], t[1], t[2], q));
    if du.iter().all(|&s| s > 0) || du.iter().all(|&s| s < 0) {
        return false;
    }
    let dt = t.map(|p| o3(u[0], u[1], u[2], p));
    if dt.iter().all(|&s| s > 0) || dt.iter().all(|&s| s < 0) {
        return false;
    }
    if du == [0, 0, 0] {
        return match Plane::for_triangle(t[0], t[1], t[2]) {
            Some(pl) => coplanar_triangles_meet(pl, t, u),
            None => false,
        };
    }
    (0..3).any(|i| segment_meets_triangle(t[i], t[(i + 1) % 3], u))
        || (0..3).any(|i| segment_meets_triangle(u[i], u[(i + 1) % 3], t))
}

/// Whether `T1 = (a, b, c)` and `T2 = (a, d, e)`, which share only the vertex `a`, meet
/// anywhere else.
pub fn meet_beyond_vertex(a: Vec3, b: Vec3, c: Vec3, d: Vec3, e: Vec3) -> bool {
    let (sd, se) = (o3(a, b, c, d), o3(a, b, c, e));
    if sd == se && sd != 0 {
        return false;
    }
    if sd == 0 && se == 0 {
        let Some(pl) = Plane::for_triangle(a, b, c) else {
            return false;
        };
        // Orient both wedges counter-clockwise in the projection.
        let (b, c) = if pl.o2(a, b, c) > 0 { (b, c) } else { (c, b) };
        let (d, e) = if pl.o2(a, d, e) > 0 { (d, e) } else { (e, d) };
        let in_wedge = |u: Vec3, v: Vec3, x: Vec3| pl.o2(a, u, x) >= 0 && pl.o2(a, v, x) <= 0;
        return in_wedge(b, c, d) || in_wedge(b, c, e) || in_wedge(d, e, b) || in_wedge(d, e, c);
    }
    let (sb, sc) = (o3(a, d, e, b), o3(a, d, e, c));
    if sb == sc && sb != 0 {
        return false;
    }
    segment_meets_triangle(b, c, [a, d, e]) || segment_meets_triangle(d, e, [a, b, c])
}

/// Whether `T1 = (a, b, c)` and `T2 = (a, b, d)`, which share the side `ab`, meet anywhere
/// beyond it: only when `T2` is folded flat onto `T1`.
pub fn meet_beyond_side(a: Vec3, b: Vec3, c: Vec3, d: Vec3) -> bool {
    if o3(a, b, c, d) != 0 {
        return false;
    }
    match Plane::for_triangle(a, b, c) {
        Some(pl) => pl.o2(a, b, c) == pl.o2(a, b, d),
        None => false,
    }
}

/// Whether faces `f` and `g` of `mesh` (both non-degenerate) intersect beyond the vertices
/// and sides they share.
pub fn faces_intersect(mesh: &Mesh, f: u32, g: u32) -> bool {
    let (s, t) = (mesh.triangles[f as usize], mesh.triangles[g as usize]);
    let p = |v: u32| mesh.positions[v as usize];
    // The corners that s and t share: `at[n] = (i, j)` with s[i] == t[j].
    let mut at = [(0usize, 0usize); 3];
    let mut shared = 0;
    for (i, &v) in s.iter().enumerate() {
        for (j, &w) in t.iter().enumerate() {
            if v == w && shared < 3 {
                at[shared] = (i, j);
                shared += 1;
            }
        }
    }
    match shared {
        0 => triangles_meet(s.map(p), t.map(p)),
        1 => {
            let (i, j) = at[0];
            meet_beyond_vertex(
                p(s[i]),
                p(s[(i + 1) % 3]),
                p(s[(i + 2) % 3]),
                p(t[(j + 1) % 3]),
                p(t[(j + 2) % 3]),
            )
        }
        2 => {
            // The corners of s and t that are not shared.
            let i = 3 - at[0].0 - at[1].0;
            let j = 3 - at[0].1 - at[1].1;
            meet_beyond_side(p(s[at[0].0]), p(s[at[1].0]), p(s[i]), p(t[j]))
        }
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vec3 {
        Vec3::new(x, y, z)
    }

    const UNIT: [Vec3; 3] = [Vec3::ZERO, Vec3::X, Vec3::Y];

    #[test]
    fn filtered_signs_agree_with_the_exact_predicates() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for round in 0..20_000 {
            let mut p = [Vec3::ZERO; 4];
            for q in &mut p {
                *q = v(next(), next(), next()) * 1e3;
            }
            if round % 2 == 0 {
                // Nearly or exactly coplanar: d on the plane up to rounding.
                p[3] = p[0] + 0.3 * (p[1] - p[0]) + 0.6 * (p[2] - p[0]);
            }
            let exact = sign(robust::orient3d(c3(p[0]), c3(p[1]), c3(p[2]), c3(p[3])));
            assert_eq!(o3(p[0], p[1], p[2], p[3]), exact);
            let pl = Plane(0, 1);
            let exact2 = sign(robust::orient2d(pl.of(p[0]), pl.of(p[1]), pl.of(p[3])));
            assert_eq!(pl.o2(p[0], p[1], p[3]), exact2);
            let near = p[0] + 0.3 * (p[1] - p[0]);
            let exact2 = sign(robust::orient2d(pl.of(p[0]), pl.of(p[1]), pl.of(near)));
            assert_eq!(pl.o2(p[0], p[1], near), exact2);
        }
    }

    #[test]
    fn degenerate_is_exact() {
        assert!(is_degenerate(Vec3::ZERO, Vec3::ONE, 2.0 * Vec3::ONE));
        assert!(!is_degenerate(Vec3::ZERO, Vec3::X, Vec3::Y));
        // (1/3, 1) is not exactly on the line y = 3x, though the rounded cross product says so.
        let (b, c) = (v(1.0, 3.0, 0.0), v(1.0 / 3.0, 1.0, 0.0));
        assert_eq!(b.cross(c), Vec3::ZERO);
        assert!(!is_degenerate(Vec3::ZERO, b, c));
        assert!(is_degenerate(Vec3::ZERO, b, 2.0 * b));
    }

    #[test]
    fn piercing_touching_and_separate_triangles() {
        let pierce = [v(0.2, 0.2, -1.0), v(0.2, 0.2, 1.0), v(0.2, 2.0, 0.0)];
        assert!(triangles_meet(UNIT, pierce));
        let above = pierce.map(|p| p + 3.0 * Vec3::Z);
        assert!(!triangles_meet(UNIT, above));
        // Touching at a single point of the edge counts.
        let touch = [v(0.5, 0.0, 0.0), v(0.5, -1.0, 1.0), v(0.5, -1.0, -1.0)];
        assert!(triangles_meet(UNIT, touch));
        // Crossing the plane outside the triangle.
        let beside = pierce.map(|p| p + 2.0 * Vec3::X);
        assert!(!triangles_meet(UNIT, beside));
    }

    #[test]
    fn an_edge_lying_in_the_other_plane_inside_it() {
        // The side from (0.1,0.1,0) to (0.3,0.2,0) lies strictly inside UNIT; the third corner
        // is above the plane: only the coplanar segment test sees it.
        let t = [v(0.1, 0.1, 0.0), v(0.3, 0.2, 0.0), v(0.2, 0.2, 1.0)];
        assert!(triangles_meet(UNIT, t));
        assert!(triangles_meet(t, UNIT));
    }

    #[test]
    fn coplanar_triangles() {
        // Dyadic coordinates, so that the tilted copies below are exactly coplanar.
        let shifted = UNIT.map(|p| p + v(0.25, 0.25, 0.0));
        assert!(triangles_meet(UNIT, shifted));
        let inside = [v(0.1, 0.1, 0.0), v(0.2, 0.1, 0.0), v(0.1, 0.2, 0.0)];
        assert!(triangles_meet(UNIT, inside) && triangles_meet(inside, UNIT));
        let apart = UNIT.map(|p| p + v(1.0, 1.0, 0.0));
        assert!(!triangles_meet(UNIT, apart));
        // A tilted plane, not a coordinate plane.
        let tilt = |p: Vec3| v(p.x, p.y, p.x + 2.0 * p.y);
        assert!(triangles_meet(UNIT.map(tilt), shifted.map(tilt)));
        assert!(!triangles_meet(UNIT.map(tilt), apart.map(tilt)));
    }

    #[test]
    fn shared_vertex_cases() {
        let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
        // A fan neighbour across the plane, not folding in.
        assert!(!meet_beyond_vertex(
            a,
            b,
            c,
            v(-1.0, 0.0, 1.0),
            v(-1.0, -1.0, 0.5)
        ));
        // Through T1's interior from the shared corner.
        assert!(meet_beyond_vertex(
            a,
            b,
            c,
            v(0.5, 0.5, 1.0),
            v(0.5, 0.5, -1.0)
        ));
        // Crossing T1's far side bc.
        assert!(meet_beyond_vertex(
            a,
            b,
            c,
            v(1.0, 1.0, 1.0),
            v(1.0, 1.0, -1.0)
        ));
        // Coplanar: overlapping wedges, and wedges that only share the apex.
        assert!(meet_beyond_vertex(
            a,
            b,
            c,
            v(1.0, 1.0, 0.0),
            v(2.0, 0.5, 0.0)
        ));
        assert!(!meet_beyond_vertex(
            a,
            b,
            c,
            v(-1.0, 0.0, 0.0),
            v(-1.0, -1.0, 0.0)
        ));
        // Coplanar, touching along a ray (overlapping sides ab and ad).
        assert!(meet_beyond_vertex(
            a,
            b,
            c,
            2.0 * Vec3::X,
            v(1.0, -1.0, 0.0)
        ));
    }

    #[test]
    fn shared_side_cases() {
        let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
        assert!(!meet_beyond_side(a, b, c, v(0.5, -1.0, 0.0)));
        assert!(!meet_beyond_side(a, b, c, v(0.5, 1.0, 1.0)));
        assert!(!meet_beyond_side(a, b, c, v(0.5, -1.0, 0.0)));
        // Folded flat onto its neighbour.
        assert!(meet_beyond_side(a, b, c, v(0.7, 0.2, 0.0)));
    }

    #[test]
    fn faces_intersect_picks_the_case_from_shared_indices() {
        let mesh = Mesh::new(
            vec![
                Vec3::ZERO,
                Vec3::X,
                Vec3::Y,
                v(0.5, 0.5, 1.0),
                v(0.5, 0.5, -1.0),
                v(0.7, 0.2, 0.0),
            ],
            vec![[0, 1, 2], [0, 3, 4], [1, 0, 5], [2, 1, 0]],
        );
        assert!(faces_intersect(&mesh, 0, 1));
        assert!(faces_intersect(&mesh, 0, 2));
        assert!(!faces_intersect(&mesh, 0, 3));
    }
}
