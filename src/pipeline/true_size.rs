//! Every unit at its true size: each unit's outline laid on the surface by a map local to it,
//! not by the region's chart.
//!
//! The layout chart places each unit's centre and turns it. But a chart of a curved region
//! stretches (a whole sphere's by tens of percent between its middle and its rim), so a
//! polygon placed in it at its own size lands on the surface too large or too small. Instead,
//! the faces around each unit are unfolded into a plane of their own ([`UnitMap`]), the
//! polygon is placed in that plane, and it is carried into the chart through the two maps.
//! Both maps are affine on each face, so a polygon whose edges are split where they cross the
//! faces' sides is carried exactly: the footprint on the surface is the polygon laid on the
//! unfolded faces.
//!
//! # Steps, for one unit
//!
//! 1. **Centre**: the placement's centre is located in the chart ([`ChartLocator`]): a face and
//!    barycentric weights, so a 3D point on that face.
//! 2. **Align**: the centre face is laid flat in its own plane, turned by the rotation part (the
//!    polar decomposition) of the chart's differential on it and moved so that the centre is
//!    the placement's centre. A polygon placed around the centre as the chart places it keeps
//!    its orientation, and its size becomes its size on the surface.
//! 3. **Unfold**: faces are taken nearest first (by the distance from the centre to their flat
//!    triangle), each across a side it shares with a face already laid: its third corner is
//!    placed from the corner's position relative to that side in 3D, on the far side. A corner
//!    laid already keeps its place, so the map is continuous. This is an isometry wherever the
//!    surface is developable (a plate, a faceted cylinder or cone, a fold between faces); where
//!    it is curved, the faces laid last absorb the curvature enclosed, as in the discrete
//!    exponential map. A side is crossed only where the chart is continuous across it (a
//!    seam of a periodic chart is, with the UV shifted by the period), so growth stops at the
//!    region's border and at the chart's cuts; it stops beyond the unit's reach.
//! 4. **Carry**: each ring edge is split at the flat sides it crosses, and each point is mapped
//!    through the face that holds it; a point beyond the laid faces (a unit cut by the region's
//!    border) through the nearest laid face, extended.
//!
//! A unit that a cut of the chart runs under (its faces lie on more than one sheet of the
//! chart, or the cut ends under it, so that two faces of one sheet disagree on their shared
//! side) is carried face by face instead ([`by_face`]): its pieces on the laid faces, each
//! mapped exactly, unioned in the chart, so both sides of the cut get their part, whole.
//!
//! A unit whose surroundings cannot be unfolded keeps the chart's polygon ([`lay`] counts
//! them): a laid face turned over or stretched to under half or over twice its area (a unit
//! wrapped round a bend tighter than itself), or more than [`MAX_FACES`] faces within reach.
//!
//! # Complexity
//!
//! Per unit, O(f log f) for the f faces within its reach, plus O(n + c) for outlines of n
//! vertices crossing c sides. Units are independent and laid in parallel.
//!
//! # References
//!
//! - R. Schmidt, C. Grimm, B. Wyvill, "Interactive decal compositing with discrete exponential
//!   maps", ACM SIGGRAPH 2006 (local maps around a point for placing decals on a surface).

use super::surface::{ChartLocator, TriangleGrid, weights};
use crate::mesh::adjacency::Adjacency;
use crate::mesh::{Mesh, Vec3};
use crate::param::{Chart, ChartIndex};
use crate::pattern::Layout;
use crate::shape::PolygonWithHoles;
use glam::{DMat2, DVec2};
use growth::Growth;
use rayon::prelude::*;
use rustc_hash::FxHashMap;
use std::cmp::Ordering;

/// The most faces one unit's map may unfold; a unit needing more keeps the chart's polygon.
pub const MAX_FACES: usize = 200_000;

/// How far past the outline's farthest point (as a fraction of that distance) faces are
/// unfolded, so that every outline point lies on a laid face.
const REACH_MARGIN: f64 = 0.05;

