//! Step 1 of the imprint, per region face: where the unit boundary meets the face.
//!
//! Notation: face `f` has corners `c[0..3]` in UV (counter-clockwise) and mesh vertices
//! `v[0..3]`. Side `k` runs from corner `k` to corner `k + 1`; its *canonical* direction runs
//! from its lower mesh vertex (`lo`) to its higher (`hi`), and a point on it is `lo + t (hi − lo)`.
//! Every decision about a side is computed from that side's own two UVs and the segment alone,
//! in the canonical direction, so the two faces of a (non-seam) edge compute bit-identical
//! results: that is what makes the cut watertight.

use super::{Ref, SegmentSet};
use glam::DVec2;
use robust::{Coord, orient2d};

/// One side of a face in canonical direction.
#[derive(Clone, Copy, Debug)]
pub(super) struct Side {
    pub lo: DVec2,
    pub hi: DVec2,
    /// Whether the side runs from `lo` to `hi` in the face's own order.
    pub forward: bool,
    pub len: f64,
}

impl Side {
    pub fn new(c: &[DVec2; 3], v: &[u32; 3], k: usize) -> Side {
        let k1 = (k + 1) % 3;
        let forward = v[k] < v[k1];
        let (lo, hi) = if forward {
            (c[k], c[k1])
        } else {
            (c[k1], c[k])
        };
        Side {
            lo,
            hi,
            forward,
            len: (hi - lo).length(),
        }
    }

    /// The signed distance of `p` from the side's line (positive on the left of lo → hi).
    fn distance(&self, p: DVec2) -> f64 {
        (self.hi - self.lo).perp_dot(p - self.lo) / self.len
    }

    /// The parameter of the projection of `p` on the side.
    fn param(&self, p: DVec2) -> f64 {
        (p - self.lo).dot(self.hi - self.lo) / (self.len * self.len)
    }

    /// The corner (0..3) at the side's `lo` end, for side `k`.
    fn lo_corner(&self, k: usize) -> usize {
        if self.forward { k } else { (k + 1) % 3 }
    }

    fn hi_corner(&self, k: usize) -> usize {
        if self.forward { (k + 1) % 3 } else { k }
    }
}

pub(super) fn coord(p: DVec2) -> Coord<f64> {
    Coord { x: p.x, y: p.y }
}

/// What step 1 finds in one face: the points on its sides (canonical `t`, sorted, merged), the
/// unit vertices inside it, and the pieces of unit boundary that run through it, directed with
/// the unit's inside on their left, each with the level of its ring (the level on its left).
#[derive(Clone, Debug, Default)]
pub(super) struct FaceCut {
    pub events: [Vec<f64>; 3],
    pub interior: Vec<DVec2>,
    pub pieces: Vec<([Ref; 2], u32)>,
}

impl FaceCut {
    pub fn is_empty(&self) -> bool {
        self.pieces.is_empty() && self.events.iter().all(Vec::is_empty)
    }
}

/// Where a unit vertex lies relative to the face.
#[derive(Clone, Copy, Debug)]
enum Class {
    Corner(usize),
    /// On side `k` (raw event index), and possibly also on a second side.
    OnSide(usize, usize),
    Interior(u32),
    Outside,
}

/// Finds the cut of face `f` by the candidate segments `cand` (indices into `set.segments`).
pub(super) fn classify(
    c: &[DVec2; 3],
    v: &[u32; 3],
    set: &SegmentSet,
    cand: &[u32],
    eps: f64,
) -> FaceCut {
    let sides = [0, 1, 2].map(|k| Side::new(c, v, k));
    let mut raw: [Vec<f64>; 3] = Default::default();
    let mut cut = FaceCut::default();
    let classes = classify_ends(c, &sides, set, cand, eps, &mut raw, &mut cut.interior);
    let class_of = |p: u32| {
        let i = classes.partition_point(|x| x.0 < p);
        classes[i].1
    };
    // Raw events carry a provisional index; crossings are appended below.
    let mut points: Vec<(f64, RawRef)> = Vec::new();
    let mut raw_pieces: Vec<([RawRef; 2], u32)> = Vec::new();
    for &s in cand {
        let [pa, pb] = set.segments[s as usize];
        let level = set.levels[s as usize];
        let (a, b) = (set.points[pa as usize], set.points[pb as usize]);
        points.clear();
        for (lambda, p) in [(0.0, pa), (1.0, pb)] {
            match class_of(p) {
                Class::Corner(j) => points.push((lambda, RawRef::Corner(j))),
                Class::OnSide(k, i) => points.push((lambda, RawRef::Side(k, i))),
                Class::Interior(i) => points.push((lambda, RawRef::Interior(i))),
                Class::Outside => {}
            }
        }
        side_crossings([a, b], &sides, eps, &mut raw, &mut points);
        points.sort_by(|x, y| x.0.total_cmp(&y.0));
        points.dedup_by(|x, y| x.1 == y.1);
        for w in points.windows(2) {
            raw_pieces.push(([w[0].1, w[1].1], level));
        }
    }
    let remap = merge_events(&sides, &raw, eps, &mut cut.events);
    let fix = |r: RawRef| match r {
        RawRef::Corner(j) => Ref::Corner(j as u8),
        RawRef::Side(k, i) => Ref::Side(k as u8, remap[k][i]),
        RawRef::Interior(i) => Ref::Interior(i),
    };
    cut.pieces = raw_pieces
        .into_iter()
        .map(|([a, b], level)| ([fix(a), fix(b)], level))
        .filter(|([a, b], _)| a != b)
        .collect();
    cut
}

