//! Inset rings of a unit shape in UV: the curves at a distance `d` inside it, and the largest
//! `d` for which such a curve exists (the inradius: the radius of the largest inscribed disc).
//!
//! Insets come from `i_overlay`'s outline offset with a negative offset (64-bit integer
//! engine): convex corners stay sharp, reflex corners and holes get round joins, so the inset
//! is the level set `dist(p, boundary) = d` up to the arc chords. The inradius is found by
//! bisection on "the inset is not empty", between 0 and `sqrt(area / π)` (no disc of larger
//! radius fits in the area).
//!
//! Shapes repeat by translation in a pattern, so [`InsetCache`] keys a shape by its
//! coordinates relative to its first point (quantized to 1e-9 of its size) and computes each
//! distinct shape once.
//!
//! # Complexity
//!
//! One offset is O(m log m) in the shape's vertex count; the inradius takes
//! [`BISECTION_STEPS`] offsets.

use glam::DVec2;
use i_overlay::mesh::float::outline::offset::OutlineOffset;
use i_overlay::mesh::float::style::{LineJoin, OutlineStyle};
use rustc_hash::FxHashMap;

use crate::texture::union::ring_area2;

/// Bisection steps for the inradius: its relative error is below 2^-16.
pub const BISECTION_STEPS: u32 = 16;

/// The round joins' segment angle (segment length over radius): chords stay within 0.2 % of
/// the offset distance.
const ROUND_JOIN: f64 = 0.125;

/// The rings of `shape` (outer first, filled side on the left) moved inward by `d > 0`, with
/// their filled side on their left; empty when the inset vanishes.
pub fn inset(shape: &[Vec<DVec2>], d: f64) -> Vec<Vec<DVec2>> {
    let subject: Vec<Vec<Vec<[f64; 2]>>> = vec![
        shape
            .iter()
            .map(|r| r.iter().map(|p| [p.x, p.y]).collect())
            .collect(),
    ];
    let style = OutlineStyle::new(-d).line_join(LineJoin::Round(ROUND_JOIN));
    let out = subject.outline_as::<i64>(&style);
    let mut rings = Vec::new();
    for shape in out {
        for (r, ring) in shape.into_iter().enumerate() {
            let mut ring: Vec<DVec2> = ring.into_iter().map(DVec2::from).collect();
            let area = ring_area2(&ring);
            if ring.len() < 3 || area == 0.0 {
                continue;
            }
            if (area > 0.0) != (r == 0) {
                ring.reverse();
            }
            rings.push(ring);
        }
    }
    rings
}

/// The area enclosed by a shape's rings (outer minus holes).
pub fn shape_area(shape: &[Vec<DVec2>]) -> f64 {
    shape.iter().map(|r| ring_area2(r)).sum::<f64>() / 2.0
}