/// The chart and the mesh around the units.
#[derive(Clone, Copy)]
pub struct Surroundings<'a> {
    pub mesh: &'a Mesh,
    pub adjacency: &'a Adjacency,
    pub chart: &'a Chart,
    pub index: &'a ChartIndex,
    pub locator: &'a ChartLocator,
}

/// Every placement's polygons (`outlines[k]` of placement `k`, placed around its centre in the
/// chart as [`crate::pattern::outlines`] places them) laid at their true size, and the number
/// of placements that kept the chart's polygons because their surroundings could not be
/// unfolded.
pub fn lay(
    around: Surroundings,
    layout: &Layout,
    outlines: Vec<Vec<PolygonWithHoles>>,
) -> (Vec<Vec<PolygonWithHoles>>, usize) {
    let laid: Vec<(Vec<PolygonWithHoles>, bool)> = (layout.placements.par_iter())
        .zip(outlines.into_par_iter())
        .map(|(p, polys)| match lay_one(around, p.center, &polys) {
            Some(laid) => (laid, true),
            None => (polys, false),
        })
        .collect();
    let kept = laid.iter().filter(|(_, ok)| !ok).count();
    (laid.into_iter().map(|(polys, _)| polys).collect(), kept)
}

/// One placement's polygons, placed around `center` in the chart, laid at their true size as
/// [`lay`] lays each; `None` when its surroundings cannot be unfolded (then [`lay`] keeps the
/// chart's polygons). It reads only `around`, `center` and `polys`.
pub fn lay_one(
    around: Surroundings,
    center: DVec2,
    polys: &[PolygonWithHoles],
) -> Option<Vec<PolygonWithHoles>> {
    let reach = (polys.iter())
        .flat_map(|poly| poly.outer.iter().chain(poly.holes.iter().flatten()))
        .map(|q| q.distance(center))
        .fold(0.0, f64::max);
    let map = UnitMap::new(around, center, reach * (1.0 + REACH_MARGIN))?;
    Some(polys.iter().flat_map(|poly| map.carry(poly)).collect())
}

/// One face laid flat: its corners in the unit's plane and in the chart (shifted by whole
/// periods to agree with its neighbours'), in the order of `mesh.triangles[face]`.
#[derive(Clone, Copy, Debug)]
struct Laid {
    flat: [DVec2; 3],
    uv: [DVec2; 3],
    /// The sheet of the chart the face was laid in: faces reached from one another across
    /// sides where the chart is continuous share one; see [`UnitMap::carry`].
    sheet: usize,
}

/// The map of one unit's surroundings: faces laid flat around its centre, each with its chart
/// UV; see the [module documentation](self).
pub struct UnitMap {
    faces: Vec<Laid>,
    grid: TriangleGrid,
    /// How many sheets the faces were laid in (sheet 0 holds the centre).
    sheets: usize,
    /// Whether a cut of the chart runs between two faces of one sheet (it ends under the
    /// unit: the faces on its two sides were reached from one another round its end).
    cut_inside: bool,
}

/// A face waiting to be laid, nearest first.
struct Candidate {
    distance: f64,
    entry: usize,
    /// The UV shift that makes the face agree with the face it was reached from.
    shift: DVec2,
    /// The sheet it was reached in (a new one across a cut of the chart).
    sheet: usize,
}