/// Each end point of the candidate segments, classified once, sorted by point id.
fn classify_ends(
    c: &[DVec2; 3],
    sides: &[Side; 3],
    set: &SegmentSet,
    cand: &[u32],
    eps: f64,
    raw: &mut [Vec<f64>; 3],
    interior: &mut Vec<DVec2>,
) -> Vec<(u32, Class)> {
    let mut classes: Vec<(u32, Class)> = Vec::with_capacity(2 * cand.len());
    for &s in cand {
        for p in set.segments[s as usize] {
            classes.push((p, Class::Outside));
        }
    }
    classes.sort_unstable_by_key(|x| x.0);
    classes.dedup_by_key(|x| x.0);
    for (p, class) in classes.iter_mut() {
        let q = set.points[*p as usize];
        *class = classify_point(q, c, sides, eps, raw, interior);
    }
    classes
}

/// The crossings of segment `[a, b]` with the face's sides, strictly between its ends'
/// classes: each as its parameter along the segment and a corner (within ε of one) or a raw
/// event on the side, appended to `points` (the raw `t` to `raw`).
fn side_crossings(
    [a, b]: [DVec2; 2],
    sides: &[Side; 3],
    eps: f64,
    raw: &mut [Vec<f64>; 3],
    points: &mut Vec<(f64, RawRef)>,
) {
    for (k, side) in sides.iter().enumerate() {
        let (da, db) = (side.distance(a), side.distance(b));
        if da.abs() <= eps || db.abs() <= eps || (da > 0.0) == (db > 0.0) {
            continue;
        }
        let o_lo = orient2d(coord(a), coord(b), coord(side.lo));
        let o_hi = orient2d(coord(a), coord(b), coord(side.hi));
        if (o_lo > 0.0 && o_hi > 0.0) || (o_lo < 0.0 && o_hi < 0.0) {
            continue;
        }
        let t = (o_lo / (o_lo - o_hi)).clamp(0.0, 1.0);
        let lambda = da / (da - db);
        let r = if t * side.len <= eps {
            RawRef::Corner(side.lo_corner(k))
        } else if (1.0 - t) * side.len <= eps {
            RawRef::Corner(side.hi_corner(k))
        } else {
            raw[k].push(t);
            RawRef::Side(k, raw[k].len() - 1)
        };
        points.push((lambda, r));
    }
}

/// The raw events of each side sorted and merged within ε into `events`; per side, the merged
/// index of each raw event.
fn merge_events(
    sides: &[Side; 3],
    raw: &[Vec<f64>; 3],
    eps: f64,
    events: &mut [Vec<f64>; 3],
) -> [Vec<u32>; 3] {
    let mut remap: [Vec<u32>; 3] = Default::default();
    for k in 0..3 {
        let merge = eps / sides[k].len;
        let mut order: Vec<usize> = (0..raw[k].len()).collect();
        order.sort_by(|&x, &y| raw[k][x].total_cmp(&raw[k][y]));
        remap[k] = vec![0; raw[k].len()];
        let events = &mut events[k];
        for &i in &order {
            let t = raw[k][i];
            if events.last().is_none_or(|&last: &f64| t - last > merge) {
                events.push(t);
            }
            remap[k][i] = events.len() as u32 - 1;
        }
    }
    remap
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum RawRef {
    Corner(usize),
    Side(usize, usize),
    Interior(u32),
}

fn classify_point(
    q: DVec2,
    c: &[DVec2; 3],
    sides: &[Side; 3],
    eps: f64,
    raw: &mut [Vec<f64>; 3],
    interior: &mut Vec<DVec2>,
) -> Class {
    if let Some(j) = (0..3).find(|&j| q.distance(c[j]) <= eps) {
        return Class::Corner(j);
    }
    let mut found = None;
    for (k, side) in sides.iter().enumerate() {
        if side.distance(q).abs() <= eps {
            let t = side.param(q);
            if t > 0.0 && t < 1.0 {
                // Snap to an end when the projection is within eps of it.
                if t * side.len <= eps {
                    return Class::Corner(side.lo_corner(k));
                }
                if (1.0 - t) * side.len <= eps {
                    return Class::Corner(side.hi_corner(k));
                }
                raw[k].push(t);
                found.get_or_insert(Class::OnSide(k, raw[k].len() - 1));
            }
        }
    }
    if let Some(class) = found {
        return class;
    }
    let inside = (0..3).all(|k| orient2d(coord(c[k]), coord(c[(k + 1) % 3]), coord(q)) > 0.0);
    if inside {
        interior.push(q);
        Class::Interior(interior.len() as u32 - 1)
    } else {
        Class::Outside
    }
}