/// The inradius of `shape`, by bisection on the inset vanishing.
pub fn inradius(shape: &[Vec<DVec2>]) -> f64 {
    let (mut lo, mut hi) = (
        0.0,
        (shape_area(shape).max(0.0) / std::f64::consts::PI).sqrt(),
    );
    for _ in 0..BISECTION_STEPS {
        let mid = 0.5 * (lo + hi);
        if inset(shape, mid).is_empty() {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Insets at given distances: (distance, rings) for each distance whose inset is not empty.
pub type Insets = Vec<(f64, Vec<Vec<DVec2>>)>;

/// A shape's insets, relative to its first point.
#[derive(Clone, Debug)]
struct Entry {
    inradius: f64,
    /// (distance, rings) for every requested distance whose inset is not empty.
    insets: Insets,
}

/// Insets of shapes that repeat by translation, computed once per distinct shape.
#[derive(Debug, Default)]
pub struct InsetCache {
    entries: FxHashMap<Vec<[i64; 2]>, Entry>,
}

/// The key of a shape: its points relative to its first, quantized to 1e-9 of its size.
fn key(shape: &[Vec<DVec2>]) -> Vec<[i64; 2]> {
    let o = shape[0][0];
    let size = shape[0]
        .iter()
        .fold(0.0f64, |m, p| m.max((*p - o).abs().max_element()))
        .max(f64::MIN_POSITIVE);
    let q = 1e-9 * size;
    let mut k = vec![[size.to_bits() as i64, shape.len() as i64]];
    for r in shape {
        k.push([r.len() as i64, 0]);
        k.extend(r.iter().map(|p| {
            let d = (*p - o) / q;
            [d.x.round() as i64, d.y.round() as i64]
        }));
    }
    k
}

impl InsetCache {
    /// The inradius of `shape` and its insets at the distances `schedule(inradius)` (ascending;
    /// those whose inset is empty are left out), translated to the shape's position.
    pub fn insets(
        &mut self,
        shape: &[Vec<DVec2>],
        schedule: impl Fn(f64) -> Vec<f64>,
    ) -> (f64, Insets) {
        let o = shape[0][0];
        let entry = self.entries.entry(key(shape)).or_insert_with(|| {
            let local: Vec<Vec<DVec2>> = shape
                .iter()
                .map(|r| r.iter().map(|p| *p - o).collect())
                .collect();
            let inradius = inradius(&local);
            let insets = schedule(inradius)
                .into_iter()
                .map(|d| (d, inset(&local, d)))
                .filter(|(_, rings)| !rings.is_empty())
                .collect();
            Entry { inradius, insets }
        });
        let moved = entry
            .insets
            .iter()
            .map(|(d, rings)| {
                (
                    *d,
                    rings
                        .iter()
                        .map(|r| r.iter().map(|p| *p + o).collect())
                        .collect(),
                )
            })
            .collect();
        (entry.inradius, moved)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn circle(c: DVec2, r: f64, n: usize) -> Vec<DVec2> {
        (0..n)
            .map(|i| c + r * DVec2::from_angle(TAU * i as f64 / n as f64))
            .collect()
    }

    #[test]
    fn a_square_insets_to_a_smaller_square_and_has_half_its_side_as_inradius() {
        let sq = vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(4.0, 0.0),
            DVec2::new(4.0, 4.0),
            DVec2::new(0.0, 4.0),
        ];
        let rings = inset(std::slice::from_ref(&sq), 1.0);
        assert_eq!(rings.len(), 1);
        assert!((ring_area2(&rings[0]) / 2.0 - 4.0).abs() < 1e-6);
        assert!(inset(std::slice::from_ref(&sq), 2.1).is_empty());
        assert!((inradius(&[sq]) - 2.0).abs() < 1e-3);
    }

    #[test]
    fn a_ring_with_a_hole_insets_both_ways_and_its_inradius_is_half_the_width() {
        let outer = circle(DVec2::ZERO, 3.0, 96);
        let mut hole = circle(DVec2::ZERO, 1.0, 96);
        hole.reverse();
        let shape = vec![outer, hole];
        let rings = inset(&shape, 0.5);
        assert_eq!(rings.len(), 2);
        assert!(ring_area2(&rings[0]) > 0.0 && ring_area2(&rings[1]) < 0.0);
        let r = inradius(&shape);
        assert!((r - 1.0).abs() < 0.01, "{r}");
    }

    #[test]
    fn translated_copies_share_one_entry() {
        let mut cache = InsetCache::default();
        let a = vec![circle(DVec2::new(1.0, 2.0), 1.5, 48)];
        let b = vec![circle(DVec2::new(31.0, -7.0), 1.5, 48)];
        let schedule = |r: f64| vec![0.5 * r];
        let (ra, ia) = cache.insets(&a, schedule);
        let (rb, ib) = cache.insets(&b, schedule);
        assert_eq!(cache.entries.len(), 1);
        assert_eq!(ra, rb);
        assert!((ra - 1.5 * (TAU / 96.0).cos()).abs() < 2e-3, "{ra}");
        let shift = DVec2::new(30.0, -9.0);
        for (p, q) in ia[0].1[0].iter().zip(&ib[0].1[0]) {
            assert!((*p + shift - *q).length() < 1e-9);
        }
    }
}