impl PartialEq for Candidate {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Candidate {}
impl PartialOrd for Candidate {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Candidate {
    fn cmp(&self, other: &Self) -> Ordering {
        other.distance.total_cmp(&self.distance)
    }
}

impl UnitMap {
    /// The map around the chart point `center`, unfolded out to `reach` (in the chart's
    /// measure, which the unfolded plane shares near the centre); `None` where the surroundings
    /// cannot be unfolded (see the [module documentation](self)).
    pub fn new(around: Surroundings, center: DVec2, reach: f64) -> Option<UnitMap> {
        let (chart, locator) = (around.chart, around.locator);
        let at = locator.locate(chart, center)?;
        let corners = around.mesh.corners(chart.faces[at.entry] as usize);
        let [w0, w1, w2] = at.weights;
        let point = corners[0] * w0 + corners[1] * w1 + corners[2] * w2;
        let uv0 = chart.corner_uv[at.entry].map(|q| q - at.shift);
        let flat0 = align(corners, point, uv0, center)?;
        let mut growth = Growth::new(around, center);
        growth.heap.push(Candidate {
            distance: 0.0,
            entry: at.entry,
            shift: at.shift,
            sheet: 0,
        });
        let mut first = Some(flat0);
        while let Some(candidate) = growth.heap.pop() {
            if candidate.distance > reach {
                break;
            }
            if growth.laid_entry.contains_key(&candidate.entry) {
                continue;
            }
            growth.lay(candidate, first.take())?;
            if growth.faces.len() > MAX_FACES {
                return None;
            }
        }
        Some(growth.finish())
    }

    /// Whether a cut of the chart runs under the unit, so that [`UnitMap::carry`] carries
    /// it face by face.
    pub fn under_a_cut(&self) -> bool {
        self.sheets > 1 || self.cut_inside
    }

    /// `poly`, placed in this unit's plane, carried into the chart.
    ///
    /// On one sheet without a cut, the outline is split at the laid faces' sides and each
    /// piece carried through the face that holds it (through the nearest face, extended,
    /// beyond them: a unit cut by the region's border). A unit that a cut of the chart runs
    /// under is carried face by face ([`by_face`]): one polygon for each side of the cut, or
    /// one notched along the slit where the cut ends under the unit, so the imprint sees
    /// each crossing of the cut from both sides, at the same point of the mesh edge.
    pub fn carry(&self, poly: &PolygonWithHoles) -> Vec<PolygonWithHoles> {
        if self.under_a_cut() {
            return self.carry_by_face(poly);
        }
        let ring = |r: &[DVec2]| self.carry_ring(&self.pieces(r));
        vec![PolygonWithHoles {
            outer: ring(&poly.outer),
            holes: poly.holes.iter().map(|h| ring(h)).collect(),
        }]
    }

    /// A closed ring's edges split where they cross the laid faces' sides, in order: each
    /// piece's starting point and middle, with the laid face that holds it (`None` beyond
    /// them).
    fn pieces(&self, ring: &[DVec2]) -> Vec<Piece> {
        let mut out = Vec::with_capacity(ring.len());
        for (i, &a) in ring.iter().enumerate() {
            let b = ring[(i + 1) % ring.len()];
            let mut cuts: Vec<(f64, usize)> = Vec::new();
            for face in self.grid.near_box(a.min(b), a.max(b)) {
                let face = face as usize;
                if let Some((t0, t1)) = clip(a, b, &self.faces[face].flat) {
                    cuts.push((t0, face));
                    cuts.push((t1, face));
                }
            }
            cuts.sort_by(|x, y| x.0.total_cmp(&y.0));
            let mut breaks: Vec<f64> = vec![0.0];
            for &(t, _) in &cuts {
                if t > breaks.last().copied().unwrap_or(0.0) + 1e-12 && t < 1.0 - 1e-12 {
                    breaks.push(t);
                }
            }
            out.extend((breaks.iter().enumerate()).map(|(k, &t)| {
                let next = breaks.get(k + 1).copied().unwrap_or(1.0);
                let middle = a.lerp(b, 0.5 * (t + next));
                let holder = (cuts.iter())
                    .find(|&&(_, f)| contains(&self.faces[f].flat, middle))
                    .map(|&(_, f)| f);
                Piece {
                    start: a.lerp(b, t),
                    middle,
                    holder,
                }
            }));
        }
        out
    }

    /// A closed ring, as its [`UnitMap::pieces`], carried into the chart through the faces that
    /// hold its pieces (all on one sheet).
    fn carry_ring(&self, pieces: &[Piece]) -> Vec<DVec2> {
        (pieces.iter())
            .map(|piece| {
                let face = (piece.holder).unwrap_or_else(|| self.nearest(piece.middle));
                self.through(face, piece.start)
            })
            .collect()
    }

