//! Inset rings of a unit shape in UV: the curves at a distance `d` inside it, and the largest
//! `d` for which such a curve exists (the inradius: the radius of the largest inscribed disc).
//!
//! Insets come from `i_overlay`'s outline offset with a negative offset (64-bit integer
//! engine): convex corners stay sharp, reflex corners and holes get round joins, so the inset
//! is the level set `dist(p, boundary) = d` up to the arc chords. The inradius is found by
//! bisection on "the inset is not empty", between a lower bound (the clearance of the outer
//! ring's centroid, when it lies inside) and `sqrt(area / π)` (no disc of larger radius fits
//! in the area), testing just above the lower bound first. Offsets are taken of the shape with
//! its corners that lie nearly in line dropped (within a fraction of the rings' tolerance;
//! a unit split at every side of long thin faces has hundreds of them), which bounds their
//! cost by the shape's outline rather than by the mesh under it.
//!
//! Shapes repeat by translation in a pattern, so [`InsetCache`] keys a shape by its
//! coordinates relative to its first point (quantized to 1e-9 of its size) and computes each
//! distinct shape once.
//!
//! # Complexity
//!
//! One offset is O(m log m) in the shape's vertex count; the inradius takes two offsets when
//! the centroid is the centre of the largest disc and at most [`BISECTION_STEPS`] + 1
//! otherwise. Distinct shapes run in parallel.

use glam::DVec2;
use i_overlay::mesh::float::outline::offset::OutlineOffset;
use i_overlay::mesh::float::style::{LineJoin, OutlineStyle};
use rayon::prelude::*;
use rustc_hash::FxHashMap;

use super::nearest::segment_distance;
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

