//! A line of two units on a closed shape made a whole ring: the units continued along the
//! surface's straightest geodesic through them, round the shape and back.
//!
//! A line in a chart that does not wrap (the disc cut from a sphere, a torus or a ball) stops
//! at the chart's border, which means nothing on the surface: two units on a ball's equator
//! gave a short line in a disc, never the ring round the ball that the user means. So when the
//! pattern is a line of two units that the region's chart does not wrap, [`band`] traces the
//! geodesic from the first unit through the second ([`crate::mesh::geodesic`]): it is aimed
//! by shooting (the direction turned until the path passes through the second unit), then run
//! on. If it comes back past the first unit, running the way it left (within [`CLOSING`] of
//! the spacing and [`CLOSING_DEGREES`]: straightest geodesics on a faceted surface drift), the
//! texture's region becomes the band of faces along that path, closed by the step back to the
//! first unit, as wide as the units and a margin. The band charts as an annulus with a
//! period, so the line wraps and snaps to a whole number of units round, as on a cylinder's
//! side: a great circle on a sphere, either circle of a torus.
//!
//! The trace stays in the region, and for `auto` (whose region may be a disc of a smooth shape
//! round the units) on faces that meet at under [`SMOOTH_DEGREES`], so that it never turns
//! over a crease onto another face of a part.
//!
//! # Complexity
//!
//! O(k) for the k faces the path crosses, one trace per aim (at most [`AIM_STEPS`]) and one
//! round, plus O(b) for the b faces of the band.

use super::PipelineError;
use super::plan::{Charted, Selected, Unit, map_into};
use super::report::Timings;
use super::stage::TextureJob;
use super::surface::ChartLookup;
use crate::hints::Region;
use crate::mesh::adjacency::Adjacency;
use crate::mesh::bvh::ClosestPoint;
use crate::mesh::geodesic::{self, Stop, Trace};
use crate::mesh::{Mesh, Vec3};
use crate::param::{self, ChartOptions};
use crate::region;
use crate::vocab::Pattern;
use std::collections::VecDeque;
use std::sync::Arc;
use std::time::Instant;

/// How many shots aim the geodesic at the second unit.
pub const AIM_STEPS: usize = 6;
/// How far, in degrees, the path's direction may differ from its start where it comes back.
pub const CLOSING_DEGREES: f64 = 5.0;
/// For an `auto` region, the largest bend between faces the trace crosses, in degrees.
pub const SMOOTH_DEGREES: f64 = 30.0;
/// How far the path may pass from the second unit (a fraction of the spacing) and still run
/// through it.
const THROUGH: f64 = 0.1;
/// How far the path may come back past the first unit (a fraction of the spacing) and still
/// close.
const CLOSING: f64 = 0.6;