    /// `p` mapped through laid face `face`'s affine map (extended beyond the face).
    fn through(&self, face: usize, p: DVec2) -> DVec2 {
        let laid = &self.faces[face];
        match weights(&laid.flat, p) {
            Some([w0, w1, w2]) => laid.uv[0] * w0 + laid.uv[1] * w1 + laid.uv[2] * w2,
            None => laid.uv[0],
        }
    }

    /// The laid face nearest to `p`.
    fn nearest(&self, p: DVec2) -> usize {
        (0..self.faces.len())
            .min_by(|&i, &j| {
                let d = |f: usize| triangle_distance(p, self.faces[f].flat);
                d(i).total_cmp(&d(j))
            })
            .unwrap_or(0)
    }
}

/// A piece of a ring's edge between two crossings of laid faces' sides.
struct Piece {
    start: DVec2,
    middle: DVec2,
    /// The laid face that holds it, if any.
    holder: Option<usize>,
}

/// The sheets of a unit's map, joined where they meet across a side on which the chart is
/// continuous (a union–find of sheet numbers).
#[derive(Default)]
struct Sheets {
    parent: Vec<usize>,
}

impl Sheets {
    /// A new sheet's number.
    fn add(&mut self) -> usize {
        self.parent.push(self.parent.len());
        self.parent.len() - 1
    }

    /// The number that stands for `sheet` and every sheet joined to it.
    fn root(&self, mut sheet: usize) -> usize {
        while self.parent[sheet] != sheet {
            sheet = self.parent[sheet];
        }
        sheet
    }

