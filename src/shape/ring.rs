//! Predicates on polygon rings: area, orientation, simplicity, containment.
//!
//! A ring is a closed polyline given by its vertices, the last joined to the first (it is not
//! repeated). Every inside/outside and crossing decision uses Shewchuk's exact orientation
//! predicate (the `robust` crate), so the answers hold for any finite coordinates.
//!
//! Simplicity is tested by comparing every pair of non-adjacent edges: O(n²), fine for the
//! unit shapes this is for (bounded by [`crate::hints::MAX_VERTICES`] when they come from a
//! hints file).
//!
//! # References
//! J. R. Shewchuk, "Adaptive Precision Floating-Point Arithmetic and Fast Robust Geometric
//! Predicates", Discrete & Computational Geometry 18 (1997).

use glam::DVec2;
use robust::{Coord, orient2d};

/// Why a ring is not simple.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RingError {
    /// Fewer than three vertices, after dropping repeated ones.
    #[error("a ring needs at least 3 distinct vertices, it has {0}")]
    TooFew(usize),
    /// A coordinate is NaN or infinite.
    #[error("vertex {0} has a non-finite coordinate")]
    NonFinite(usize),
    /// The ring encloses no area.
    #[error("the ring encloses no area")]
    ZeroArea,
    /// Two edges cross or touch.
    #[error("edges {0} and {1} intersect; the ring must not cross itself")]
    SelfIntersection(usize, usize),
}

fn coord(p: DVec2) -> Coord<f64> {
    Coord { x: p.x, y: p.y }
}

/// Exact orientation of `c` relative to the line `a → b`: > 0 left (counter-clockwise).
pub fn orient(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    orient2d(coord(a), coord(b), coord(c))
}

/// Signed area by the shoelace formula: positive for a counter-clockwise ring.
pub fn signed_area(ring: &[DVec2]) -> f64 {
    let n = ring.len();
    (0..n)
        .map(|i| ring[i].perp_dot(ring[(i + 1) % n]))
        .sum::<f64>()
        / 2.0
}

/// Whether two closed segments share a point, exactly.
pub fn segments_intersect(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    // Disjoint bounding boxes: exact comparisons, and most pairs stop here.
    if a.x.max(b.x) < c.x.min(d.x)
        || c.x.max(d.x) < a.x.min(b.x)
        || a.y.max(b.y) < c.y.min(d.y)
        || c.y.max(d.y) < a.y.min(b.y)
    {
        return false;
    }
    let o1 = orient(a, b, c);
    let o2 = orient(a, b, d);
    let o3 = orient(c, d, a);
    let o4 = orient(c, d, b);
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return true;
    }
    let on = |p: DVec2, q: DVec2, r: DVec2| {
        r.x >= p.x.min(q.x) && r.x <= p.x.max(q.x) && r.y >= p.y.min(q.y) && r.y <= p.y.max(q.y)
    };
    (o1 == 0.0 && on(a, b, c))
        || (o2 == 0.0 && on(a, b, d))
        || (o3 == 0.0 && on(c, d, a))
        || (o4 == 0.0 && on(c, d, b))
}

/// Checks that a ring is simple: finite, at least three distinct vertices, non-zero area,
/// and no two edges meet except adjacent ones at their shared vertex.
///
/// # Errors
/// The first [`RingError`] found.
pub fn check_simple(ring: &[DVec2]) -> Result<(), RingError> {
    if let Some(i) = ring.iter().position(|p| !p.is_finite()) {
        return Err(RingError::NonFinite(i));
    }
    let ring = dedup(ring);
    let n = ring.len();
    if n < 3 {
        return Err(RingError::TooFew(n));
    }
    if ring[1..]
        .iter()
        .all(|&p| orient(ring[0], ring[1], p) == 0.0)
    {
        return Err(RingError::ZeroArea);
    }
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        for j in i + 1..n {
            let (c, d) = (ring[j], ring[(j + 1) % n]);
            let adjacent_next = j == i + 1;
            let adjacent_wrap = i == 0 && j == n - 1;
            if adjacent_next || adjacent_wrap {
                // Adjacent edges share one vertex; they must not overlap beyond it.
                let (p, q, r) = if adjacent_next { (a, b, d) } else { (c, a, b) };
                let back = orient(p, q, r) == 0.0 && (r - q).dot(p - q) > 0.0;
                if back {
                    return Err(RingError::SelfIntersection(i, j));
                }
                continue;
            }
            if segments_intersect(a, b, c, d) {
                return Err(RingError::SelfIntersection(i, j));
            }
        }
    }
    // A simple ring that is not a straight line encloses area; rounding could still cancel it.
    if signed_area(&ring) == 0.0 {
        return Err(RingError::ZeroArea);
    }
    Ok(())
}

