//! Certificates, in floating point, that two triangles (or a segment and a triangle) are
//! apart: a filter in front of the exact tests of [`super::intersect`].
//!
//! Two convex sets are disjoint when some axis separates their projections. Any vector will do
//! as an axis, however it was computed (rounded cross products included): only the
//! projections must be right. Each projection `axis · p` is a dot product of three terms, whose
//! computed value is within `γ₃ · Σ |axisᵢ| |pᵢ| ≤ 3.4·10⁻¹⁶ · ‖axis‖₁ · ‖p‖∞` of the exact one
//! (Higham, *Accuracy and Stability of Numerical Algorithms*, §3.1). A pair counts as apart only
//! when the gap between the projections is more than [`MARGIN`] `· ‖axis‖₁ · scale`, a hundred
//! times that bound for both sides, where `scale` is the largest coordinate of either set. So
//! "apart" is exact: it is never said of sets that meet. "Not certified" means nothing, and the
//! caller runs the exact test.
//!
//! The axes are those of the separating-axis theorem for two triangles: both normals, the
//! cross products of their sides, and, for triangles in (nearly) one plane, the normal of each
//! side within its triangle's plane. A segment against a triangle uses the same with one side.
//! On a clean mesh almost every pair near each other is certified by one of the first few axes
//! (the other triangle lies below a face's plane on a curved surface; a neighbour in the same
//! plane lies beyond a side's in-plane normal), at the cost of a few dozen multiplications,
//! where an exact orientation of nearly coplanar points costs a microsecond.
//!
//! # Complexity
//!
//! At most 17 axes, each 6 dot products.

use crate::mesh::Vec3;

/// The gap, relative to `‖axis‖₁ · scale`, that certifies a separation.
pub const MARGIN: f64 = 1e-13;

/// Below this `‖axis‖₁ · scale` a projection may lose precision to underflow: no certificate.
const TINY: f64 = 1e-200;

/// Whether `axis` certainly separates the points `p` from the points `q`.
fn apart_along(axis: Vec3, p: &[Vec3], q: &[Vec3], scale: f64) -> bool {
    let size = axis.abs().element_sum() * scale;
    if size.is_nan() || size <= TINY {
        return false;
    }
    let range = |xs: &[Vec3]| {
        xs.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                let d = axis.dot(*x);
                (lo.min(d), hi.max(d))
            })
    };
    let ((plo, phi), (qlo, qhi)) = (range(p), range(q));
    let gap = MARGIN * size;
    phi + gap < qlo || qhi + gap < plo
}

fn largest(p: &[Vec3], q: &[Vec3]) -> f64 {
    p.iter()
        .chain(q)
        .map(|x| x.abs().max_element())
        .fold(0.0, f64::max)
}

/// Whether the triangle `p` (with sides `ps`) and the triangle or segment `q` (with sides
/// `qs`: three, or one) are certainly apart along one of the separating axes.
fn hulls_apart(p: &[Vec3], ps: &[Vec3; 3], q: &[Vec3], qs: &[Vec3]) -> bool {
    let scale = largest(p, q);
    let along = |axis: Vec3| apart_along(axis, p, q, scale);
    let np = ps[0].cross(ps[1]);
    let nq = (qs.len() >= 2).then(|| qs[0].cross(qs[1]));
    if along(np) || nq.is_some_and(along) || ps.iter().any(|&e| along(np.cross(e))) {
        return true;
    }
    // Each side of `q` within its own plane; a segment's within the plane of `p`.
    let n = nq.unwrap_or(np);
    qs.iter().any(|&f| along(n.cross(f)))
        || ps.iter().any(|&e| qs.iter().any(|&f| along(e.cross(f))))
}

fn sides(t: &[Vec3; 3]) -> [Vec3; 3] {
    [t[1] - t[0], t[2] - t[1], t[0] - t[2]]
}

/// Whether the closed triangles `t` and `u` are certainly apart (see the
/// [module documentation](self)); false says nothing.
pub fn triangles_apart(t: [Vec3; 3], u: [Vec3; 3]) -> bool {
    hulls_apart(&t, &sides(&t), &u, &sides(&u))
}

/// Whether the closed segment `ab` and the closed triangle `t` are certainly apart; false
/// says nothing.
pub fn segment_apart(a: Vec3, b: Vec3, t: [Vec3; 3]) -> bool {
    hulls_apart(&t, &sides(&t), &[a, b], &[b - a])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neighbours_in_one_plane_and_across_a_bend_are_apart_and_touching_ones_are_not() {
        let t = [Vec3::ZERO, Vec3::X, Vec3::Y];
        // Beside it in its plane, 0.01 away.
        let beside = [
            Vec3::new(0.51, 0.51, 0.0),
            Vec3::new(1.5, 0.5, 0.0),
            Vec3::new(0.5, 1.5, 0.0),
        ];
        assert!(triangles_apart(t, beside));
        // Below it.
        let below = t.map(|p| p - 0.01 * Vec3::Z + 0.2 * Vec3::X);
        assert!(triangles_apart(t, below));
        // Touching at a corner, or crossing: never apart.
        let touching = [Vec3::X, Vec3::new(2.0, 0.0, 0.0), Vec3::new(2.0, 1.0, 1.0)];
        assert!(!triangles_apart(t, touching));
        let crossing = [
            Vec3::new(0.2, 0.2, -1.0),
            Vec3::new(0.2, 0.2, 1.0),
            Vec3::new(0.2, 2.0, 0.0),
        ];
        assert!(!triangles_apart(t, crossing));
        // A segment in the plane beyond the long side, and one through the triangle.
        assert!(segment_apart(
            Vec3::new(1.0, 0.1, 0.0),
            Vec3::new(0.1, 1.0, 0.0),
            t
        ));
        assert!(!segment_apart(
            Vec3::new(0.2, 0.2, -1.0),
            Vec3::new(0.2, 0.2, 1.0),
            t
        ));
        assert!(!segment_apart(
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            t
        ));
    }
}
