//! A unit's outline carried into the chart face by face, for a unit that a cut of the chart
//! runs under: step 4 (**Carry**) of the [parent module](super) where one image of the
//! outline per sheet is not enough.
//!
//! Where a cut of the chart runs through a unit, the faces on its two sides lie in two places
//! of the chart; where the cut *ends* under the unit (a closed shape's cut at its pole), the
//! faces are reached from one another round the cut's end, so they form one sheet, but the
//! two sides of the cut still lie apart in the chart, with a slit between them that opens
//! from the cut's end. An outline carried whole through one sheet's faces, and through the
//! nearest face extended beyond them, would cross that slit or spill over the other side's
//! faces near the cut's end. Instead the outline's image is built as what it is, the union
//! of its pieces on each laid face:
//!
//! 1. each ring (outer counter-clockwise, holes clockwise) is clipped to each laid face's flat
//!    triangle (Sutherland–Hodgman: the triangle is convex, so the piece is exact, with at
//!    most zero-width bridges along the triangle's sides where the ring is not convex);
//! 2. the piece is mapped into the chart by that face's affine map (exact on the face);
//! 3. all pieces are unioned (non-zero winding, `i_overlay` on its 32-bit integer grid, whose
//!    step, about 2⁻²⁹ of the pieces' extent, is far coarser than the rounding by which two
//!    faces' maps differ on their shared side and far finer than the imprint's snapping
//!    distance): pieces on faces that the chart keeps together merge along their shared
//!    sides, the bridges vanish,
//!    and each side of a cut becomes a polygon of its own, or one polygon with a notch along
//!    the slit where the cut ends under the unit. Its border runs along the cut's sides, where
//!    the imprint sees the outline's crossing of the cut at the same point of the mesh edge
//!    from both faces.
//!
//! Parts of the outline beyond every laid face (beyond the region's border) are left out.
//!
//! # Complexity
//!
//! O(f · n) for f laid faces and an outline of n vertices, plus the union of the pieces,
//! O(m log m) in their m vertices.
//!
//! # References
//!
//! - I. E. Sutherland, G. W. Hodgman, "Reentrant polygon clipping", Communications of the ACM
//!   17(1), 1974.

use super::UnitMap;
use crate::shape::PolygonWithHoles;
use glam::DVec2;
use i_overlay::core::fill_rule::FillRule;
use i_overlay::float::simplify::SimplifyShape;

impl UnitMap {
    /// `poly`, placed in this unit's plane, carried into the chart face by face and unioned;
    /// see the [module documentation](self).
    pub(super) fn carry_by_face(&self, poly: &PolygonWithHoles) -> Vec<PolygonWithHoles> {
        let rings =
            std::iter::once((&poly.outer, true)).chain(poly.holes.iter().map(|h| (h, false)));
        let mut pieces: Vec<Vec<[f64; 2]>> = Vec::new();
        for (ring, outer) in rings {
            let mut ring = ring.clone();
            if (signed_area(&ring) > 0.0) != outer {
                ring.reverse();
            }
            for (face, laid) in self.faces.iter().enumerate() {
                let piece = clip_to_triangle(&ring, &laid.flat);
                if piece.len() < 3 {
                    continue;
                }
                let carried: Vec<DVec2> = piece.iter().map(|&p| self.through(face, p)).collect();
                if signed_area(&carried) != 0.0 {
                    pieces.push(carried.iter().map(|p| [p.x, p.y]).collect());
                }
            }
        }
        let merged = pieces.simplify_shape(FillRule::NonZero);
        merged
            .into_iter()
            .filter_map(|shape| {
                let mut rings = shape
                    .into_iter()
                    .map(|r| -> Vec<DVec2> { r.into_iter().map(DVec2::from).collect() });
                let outer = oriented(rings.next()?, true);
                let holes = rings.map(|h| oriented(h, false)).collect();
                Some(PolygonWithHoles { outer, holes })
            })
            .collect()
    }
}

/// `ring` turned counter-clockwise (`ccw`) or clockwise.
fn oriented(mut ring: Vec<DVec2>, ccw: bool) -> Vec<DVec2> {
    if (signed_area(&ring) > 0.0) != ccw {
        ring.reverse();
    }
    ring
}

/// Twice the signed area of a ring (positive when counter-clockwise).
fn signed_area(ring: &[DVec2]) -> f64 {
    let n = ring.len();
    (0..n).map(|i| ring[i].perp_dot(ring[(i + 1) % n])).sum()
}

/// The part of `ring` inside the counter-clockwise triangle `t` (Sutherland–Hodgman), its
/// orientation kept.
fn clip_to_triangle(ring: &[DVec2], t: &[DVec2; 3]) -> Vec<DVec2> {
    let mut out: Vec<DVec2> = ring.to_vec();
    for k in 0..3 {
        if out.is_empty() {
            break;
        }
        let (p, q) = (t[k], t[(k + 1) % 3]);
        let e = q - p;
        // Left of p → q is inside.
        let side = |x: DVec2| e.perp_dot(x - p);
        let input = std::mem::take(&mut out);
        for (i, &a) in input.iter().enumerate() {
            let b = input[(i + 1) % input.len()];
            let (sa, sb) = (side(a), side(b));
            if sa >= 0.0 {
                out.push(a);
            }
            if (sa >= 0.0) != (sb >= 0.0) {
                out.push(a.lerp(b, sa / (sa - sb)));
            }
        }
    }
    out
}