/// A line of two units that its chart does not wrap, made a whole ring where the surface's
/// geodesic through them closes ([`band`]): the region becomes the band along it, charted with
/// a period. Anything else is returned as it came.
///
/// # Errors
/// [`PipelineError::Point`] as [`super::plan::chart`] (the band holds both units, so only in theory).
pub(super) fn round_a_closed_shape(
    mesh: &Mesh,
    job: &TextureJob,
    unit: &Unit,
    charted: Charted,
    timings: &mut Timings,
) -> Result<Charted, PipelineError> {
    let texture = job.texture;
    if !is_an_open_line_of_two(job, &charted) {
        return Ok(charted);
    }
    let t = Instant::now();
    let selected = &charted.selected;
    let (adjacency, points) = (&selected.projected.adjacency, &selected.projected.points);
    let member = {
        let mut m = vec![false; mesh.triangles.len()];
        for &f in &selected.faces {
            m[f as usize] = true;
        }
        m
    };
    let auto = matches!(texture.region, Region::Auto { .. });
    let stay = |g: u32| auto || member[g as usize];
    let largest_scale = (texture.demonstration.iter())
        .map(|d| d.scale)
        .fold(0.0, f64::max);
    let half_width = RING_BAND_MARGIN * 0.5 * (unit.hi - unit.lo).length() * largest_scale;
    let extent = mesh.bounds().diagonal();
    let Some(band) = band(
        mesh,
        adjacency,
        [&points[0], &points[1]],
        half_width,
        extent,
        &stay,
        auto,
    ) else {
        return Ok(charted);
    };
    // A band's borders are its faces' jagged edges, and off a surface of revolution's
    // meridian they turn (a torus' tube circle: a band is wider on the outside than on the
    // inside), so it is wrapped with a period unless it turns far more than a cone's side.
    let chart_options = ChartOptions {
        avoid: Some(points[0].point),
        taper_angle: RING_TAPER,
        ..ChartOptions::DEFAULT
    };
    let wrapped = param::chart(mesh, &band.faces, &chart_options)
        .ok()
        .filter(|c| c.period.is_some());
    timings.chart += t.elapsed().as_secs_f64();
    let Some(wrapped) = wrapped else {
        return Ok(charted);
    };
    let method = format!(
        "{} (a band along the closed geodesic through units 0 and 1, {:.2} mm round)",
        selected.report.method,
        band.length / job.per_mm
    );
    let report = region::report(mesh, adjacency, &band.faces, method);
    let Charted { selected, .. } = charted;
    let selected = Selected {
        projected: selected.projected,
        faces: band.faces,
        report,
    };
    let lookup = Arc::new(ChartLookup::new(&wrapped, mesh.triangles.len()));
    map_into(mesh, job, unit, selected, wrapped, lookup)
}

/// Whether `job` demonstrates a line of two units (no stroke, no count) that `charted`'s chart
/// does not wrap. A line wraps a periodic chart when it runs more round it than across it (as
/// `pattern::lattice` decides); one across it (round a torus' tube chart, along the tube)
/// does not.
fn is_an_open_line_of_two(job: &TextureJob, charted: &Charted) -> bool {
    let texture = job.texture;
    let line_of_two = texture.demonstration.len() == 2
        && matches!(texture.pattern, Pattern::Auto | Pattern::Line)
        && texture.stroke.is_none()
        && texture.count.is_none();
    let wraps = |t: glam::DVec2| {
        let a = charted.uv[1].1 - charted.uv[0].1;
        let a = a - t * (a.dot(t) / t.length_squared()).round();
        a.dot(t.normalize()).abs() >= a.perp_dot(t.normalize()).abs()
    };
    line_of_two && !charted.chart.period.is_some_and(wraps)
}

/// How much a ring band's borders may turn (radians of total geodesic curvature) and still be
/// wrapped with a period ([`ChartOptions::taper_angle`]).
const RING_TAPER: f64 = 0.5;

/// The ring band's half-width, in units of the unit's half-diagonal: room for the unit turned
/// any way, and for the path's drift where it comes back past the first unit.
const RING_BAND_MARGIN: f64 = 3.0;

/// A closed geodesic through two units and the faces along it.
#[derive(Clone, Debug)]
pub struct Band {
    /// The faces within the band's half-width of the path.
    pub faces: Vec<u32>,
    /// The path's length round.
    pub length: f64,
}