/// The inradius of `shape`, by bisection on the inset vanishing, to within
/// `sqrt(area / π) · 2^-BISECTION_STEPS`.
///
/// The bracket starts from a lower bound, the distance from the outer ring's area centroid to
/// the boundary when the centroid lies inside (a disc of that radius fits), and its first test
/// is just above that bound: for the convex and nearly convex shapes of most units the
/// centroid is the centre of the largest disc, and two offsets settle what would take
/// [`BISECTION_STEPS`].
pub fn inradius(shape: &[Vec<DVec2>]) -> f64 {
    let upper = (shape_area(shape).max(0.0) / std::f64::consts::PI).sqrt();
    let precision = upper * 0.5f64.powi(BISECTION_STEPS as i32);
    let (mut lo, mut hi) = (centroid_clearance(shape).min(upper), upper);
    let first = lo + precision;
    if first < hi {
        if inset(shape, first).is_empty() {
            hi = first;
        } else {
            lo = first;
        }
    }
    while hi - lo > precision {
        let mid = 0.5 * (lo + hi);
        if inset(shape, mid).is_empty() {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The distance from the outer ring's area centroid to the nearest side of `shape` when the
/// centroid lies inside it (even-odd over every ring), else 0.
fn centroid_clearance(shape: &[Vec<DVec2>]) -> f64 {
    let Some(outer) = shape.first() else {
        return 0.0;
    };
    let c = crate::texture::union::centroid(outer);
    let sides = || {
        shape
            .iter()
            .flat_map(|r| (0..r.len()).map(move |i| [r[i], r[(i + 1) % r.len()]]))
    };
    let crossings = sides()
        .filter(|[a, b]| {
            (a.y > c.y) != (b.y > c.y) && c.x < a.x + (c.y - a.y) / (b.y - a.y) * (b.x - a.x)
        })
        .count();
    if !c.is_finite() || crossings % 2 == 0 {
        return 0.0;
    }
    sides()
        .map(|s| segment_distance(c, &s))
        .fold(f64::INFINITY, f64::min)
}

/// Insets at given distances: (distance, rings) for each distance whose inset is not empty.
pub type Insets = Vec<(f64, Vec<Vec<DVec2>>)>;

/// One inset to make: its distance from the boundary, and how far its polygon may be
/// simplified ([`simplify_rings`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// The inset distance `d > 0`.
    pub d: f64,
    /// The largest distance a dropped corner may lie from the simplified ring (0: keep all).
    pub tolerance: f64,
}

/// The fewest corners a simplified ring keeps.
const MIN_CORNERS: usize = 4;

/// The rings of one inset with the corners dropped that lie within `tolerance` of the chord
/// that replaces them, or the rings as they are when the simplified ones would
/// meet each other or themselves, or a ring would keep fewer than four corners or
/// turn over: simplified rings are always simple, apart and within `tolerance` of the
/// originals.
///
/// O(m log m) typically, plus an O(m²) check that the result is simple, for `m` corners in all.
pub fn simplify_rings(rings: &[Vec<DVec2>], tolerance: f64) -> Vec<Vec<DVec2>> {
    if tolerance.is_nan() || tolerance <= 0.0 {
        return rings.to_vec();
    }
    let out: Vec<Vec<DVec2>> = rings.iter().map(|r| simplify(r, tolerance)).collect();
    let kept = out.iter().zip(rings).all(|(s, r)| {
        s.len() >= MIN_CORNERS.min(r.len()) && ring_area2(s).signum() == ring_area2(r).signum()
    });
    if kept && !sides_meet(&out) {
        out
    } else {
        rings.to_vec()
    }
}

/// `ring` (closed) with the corners dropped that lie within `tolerance` of the chord that
/// replaces them, in the same order: from each kept corner, the next kept one is the farthest
/// along the ring whose chord passes within `tolerance` of every corner it skips (a greedy
/// walk, which unlike Douglas–Peucker's halving keeps every third corner of a regular polygon
/// when that is what the tolerance allows). It may cross itself: see [`simplify_rings`].
fn simplify(ring: &[DVec2], tolerance: f64) -> Vec<DVec2> {
    let n = ring.len();
    if n <= MIN_CORNERS {
        return ring.to_vec();
    }
    let fits = |from: usize, to: usize| {
        let (a, b) = (ring[from % n], ring[to % n]);
        (from + 1..to).all(|i| segment_distance(ring[i % n], &[a, b]) <= tolerance)
    };
    let mut out = vec![ring[0]];
    let mut at = 0;
    while at < n {
        let mut next = at + 1;
        while next < n && fits(at, next + 1) {
            next += 1;
        }
        if next < n {
            out.push(ring[next]);
        }
        at = next;
    }
    out
}

/// Whether two sides of the closed rings meet, other than neighbours in one ring at their
/// shared corner (exact orientations).
fn sides_meet(rings: &[Vec<DVec2>]) -> bool {
    let orient = |a: DVec2, b: DVec2, c: DVec2| {
        robust::orient2d(
            robust::Coord { x: a.x, y: a.y },
            robust::Coord { x: b.x, y: b.y },
            robust::Coord { x: c.x, y: c.y },
        )
    };
    let sides: Vec<(usize, usize, DVec2, DVec2)> = rings
        .iter()
        .enumerate()
        .flat_map(|(k, r)| (0..r.len()).map(move |i| (k, i, r[i], r[(i + 1) % r.len()])))
        .collect();
    sides.iter().enumerate().any(|(x, &(k, i, a, b))| {
        sides[x + 1..].iter().any(|&(l, j, c, d)| {
            let n = rings[k].len();
            if k == l && (j == i + 1 || (i == 0 && j == n - 1)) {
                return false;
            }
            let (o1, o2) = (orient(a, b, c), orient(a, b, d));
            let (o3, o4) = (orient(c, d, a), orient(c, d, b));
            o1 * o2 <= 0.0 && o3 * o4 <= 0.0
        })
    })
}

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
    /// For each of `shapes`, its inradius and its insets at the steps `schedule(inradius)`
    /// (ascending; those whose inset is empty are left out), each ring simplified to its
    /// step's tolerance, translated to the shape's position. Distinct shapes are computed in
    /// parallel, each once.
    ///
    /// The offsets are taken of the shape simplified by `δ`, a quarter of the smallest step
    /// tolerance and at most `presimplify` (the same greedy chord walk as [`simplify_rings`],
    /// kept whole when it would not be simple), and every ring is then simplified by its
    /// step's tolerance less `δ`: a ring still lies within its step's tolerance of the true
    /// inset, so rings stay apart and inside the shape, while the corners that a unit gains
    /// where it was split at face sides (nearly in line) cost no offset work. The inradius is
    /// that of the shape simplified by `presimplify`, within `presimplify` of the true one.
    pub fn insets_all<F>(
        &mut self,
        shapes: &[&[Vec<DVec2>]],
        presimplify: f64,
        schedule: F,
    ) -> Vec<(f64, Insets)>
    where
        F: Fn(f64) -> Vec<Step> + Sync,
    {
        let keys: Vec<Vec<[i64; 2]>> = shapes.par_iter().map(|s| key(s)).collect();
        let mut missing: Vec<usize> = Vec::new();
        let mut seen: FxHashMap<&[[i64; 2]], ()> = FxHashMap::default();
        for (i, k) in keys.iter().enumerate() {
            if !self.entries.contains_key(k) && seen.insert(k, ()).is_none() {
                missing.push(i);
            }
        }
        let made: Vec<Entry> = missing
            .par_iter()
            .map(|&i| entry(shapes[i], presimplify, &schedule))
            .collect();
        for (&i, e) in missing.iter().zip(made) {
            self.entries.insert(keys[i].clone(), e);
        }
        shapes
            .iter()
            .zip(&keys)
            .map(|(shape, k)| {
                let o = shape[0][0];
                let entry = &self.entries[k];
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
            })
            .collect()
    }
}

/// One shape's entry, relative to its first point: see [`InsetCache::insets_all`].
fn entry(shape: &[Vec<DVec2>], presimplify: f64, schedule: &impl Fn(f64) -> Vec<Step>) -> Entry {
    let o = shape[0][0];
    let local: Vec<Vec<DVec2>> = shape
        .iter()
        .map(|r| r.iter().map(|p| *p - o).collect())
        .collect();
    let coarse = simplify_rings(&local, presimplify);
    let inradius = inradius(&coarse);
    let steps = schedule(inradius);
    let delta = steps
        .iter()
        .map(|s| 0.25 * s.tolerance)
        .fold(presimplify, f64::min);
    let simple = if delta < presimplify {
        simplify_rings(&local, delta)
    } else {
        coarse
    };
    // A shape that lost no corner is offset as it is, and its rings may use all their
    // tolerance.
    let same = |a: &[Vec<DVec2>]| a.iter().zip(&local).all(|(x, y)| x.len() == y.len());
    let delta = if same(&simple) { 0.0 } else { delta };
    let insets = steps
        .into_iter()
        .map(|step| {
            let rings = simplify_rings(&inset(&simple, step.d), step.tolerance - delta);
            (step.d, rings)
        })
        .filter(|(_, rings)| !rings.is_empty())
        .collect();
    Entry { inradius, insets }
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

    /// The inradius by plain bisection from zero, as it was found before the bracket.
    fn bisected(shape: &[Vec<DVec2>]) -> f64 {
        let (mut lo, mut hi) = (0.0, (shape_area(shape) / std::f64::consts::PI).sqrt());
        for _ in 0..BISECTION_STEPS + 4 {
            let mid = 0.5 * (lo + hi);
            if inset(shape, mid).is_empty() {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    }

    #[test]
    fn the_bracketed_inradius_is_the_bisected_one_also_where_the_centroid_is_off_centre_or_outside()
    {
        let p = |x: f64, y: f64| DVec2::new(x, y);
        // An L (centroid inside but off the largest disc), a C (centroid outside), a star.
        let l_shape = vec![
            p(0.0, 0.0),
            p(6.0, 0.0),
            p(6.0, 1.0),
            p(1.0, 1.0),
            p(1.0, 5.0),
            p(0.0, 5.0),
        ];
        let c_shape = vec![
            p(0.0, 0.0),
            p(5.0, 0.0),
            p(5.0, 1.5),
            p(1.5, 1.5),
            p(1.5, 3.5),
            p(5.0, 3.5),
            p(5.0, 5.0),
            p(0.0, 5.0),
        ];
        let star: Vec<DVec2> = (0..10)
            .map(|i| {
                let r = if i % 2 == 0 { 2.0 } else { 0.9 };
                p(3.0, -1.0) + r * DVec2::from_angle(TAU * i as f64 / 10.0)
            })
            .collect();
        let mut hole = circle(DVec2::ZERO, 1.0, 40);
        hole.reverse();
        let shapes = [
            vec![l_shape],
            vec![c_shape],
            vec![star],
            vec![circle(DVec2::new(2.0, 1.0), 1.0, 36)],
            vec![circle(DVec2::ZERO, 3.0, 64), hole],
        ];
        for shape in &shapes {
            let precision = (shape_area(shape) / std::f64::consts::PI).sqrt()
                * 0.5f64.powi(BISECTION_STEPS as i32);
            let (fast, slow) = (inradius(shape), bisected(shape));
            assert!((fast - slow).abs() <= precision, "{fast} vs {slow}");
        }
    }

    #[test]
    fn corners_nearly_in_line_cost_no_offset_and_the_insets_stay_within_their_tolerance() {
        // A 24-gon whose every side is split into eight pieces, each split point moved off the
        // side by 1e-5 (as a unit split at face sides and carried through per-face maps is).
        let coarse = circle(DVec2::new(4.0, -3.0), 1.0, 24);
        let mut split = Vec::new();
        for i in 0..24 {
            let (a, b) = (coarse[i], coarse[(i + 1) % 24]);
            let normal = (b - a).perp().normalize();
            for k in 0..8 {
                let t = k as f64 / 8.0;
                let wobble = if k == 0 {
                    0.0
                } else {
                    1e-5 * (k as f64 - 4.0) / 4.0
                };
                split.push(a.lerp(b, t) + wobble * normal);
            }
        }
        let steps = |r: f64| {
            (1..=4)
                .map(|k| Step {
                    d: r * k as f64 / 5.0,
                    tolerance: 0.004,
                })
                .collect::<Vec<_>>()
        };
        let presimplify = 0.001;
        let (coarse, split) = (vec![coarse], vec![split]);
        let out = InsetCache::default().insets_all(
            &[coarse.as_slice(), split.as_slice()],
            presimplify,
            steps,
        );
        let (r_coarse, insets_coarse) = &out[0];
        let (r_split, insets_split) = &out[1];
        assert!(
            (r_coarse - r_split).abs() <= presimplify + 1e-4,
            "{r_coarse} {r_split}"
        );
        assert_eq!(insets_coarse.len(), insets_split.len());
        for ((d, a), (e, b)) in insets_coarse.iter().zip(insets_split) {
            assert!((d - e).abs() <= presimplify + 1e-4);
            assert_eq!((a.len(), b.len()), (1, 1));
            // Every corner of either ring lies within a step tolerance (and the difference in
            // inradius) of the other ring, and the split ring has no more corners.
            assert!(departure(&a[0], &b[0]) <= 0.004 + presimplify + 1e-4);
            assert!(departure(&b[0], &a[0]) <= 0.004 + presimplify + 1e-4);
            assert!(
                b[0].len() <= a[0].len() + 2,
                "{} vs {}",
                b[0].len(),
                a[0].len()
            );
        }
    }

    #[test]
    fn translated_copies_share_one_entry() {
        let mut cache = InsetCache::default();
        let a = vec![circle(DVec2::new(1.0, 2.0), 1.5, 48)];
        let b = vec![circle(DVec2::new(31.0, -7.0), 1.5, 48)];
        let schedule = |r: f64| {
            vec![Step {
                d: 0.5 * r,
                tolerance: 0.0,
            }]
        };
        let out = cache.insets_all(&[&a, &b], 0.0, schedule);
        let [(ra, ia), (rb, ib)] = [&out[0], &out[1]];
        assert_eq!(cache.entries.len(), 1);
        assert_eq!(ra, rb);
        assert!((ra - 1.5 * (TAU / 96.0).cos()).abs() < 2e-3, "{ra}");
        let shift = DVec2::new(30.0, -9.0);
        for (p, q) in ia[0].1[0].iter().zip(&ib[0].1[0]) {
            assert!((*p + shift - *q).length() < 1e-9);
        }
    }

    /// The largest distance from a corner of `ring` to the closed polygon `simple`.
    fn departure(ring: &[DVec2], simple: &[DVec2]) -> f64 {
        ring.iter()
            .map(|&p| {
                (0..simple.len())
                    .map(|i| segment_distance(p, &[simple[i], simple[(i + 1) % simple.len()]]))
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn a_simplified_circle_keeps_what_the_tolerance_needs_and_stays_within_it() {
        let ring = circle(DVec2::new(5.0, -2.0), 2.0, 96);
        for tolerance in [0.001, 0.01, 0.04, 0.2] {
            let rings = simplify_rings(std::slice::from_ref(&ring), tolerance);
            let simple = &rings[0];
            assert!(departure(&ring, simple) <= tolerance, "{tolerance}");
            // A chord over k + 1 sides of the 96-gon is too far: the greedy walk keeps about
            // every k-th corner, the most the tolerance allows.
            let sagitta = |k: usize| 2.0 * (1.0 - (TAU * k as f64 / 192.0).cos());
            let k = (1..96)
                .take_while(|&k| sagitta(k) <= tolerance)
                .last()
                .unwrap_or(1);
            assert!(
                simple.len() <= 96usize.div_ceil(k) + 1,
                "{tolerance}: {}",
                simple.len()
            );
            assert!(ring_area2(simple) > 0.0);
        }
        // No tolerance: the ring as it is.
        assert_eq!(simplify_rings(std::slice::from_ref(&ring), 0.0)[0], ring);
    }

    #[test]
    fn rings_that_simplification_would_make_meet_are_kept_whole() {
        // An outer ring and a hole 0.05 apart, with their corners at other angles: at
        // tolerance 0.2 the simplified rings would cross, so both stay as they are.
        let outer = circle(DVec2::ZERO, 2.0, 64);
        let mut hole = circle(DVec2::ZERO, 1.95, 61);
        hole.reverse();
        let shape = vec![outer, hole];
        assert_eq!(simplify_rings(&shape, 0.2), shape);
        // Far apart, both may be simplified.
        let mut small = circle(DVec2::ZERO, 0.5, 64);
        small.reverse();
        let apart = vec![shape[0].clone(), small];
        let out = simplify_rings(&apart, 0.02);
        assert!(out[0].len() < 64 && out[1].len() < 64);
        assert!(!sides_meet(&out));
    }
}