/// The ring without consecutive repeated vertices (including last = first).
pub fn dedup(ring: &[DVec2]) -> Vec<DVec2> {
    let mut out: Vec<DVec2> = Vec::with_capacity(ring.len());
    for &p in ring {
        if out.last() != Some(&p) {
            out.push(p);
        }
    }
    while out.len() > 1 && out.first() == out.last() {
        out.pop();
    }
    out
}

/// Whether `p` lies strictly inside `ring` (crossing number, exact; points on the boundary
/// are not inside).
pub fn point_inside(p: DVec2, ring: &[DVec2]) -> bool {
    let n = ring.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        let o = orient(a, b, p);
        if o == 0.0
            && p.x >= a.x.min(b.x)
            && p.x <= a.x.max(b.x)
            && p.y >= a.y.min(b.y)
            && p.y <= a.y.max(b.y)
        {
            return false;
        }
        if (a.y > p.y) != (b.y > p.y) {
            // The edge crosses the horizontal through p; count it if p is left of it.
            let left = if b.y > a.y { o > 0.0 } else { o < 0.0 };
            if left {
                inside = !inside;
            }
        }
    }
    inside
}

/// Whether any edge of `a` meets any edge of `b`.
pub fn edges_meet(a: &[DVec2], b: &[DVec2]) -> bool {
    let (n, m) = (a.len(), b.len());
    (0..n).any(|i| (0..m).any(|j| segments_intersect(a[i], a[(i + 1) % n], b[j], b[(j + 1) % m])))
}

/// Whether ring `inner` lies strictly inside ring `outer` (no shared boundary points).
pub fn ring_inside(inner: &[DVec2], outer: &[DVec2]) -> bool {
    !inner.is_empty() && !edges_meet(inner, outer) && point_inside(inner[0], outer)
}

/// Whether two rings' closed regions share any point.
pub fn rings_touch(a: &[DVec2], b: &[DVec2]) -> bool {
    edges_meet(a, b)
        || a.first().is_some_and(|&p| point_inside(p, b))
        || b.first().is_some_and(|&p| point_inside(p, a))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(s: f64) -> Vec<DVec2> {
        vec![
            DVec2::new(-s, -s),
            DVec2::new(s, -s),
            DVec2::new(s, s),
            DVec2::new(-s, s),
        ]
    }

    #[test]
    fn area_sign_follows_orientation() {
        let sq = square(1.0);
        assert_eq!(signed_area(&sq), 4.0);
        let rev: Vec<_> = sq.iter().rev().copied().collect();
        assert_eq!(signed_area(&rev), -4.0);
    }

    #[test]
    fn bow_tie_is_not_simple() {
        let bow = [
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(0.0, 1.0),
        ];
        assert!(matches!(
            check_simple(&bow),
            Err(RingError::SelfIntersection(..))
        ));
        assert_eq!(check_simple(&square(1.0)), Ok(()));
    }

    #[test]
    fn spike_back_along_an_edge_is_not_simple() {
        let spike = [
            DVec2::new(0.0, 0.0),
            DVec2::new(2.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(1.0, 1.0),
        ];
        assert!(check_simple(&spike).is_err());
    }

    #[test]
    fn degenerate_rings() {
        let line = [DVec2::ZERO, DVec2::X, DVec2::X * 2.0];
        assert_eq!(check_simple(&line), Err(RingError::ZeroArea));
        assert_eq!(
            check_simple(&[DVec2::ZERO, DVec2::X, DVec2::ZERO]),
            Err(RingError::TooFew(2))
        );
        assert_eq!(
            check_simple(&[DVec2::ZERO, DVec2::X, DVec2::new(f64::NAN, 0.0)]),
            Err(RingError::NonFinite(2))
        );
    }

    #[test]
    fn containment() {
        assert!(ring_inside(&square(0.5), &square(1.0)));
        assert!(!ring_inside(&square(1.0), &square(0.5)));
        assert!(!ring_inside(&square(1.0), &square(1.0)));
        assert!(point_inside(DVec2::ZERO, &square(1.0)));
        assert!(!point_inside(DVec2::new(1.0, 0.0), &square(1.0)));
        assert!(rings_touch(&square(0.5), &square(1.0)));
    }
}