/// The band along the closed geodesic through the units at `first` and `second`, `half_width`
/// to each side, crossing only faces `stay` accepts (and, when `smooth`, bends under
/// [`SMOOTH_DEGREES`]); `None` when that geodesic does not close. `extent` bounds the path's length: a path longer
/// than `4 · extent` is taken as not closing.
pub fn band(
    mesh: &Mesh,
    adjacency: &Adjacency,
    [first, second]: [&ClosestPoint; 2],
    half_width: f64,
    extent: f64,
    stay: &dyn Fn(u32) -> bool,
    smooth: bool,
) -> Option<Band> {
    let normal = |f: u32| mesh.face_cross(f as usize).normalize_or_zero();
    let cos_smooth = SMOOTH_DEGREES.to_radians().cos();
    let chord = second.point - first.point;
    let gap = chord.length();
    if gap == 0.0 {
        return None;
    }
    let n0 = normal(first.face);
    let start = (chord - n0 * chord.dot(n0)).normalize_or_zero();
    if start == Vec3::ZERO {
        return None;
    }
    let shoot = |angle: f64, length: f64| -> Trace {
        let (s, c) = angle.sin_cos();
        let d = start * c + n0.cross(start) * s;
        geodesic::trace(
            mesh,
            adjacency,
            first.face,
            first.point,
            d,
            length,
            |f, g| stay(g) && (!smooth || normal(f).dot(normal(g)) >= cos_smooth),
        )
    };
    // The signed miss beside `target` (left of the path positive) where the path shot at
    // `angle` first passes it after running `after`, and the length there.
    let miss = |angle: f64, target: Vec3, after: f64, near: f64, length: f64| {
        let trace = shoot(angle, length);
        let (q, along, d, face) = closest(&trace, target, after, near)?;
        let left = normal(face).cross(d);
        Some(((target - q).dot(left), along))
    };
    // Aim: turn the start until the path runs through the second unit.
    let through_second = |angle: f64| miss(angle, second.point, 0.0, 1.5 * gap, 3.0 * gap);
    let (_, spacing) = through_second(0.0)?;
    let (missed, angle) = secant(0.0, gap, &|a| through_second(a).map(|m| m.0))?;
    if missed > THROUGH * spacing {
        return None;
    }
    // Round: the path must come back past the first unit, running the way it left. A faceted
    // surface's straightest geodesics drift (a torus' tube circle by half a spacing in a
    // turn), so it need only come within [`CLOSING`] spacings; the band is grown round the
    // path closed by the step from where it came back to the first unit, and its chart's
    // period makes the ring exact.
    let round = 4.0 * extent;
    let trace = shoot(angle, round);
    if trace.stop == Stop::Limit {
        return None;
    }
    let (q, along, d, _) = closest(&trace, first.point, 2.0 * spacing, spacing)?;
    // Directions compared in the first face's plane (the face it comes back on may be
    // tilted from it by a facet's bend).
    let leaving = trace.stations.first()?.direction;
    let back = (d - n0 * d.dot(n0)).normalize_or_zero();
    if q.distance(first.point) > CLOSING * spacing
        || back.angle_between(leaving).to_degrees() > CLOSING_DEGREES
    {
        return None;
    }
    let closed = ClosedPath {
        trace: &trace,
        along,
        back_at: q,
        start: first.point,
    };
    Some(closed.band(mesh, adjacency, half_width, stay))
}

/// A traced path that came back near its start: its stations up to `along`, then the point
/// `back_at` where it passed the start, closed by the step back to `start`.
struct ClosedPath<'a> {
    trace: &'a Trace,
    along: f64,
    back_at: Vec3,
    start: Vec3,
}

impl ClosedPath<'_> {
    /// The faces within `half_width` of the closed path (those that `stay` admits) and its
    /// length.
    fn band(
        &self,
        mesh: &Mesh,
        adjacency: &Adjacency,
        half_width: f64,
        stay: &dyn Fn(u32) -> bool,
    ) -> Band {
        let stations = || (self.trace.stations.iter()).take_while(|s| s.length <= self.along);
        let path: Vec<Vec3> = stations()
            .map(|s| s.point)
            .chain([self.back_at, self.start])
            .collect();
        let seeds: Vec<u32> = stations().map(|s| s.face).collect();
        Band {
            faces: along_path(mesh, adjacency, &path, &seeds, half_width, stay),
            length: self.along + self.back_at.distance(self.start),
        }
    }
}