    /// Makes `a` and `b` one sheet; the lower root stands for both, so sheet 0 stays the
    /// centre's.
    fn join(&mut self, a: usize, b: usize) {
        let (a, b) = (self.root(a), self.root(b));
        self.parent[a.max(b)] = a.min(b);
    }
}

/// The centre face laid flat: its corners in its own plane around `point`, turned by the
/// rotation part of the chart's map on it and moved so that `point` is at `center`. `None` for
/// a degenerate face.
fn align(corners: [Vec3; 3], point: Vec3, uv: [DVec2; 3], center: DVec2) -> Option<[DVec2; 3]> {
    let e1 = (corners[1] - corners[0]).normalize_or_zero();
    let n = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
    let e2 = n.cross(e1).normalize_or_zero();
    if e1 == Vec3::ZERO || e2 == Vec3::ZERO {
        return None;
    }
    let local = corners.map(|c| DVec2::new((c - point).dot(e1), (c - point).dot(e2)));
    let flat_edges = DMat2::from_cols(local[1] - local[0], local[2] - local[0]);
    let uv_edges = DMat2::from_cols(uv[1] - uv[0], uv[2] - uv[0]);
    if flat_edges.determinant() == 0.0 {
        return None;
    }
    let j = uv_edges * flat_edges.inverse();
    // The rotation nearest to J = [[a, b], [c, d]] (columns x_axis, y_axis) turns by
    // atan2(c − b, a + d).
    let angle = (j.x_axis.y - j.y_axis.x).atan2(j.x_axis.x + j.y_axis.y);
    let turn = DVec2::from_angle(angle);
    Some(local.map(|q| center + turn.rotate(q)))
}

/// The flat triangle of a face whose corners `tri` are laid or about to be: a corner not yet
/// in `flat` is unfolded across the side of the other two; `None` when fewer than two are laid.
fn place(mesh: &Mesh, tri: [u32; 3], flat: &FxHashMap<u32, DVec2>) -> Option<[DVec2; 3]> {
    let known = tri.map(|v| flat.get(&v).copied());
    let missing: Vec<usize> = (0..3).filter(|&k| known[k].is_none()).collect();
    match missing.as_slice() {
        [] => Some(known.map(|q| q.unwrap_or_default())),
        [k] => {
            let k = *k;
            let (i, j) = ((k + 1) % 3, (k + 2) % 3);
            let (pi, pj, pk) = (
                mesh.positions[tri[i] as usize],
                mesh.positions[tri[j] as usize],
                mesh.positions[tri[k] as usize],
            );
            let (fi, fj) = (known[i]?, known[j]?);
            let edge = pj - pi;
            let len2 = edge.length_squared();
            if len2 == 0.0 {
                return None;
            }
            let t = (pk - pi).dot(edge) / len2;
            let h = (pk - pi - edge * t).length() / len2.sqrt();
            // Corners i, j, k run counter-clockwise, so k lies left of i → j.
            let e = fj - fi;
            let mut out = [DVec2::ZERO; 3];
            out[i] = fi;
            out[j] = fj;
            out[k] = fi + e * t + e.perp() * h;
            Some(out)
        }
        _ => None,
    }
}

/// Whether a face laid flat as `flat` keeps its orientation and between half and twice its
/// area.
fn well_laid(corners: [Vec3; 3], flat: [DVec2; 3]) -> bool {
    let area = (corners[1] - corners[0])
        .cross(corners[2] - corners[0])
        .length();
    let flat_area = (flat[1] - flat[0]).perp_dot(flat[2] - flat[0]);
    area > 0.0 && flat_area > 0.5 * area && flat_area < 2.0 * area
}

/// The UV shift that carries the face `tri` (chart corners `uv`) onto the laid side whose two
/// vertices have the laid UVs `side`: a whole number of periods on a periodic chart, zero
/// otherwise; `None` when the chart is not continuous across that side (a cut).
fn continuation(
    chart: &Chart,
    tri: [u32; 3],
    uv: [DVec2; 3],
    side: [(u32, DVec2); 2],
) -> Option<DVec2> {
    let at = |v: u32| tri.iter().position(|&w| w == v).map(|k| uv[k]);
    let (ga, gb) = (at(side[0].0)?, at(side[1].0)?);
    let (ua, ub) = (side[0].1, side[1].1);
    let shift = match chart.period.filter(|t| t.length_squared() > 0.0) {
        Some(t) => t * ((ga - ua).dot(t) / t.length_squared()).round(),
        None => DVec2::ZERO,
    };
    let tolerance = 1e-4 * ua.distance(ub);
    ((ga - shift).distance(ua) <= tolerance && (gb - shift).distance(ub) <= tolerance)
        .then_some(shift)
}

/// The distance from `p` to the triangle `t` (zero inside).
fn triangle_distance(p: DVec2, t: [DVec2; 3]) -> f64 {
    if contains(&t, p) {
        return 0.0;
    }
    (0..3)
        .map(|k| {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let e = b - a;
            let s = ((p - a).dot(e) / e.length_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
            p.distance(a + e * s)
        })
        .fold(f64::INFINITY, f64::min)
}

/// Whether the counter-clockwise triangle `t` holds `p` (its sides included, to rounding).
fn contains(t: &[DVec2; 3], p: DVec2) -> bool {
    weights(t, p).is_some_and(|w| w.iter().all(|&x| x >= -1e-12))
}

/// The part `[t0, t1]` of the segment `a → b` (t in 0..=1) inside the counter-clockwise
/// triangle `t`, if any.
fn clip(a: DVec2, b: DVec2, t: &[DVec2; 3]) -> Option<(f64, f64)> {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for k in 0..3 {
        let (p, q) = (t[k], t[(k + 1) % 3]);
        let e = q - p;
        // Left of p → q is inside: s(t) = e × (x(t) − p) ≥ 0.
        let s0 = e.perp_dot(a - p);
        let s1 = e.perp_dot(b - p);
        if s0 < 0.0 && s1 < 0.0 {
            return None;
        }
        if s0 < 0.0 {
            t0 = t0.max(s0 / (s0 - s1));
        } else if s1 < 0.0 {
            t1 = t1.min(s0 / (s0 - s1));
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

mod by_face;
mod growth;
#[cfg(test)]
mod tests;