/// The angle near `start` where `miss` (a signed distance, from a path of scale `scale`)
/// is least by the secant method in at most [`AIM_STEPS`] steps, and that least |miss|;
/// `None` when `miss` is undefined at `start`.
fn secant(start: f64, scale: f64, miss: &dyn Fn(f64) -> Option<f64>) -> Option<(f64, f64)> {
    let (mut a0, mut m0) = (start, miss(start)?);
    let mut best = (m0.abs(), a0);
    let mut a1 = a0 + m0 / scale;
    for _ in 0..AIM_STEPS {
        let Some(m1) = miss(a1) else { break };
        if m1.abs() < best.0 {
            best = (m1.abs(), a1);
        }
        if m1.abs() <= 1e-9 * scale || m1 == m0 {
            break;
        }
        let next = a1 - m1 * (a1 - a0) / (m1 - m0);
        (a0, m0, a1) = (a1, m1, next);
    }
    Some(best)
}

/// Where `trace` first passes close to `p` after running `after`: the point of least distance
/// of the first stretch of the path within `near` of `p`, the length there, the direction and
/// the face; `None` if it never comes within `near`.
fn closest(trace: &Trace, p: Vec3, after: f64, near: f64) -> Option<(Vec3, f64, Vec3, u32)> {
    let mut best: Option<(f64, Vec3, f64, Vec3, u32)> = None;
    for w in trace.stations.windows(2) {
        let (s, e) = (w[0], w[1]);
        if e.length <= after {
            continue;
        }
        let from = (after - s.length).max(0.0);
        let t = (p - s.point)
            .dot(s.direction)
            .clamp(from, (e.length - s.length).max(from));
        let q = s.point + s.direction * t;
        let dist = q.distance(p);
        match best {
            None if dist < near => best = Some((dist, q, s.length + t, s.direction, s.face)),
            Some((b, ..)) if dist < b => best = Some((dist, q, s.length + t, s.direction, s.face)),
            Some(_) => break,
            None => {}
        }
    }
    best.map(|(_, q, l, d, f)| (q, l, d, f))
}

/// The faces within `half_width` of the closed polyline `path` (3D, its last point its first),
/// grown from `seeds` (the faces it crosses) across sides into faces `stay` accepts.
fn along_path(
    mesh: &Mesh,
    adjacency: &Adjacency,
    path: &[Vec3],
    seeds: &[u32],
    half_width: f64,
    stay: &dyn Fn(u32) -> bool,
) -> Vec<u32> {
    let segments = path.len().saturating_sub(1).max(1);
    let distance = |p: Vec3, k: usize| {
        let (a, b) = (path[k % segments], path[(k % segments) + 1]);
        let e = b - a;
        let t = ((p - a).dot(e) / e.length_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
        p.distance(a + e * t)
    };
    // From segment `k`, the nearest segment to `p` by walking both ways while it gets nearer.
    let nearest = |p: Vec3, k: usize| -> (usize, f64) {
        let mut best = (k, distance(p, k));
        for step in [1, segments - 1] {
            let mut j = k;
            loop {
                let next = (j + step) % segments;
                let d = distance(p, next);
                if d >= best.1 {
                    break;
                }
                best = (next, d);
                j = next;
            }
        }
        best
    };
    let reach = |f: u32| {
        let [a, b, c] = mesh.corners(f as usize);
        let centre = (a + b + c) / 3.0;
        let radius = centre
            .distance(a)
            .max(centre.distance(b))
            .max(centre.distance(c));
        (centre, radius)
    };
    let mut segment_of = rustc_hash::FxHashMap::default();
    let mut queue = VecDeque::new();
    for (k, &f) in seeds.iter().enumerate() {
        if segment_of.insert(f, k.min(segments - 1)).is_none() {
            queue.push_back(f);
        }
    }
    while let Some(f) = queue.pop_front() {
        let k = segment_of[&f];
        for g in adjacency.neighbours(f) {
            if g == crate::mesh::adjacency::NO_FACE || segment_of.contains_key(&g) || !stay(g) {
                continue;
            }
            let (centre, radius) = reach(g);
            let (j, d) = nearest(centre, k);
            if d - radius <= half_width {
                segment_of.insert(g, j);
                queue.push_back(g);
            }
        }
    }
    let mut faces: Vec<u32> = segment_of.into_keys().collect();
    faces.sort_unstable();
    faces
}
