//! Grids and scatter grown on the surface itself, where the region's chart distorts too much
//! for a lattice laid in its UV.
//!
//! A lattice laid in one chart's UV is as even as the chart is isometric. On a closed shape
//! (a whole sphere, a whole bunny) no chart is: the disc a sphere is cut to stretches by tens
//! of percent between its middle and its rim, so a grid of 3 mm steps in UV had neighbours 2.0
//! to 4.4 mm apart on the surface, and units could not cross the chart's cuts, so a band along
//! each cut stayed empty. Here the pattern is grown locally, as the paper suggests: every step
//! is taken on the surface, and the chart only tells each new centre its UV and orientation.
//!
//! # Method
//!
//! 1. **Frame**: the first demonstrated unit's surface point, and the demonstrated steps as
//!    tangent vectors there: the chords to the second (and third) unit projected onto its
//!    face's plane, at the chords' lengths.
//! 2. **Grow** (a grid): an advancing front, first in first out from the first unit. Each
//!    centre takes its four steps (`±a`, `±b`): each a straightest geodesic of the step's
//!    length ([`crate::mesh::geodesic`]) inside the region, across the chart's cuts. Both step
//!    vectors are carried along by parallel transport (a geodesic keeps its angle with every
//!    parallel field, and the tracer unfolds the direction across every side, so the angle of
//!    each step with the path is kept). A new centre is accepted unless an accepted one lies
//!    nearer than [`REJECT`] times the lattice's shortest vector (a spatial hash of cell that
//!    length; centres whose normals differ by more than [`FACING_DEGREES`] do not count, so
//!    the far side of a thin wall is not "near").
//! 3. **Scatter** is Bridson's Poisson disc on the surface: a random active centre tries
//!    [`super::scatter::TRIES`] geodesic steps in random directions, of lengths between
//!    [`SCATTER_NEAR`] and [`SCATTER_FAR`] demonstrated spacings, each accepted when no centre
//!    lies nearer than [`SCATTER_NEAR`]; random numbers from SplitMix64 with the pattern's
//!    seed. (Flat scatter's annulus of `r` to `2r` would leave neighbours up to twice the
//!    spacing apart; this band keeps them within 10% of it.)
//! 4. **Fill**: where the fronts have met and left a hole, every region vertex and face
//!    centroid (in the region's order) farther than the least allowed distance from every
//!    centre becomes a centre, its frame that of its nearest centre laid onto its face; so
//!    no hole on the surface is wider than twice that distance.
//! 5. **Chart**: each centre's UV is its face's chart corners weighted by its barycentric
//!    coordinates; its rotation is the UV direction of its transported first step plus the
//!    demonstrated rotation and the progression by its lattice index. The units are then kept
//!    or dropped like any others (`keep`). The lattice goes on across the chart's cuts, and a
//!    unit may cross one, or stand over a cut's end (the gallery sphere's pole): its outline
//!    is laid on both sides of the cut by its own map (`pipeline::true_size`), whole, so no
//!    band along a cut stays empty.
//!
//! A lattice cannot close seamlessly over a curved closed surface (a square grid on a sphere
//! needs defects: its Euler characteristic is 2), so where two fronts meet the rows disagree.
//! No centre there is nearer than [`REJECT`] steps to another, and the fill leaves no hole
//! wider than twice that: the report gives the largest empty disc centred on a region vertex,
//! in spacings, and says that it lies where the fronts meet.
//!
//! # When
//!
//! [`reason`]: only on a chart without a period, without a `count`, and where the chart is
//! closed (no border: a whole sphere, torus or bunny) or its area distortion (the 95th
//! percentile of `|ln(uv area / area)|`) exceeds [`super::PatternOptions::grow_area_error`].
//! Flat and developable regions keep the lattice laid in the chart, exactly as before.
//!
//! # Complexity
//!
//! O(n · k) for n centres and geodesic steps across k faces each, plus O(n) hash look-ups;
//! locating the demonstrated units and measuring the largest gap is linear in the region.
//!
//! # References
//!
//! - K. Polthier, M. Schmies, "Straightest geodesics on polyhedral surfaces", 1998 (the
//!   tracer and its parallel transport).
//! - R. Bridson, "Fast Poisson Disk Sampling in Arbitrary Dimensions", SIGGRAPH sketches, 2007.
//! - R. Suzuki et al., "Autocomplete Textures for 3D Printing" (the limitation of one global
//!   chart, and the remedy of working locally).

use super::PatternError;
use super::generator::{Context, Generation, ReportPart};
use super::lattice::Candidate;
use super::scatter::{SplitMix64, TRIES};
use crate::mesh::adjacency::Adjacency;
use crate::mesh::geodesic::{self, Stop};
use crate::mesh::{Mesh, Vec3};
use crate::param::{Chart, ChartIndex, TopologyKind};
use fill::{fill, gap_note, too_many};
use glam::DVec2;
use rustc_hash::FxHashMap;
use std::collections::VecDeque;

mod fill;

/// A grid's new centre is refused when an accepted one lies nearer than this fraction of the
/// lattice's shortest vector.
pub const REJECT: f64 = 0.95;
/// No two scattered centres are nearer than this many demonstrated spacings.
pub const SCATTER_NEAR: f64 = 0.97;
/// A scattered centre grows from another at a distance between [`SCATTER_NEAR`] and this many
/// demonstrated spacings.
pub const SCATTER_FAR: f64 = 1.07;
/// Centres whose normals differ by more than this many degrees never refuse each other (the
/// two sides of a thin wall).
pub const FACING_DEGREES: f64 = 120.0;

/// Why the pattern is grown on the surface rather than laid in the chart; `None` where the
/// chart's lattice is kept (see the [module documentation](self)).
pub fn reason(chart: &Chart, count: bool, grow_area_error: f64) -> Option<String> {
    if chart.period.is_some() || count {
        return None;
    }
    let report = &chart.report;
    let closed = matches!(
        report.topology,
        TopologyKind::Closed | TopologyKind::Handles { loops: 0, .. }
    );
    if closed {
        return Some(
            "grown on the surface: the region is closed, so its chart is cut open and distorts"
                .into(),
        );
    }
    let area = report.area_error.p95;
    (area > grow_area_error).then(|| {
        format!(
            "grown on the surface: the chart's area distortion ({:.1}% at the 95th percentile) \
             exceeds {:.1}%",
            100.0 * area.exp_m1(),
            100.0 * grow_area_error.exp_m1()
        )
    })
}

/// A point of the region, with the frame of its unit.
#[derive(Clone, Copy, Debug)]
struct Centre {
    face: u32,
    point: Vec3,
    /// The first step, a tangent vector at its length.
    a: Vec3,
    /// The second step (a grid), or zero.
    b: Vec3,
    index: [i64; 2],
}

/// The region's surface: the mesh, its adjacency and the chart.
struct Surface<'a> {
    mesh: &'a Mesh,
    adjacency: Adjacency,
    chart: &'a Chart,
    index: ChartIndex,
}

impl Surface<'_> {
    fn normal(&self, face: u32) -> Vec3 {
        self.mesh.face_cross(face as usize).normalize_or_zero()
    }

    /// The chart point `uv` on the surface: a face and a point on it (the nearest chart
    /// triangle's, by barycentric weights clamped to it).
    fn lift(&self, uv: DVec2) -> Option<(u32, Vec3)> {
        let mut best: Option<(f64, usize, [f64; 3])> = None;
        for (entry, t) in self.chart.corner_uv.iter().enumerate() {
            let Some(w) = weights_2d(t, uv) else { continue };
            let outside = -w.iter().copied().fold(0.0, f64::min);
            if best.is_none_or(|(b, ..)| outside < b) {
                best = Some((outside, entry, w));
            }
        }
        let (_, entry, w) = best?;
        let face = self.chart.faces[entry];
        let w = w.map(|x| x.max(0.0));
        let sum: f64 = w.iter().sum();
        let [a, b, c] = self.mesh.corners(face as usize);
        Some((face, (a * w[0] + b * w[1] + c * w[2]) / sum))
    }

    /// The UV of `point` on `face`, and of `point + v` by the face's affine map.
    fn uv(&self, face: u32, point: Vec3, v: Vec3) -> Option<(DVec2, DVec2)> {
        let entry = self.index.entry(face)?;
        let corners = self.mesh.corners(face as usize);
        let [u0, u1, u2] = self.chart.corner_uv[entry];
        let at = |q: Vec3| {
            let w = barycentric(corners, q);
            u0 * w[0] + u1 * w[1] + u2 * w[2]
        };
        let here = at(point);
        Some((here, at(point + v) - here))
    }

    /// The geodesic step `d` (a tangent vector at its length) from `from`, inside the region:
    /// where it ends, and the tangent vectors `carried` transported there.
    fn step(
        &self,
        face: u32,
        point: Vec3,
        d: Vec3,
        carried: [Vec3; 2],
    ) -> Option<(u32, Vec3, [Vec3; 2])> {
        let length = d.length();
        let trace = geodesic::trace(
            self.mesh,
            &self.adjacency,
            face,
            point,
            d,
            length,
            |_, g| self.index.entry(g).is_some(),
        );
        if trace.stop != Stop::Length {
            return None;
        }
        let (start, end) = (trace.stations.first()?, trace.stations.last()?);
        let (n0, n1) = (self.normal(start.face), self.normal(end.face));
        let carried = carried.map(|v| transport(v, start.direction, n0, end.direction, n1));
        Some((end.face, end.point, carried))
    }
}

/// `v` (tangent where a geodesic leaves in the unit direction `d0`, normal `n0`) carried to
/// where it arrives in direction `d1` (normal `n1`): the same length, the same signed angle
/// with the path.
fn transport(v: Vec3, d0: Vec3, n0: Vec3, d1: Vec3, n1: Vec3) -> Vec3 {
    if v == Vec3::ZERO {
        return v;
    }
    let angle = n0.dot(d0.cross(v)).atan2(d0.dot(v));
    let (s, c) = angle.sin_cos();
    (d1 * c + n1.cross(d1) * s) * v.length()
}

/// The barycentric weights of `q` projected onto the plane of `t` (affine: outside the
/// triangle too).
fn barycentric(t: [Vec3; 3], q: Vec3) -> [f64; 3] {
    let (e1, e2, w) = (t[1] - t[0], t[2] - t[0], q - t[0]);
    let (d11, d12, d22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let det = d11 * d22 - d12 * d12;
    if det == 0.0 {
        return [1.0, 0.0, 0.0];
    }
    let s = (d22 * w.dot(e1) - d12 * w.dot(e2)) / det;
    let r = (d11 * w.dot(e2) - d12 * w.dot(e1)) / det;
    [1.0 - s - r, s, r]
}

/// The barycentric weights of `p` in the UV triangle `t`; `None` for a degenerate one.
fn weights_2d(t: &[DVec2; 3], p: DVec2) -> Option<[f64; 3]> {
    let det = (t[1] - t[0]).perp_dot(t[2] - t[0]);
    if det == 0.0 {
        return None;
    }
    let s = (p - t[0]).perp_dot(t[2] - t[0]) / det;
    let r = (t[1] - t[0]).perp_dot(p - t[0]) / det;
    Some([1.0 - s - r, s, r])
}

/// The accepted centres in a spatial hash of cubic cells.
struct Accepted {
    cell: f64,
    grid: FxHashMap<[i64; 3], Vec<u32>>,
    points: Vec<(Vec3, Vec3)>,
    cos_facing: f64,
}

impl Accepted {
    fn new(cell: f64) -> Accepted {
        Accepted {
            cell,
            grid: FxHashMap::default(),
            points: Vec::new(),
            cos_facing: FACING_DEGREES.to_radians().cos(),
        }
    }

    fn key(&self, p: Vec3) -> [i64; 3] {
        (p / self.cell).floor().to_array().map(|x| x as i64)
    }

    /// The nearest accepted centre to `p` within `radius` (at most one cell) that faces the
    /// same way as `normal`, by its distance.
    fn nearest(&self, p: Vec3, normal: Vec3, radius: f64) -> Option<(f64, usize)> {
        let [x, y, z] = self.key(p);
        let mut best: Option<(f64, usize)> = None;
        for key in (x - 1..=x + 1).flat_map(|i| {
            (y - 1..=y + 1).flat_map(move |j| (z - 1..=z + 1).map(move |k| [i, j, k]))
        }) {
            for &i in self.grid.get(&key).into_iter().flatten() {
                let (q, n) = self.points[i as usize];
                let d = q.distance(p);
                if d < radius && n.dot(normal) >= self.cos_facing && best.is_none_or(|b| d < b.0) {
                    best = Some((d, i as usize));
                }
            }
        }
        best
    }

    fn add(&mut self, p: Vec3, normal: Vec3) {
        let key = self.key(p);
        self.grid
            .entry(key)
            .or_default()
            .push(self.points.len() as u32);
        self.points.push((p, normal));
    }
}

/// The demonstrated units on the surface: the first unit's face and point, and the chords
/// from it to the others projected onto its plane, at their lengths.
fn frame(surface: &Surface, cx: &Context, grid: bool) -> Result<Centre, PatternError> {
    let units = cx.steps.units;
    let at = |k: usize| {
        (surface.lift(units[k].uv)).ok_or(PatternError::DemonstratedOutside {
            unit: k,
            whole: false,
        })
    };
    let (face, point) = at(0)?;
    let n = surface.normal(face);
    let chord = |k: usize| -> Result<Vec3, PatternError> {
        cx.steps.step(k)?;
        let d = at(k)?.1 - point;
        let tangent = (d - n * d.dot(n)).normalize_or_zero() * d.length();
        if tangent == Vec3::ZERO {
            return Err(PatternError::CoincidentUnits {
                first: 0,
                second: k,
                distance: d.length(),
            });
        }
        Ok(tangent)
    };
    Ok(Centre {
        face,
        point,
        a: chord(1)?,
        b: if grid { chord(2)? } else { Vec3::ZERO },
        index: [0, 0],
    })
}

/// A grid grown on the surface from the demonstration; `why` is [`reason`]'s.
///
/// # Errors
/// [`PatternError::CoincidentUnits`], [`PatternError::DemonstratedOutside`] (a demonstrated unit off
/// the chart), [`PatternError::TooManyUnits`].
pub(super) fn grid(cx: &Context, why: String) -> Result<Generation, PatternError> {
    let surface = surface(cx);
    let first = frame(&surface, cx, true)?;
    let (a, b) = (first.a, first.b);
    let shortest = [a, b, a + b, a - b]
        .iter()
        .map(|v| v.length())
        .fold(f64::INFINITY, f64::min);
    let mut accepted = Accepted::new(shortest);
    // The demonstrated units stand where they were put, their frames carried from the first.
    let mut centres = vec![first];
    for (k, d) in [(1, a), (2, b)] {
        let (face, point) =
            surface
                .lift(cx.steps.units[k].uv)
                .ok_or(PatternError::DemonstratedOutside {
                    unit: k,
                    whole: false,
                })?;
        let [a, b] = surface
            .step(first.face, first.point, d, [a, b])
            .map_or([a, b], |s| s.2);
        let index = if k == 1 { [1, 0] } else { [0, 1] };
        centres.push(Centre {
            face,
            point,
            a,
            b,
            index,
        });
    }
    for c in &centres {
        accepted.add(c.point, surface.normal(c.face));
    }
    let mut queue: VecDeque<usize> = (0..centres.len()).collect();
    let limit = cx.input.options.max_units;
    while let Some(k) = queue.pop_front() {
        let c = centres[k];
        for (d, di) in [
            (c.a, [1, 0]),
            (c.b, [0, 1]),
            (-c.a, [-1, 0]),
            (-c.b, [0, -1]),
        ] {
            let Some((face, point, [a, b])) = surface.step(c.face, c.point, d, [c.a, c.b]) else {
                continue;
            };
            let normal = surface.normal(face);
            if accepted.nearest(point, normal, REJECT * shortest).is_some() {
                continue;
            }
            too_many(centres.len(), limit)?;
            accepted.add(point, normal);
            queue.push_back(centres.len());
            let index = [c.index[0] + di[0], c.index[1] + di[1]];
            centres.push(Centre {
                face,
                point,
                a,
                b,
                index,
            });
        }
    }
    fill(
        &surface,
        &mut accepted,
        &mut centres,
        REJECT * shortest,
        limit,
    )?;
    let spec = super::lattice::spec(cx, true)?;
    let candidates = in_chart(&surface, &centres, |c| {
        let (i, j) = (c.index[0] as f64, c.index[1] as f64);
        (
            spec.rotation[0] + i * spec.rotation[1] + j * spec.rotation[2],
            spec.scale[0] * spec.scale[1].powf(i) * spec.scale[2].powf(j),
        )
    });
    let mut report = super::lattice::progression(&spec).with_steps(spec.a, spec.b);
    report.spacing = vec![a.length(), b.length()];
    report.notes.push(why);
    report.notes.push(gap_note(&surface, &accepted, shortest));
    Ok(Generation { candidates, report })
}

/// Scatter grown on the surface from the demonstration; `why` is [`reason`]'s.
///
/// # Errors
/// [`PatternError::CoincidentUnits`], [`PatternError::DemonstratedOutside`] (a demonstrated unit off
/// the chart), [`PatternError::TooManyUnits`].
pub(super) fn scatter(cx: &Context, why: String) -> Result<Generation, PatternError> {
    let surface = surface(cx);
    let first = frame(&surface, cx, false)?;
    let spacing = first.a.length();
    let near = SCATTER_NEAR * spacing;
    let mut accepted = Accepted::new(spacing);
    let mut centres = Vec::new();
    for (k, d) in cx.steps.units.iter().enumerate() {
        let outside = PatternError::DemonstratedOutside {
            unit: k,
            whole: false,
        };
        let (face, point) = surface.lift(d.uv).ok_or(outside)?;
        accepted.add(point, surface.normal(face));
        let a = if k == 0 { first.a } else { Vec3::ZERO };
        centres.push(Centre {
            face,
            point,
            a,
            b: Vec3::ZERO,
            index: [k as i64, 0],
        });
    }
    let limit = cx.count[0].map_or(cx.input.options.max_units, |n| n as usize);
    let mut rng = SplitMix64::new(cx.input.seed);
    // Only the first unit has a frame to carry: the others grow from there.
    let mut active = vec![0usize];
    while !active.is_empty() && centres.len() < limit {
        let pick = (rng.next_f64() * active.len() as f64) as usize % active.len();
        let base = centres[active[pick]];
        let normal = surface.normal(base.face);
        let mut found = false;
        for _ in 0..TRIES {
            let angle = std::f64::consts::TAU * rng.next_f64();
            let length = spacing * (SCATTER_NEAR + (SCATTER_FAR - SCATTER_NEAR) * rng.next_f64());
            let (s, c) = angle.sin_cos();
            let dir = base.a.normalize_or_zero();
            let d = (dir * c + normal.cross(dir) * s) * length;
            let Some((face, point, [a, _])) =
                surface.step(base.face, base.point, d, [base.a, Vec3::ZERO])
            else {
                continue;
            };
            let n = surface.normal(face);
            if accepted.nearest(point, n, near).is_some() {
                continue;
            }
            accepted.add(point, n);
            active.push(centres.len());
            let index = [centres.len() as i64, 0];
            centres.push(Centre {
                face,
                point,
                a,
                b: Vec3::ZERO,
                index,
            });
            found = true;
            break;
        }
        if !found {
            active.swap_remove(pick);
        }
    }
    if cx.count[0].is_none() {
        too_many(centres.len(), cx.input.options.max_units)?;
        fill(
            &surface,
            &mut accepted,
            &mut centres,
            near,
            cx.input.options.max_units,
        )?;
    }
    let demo = cx.steps.units;
    let mut candidates = in_chart(&surface, &centres, |c| {
        let d = demo
            .get(c.index[0] as usize)
            .filter(|_| (c.index[0] as usize) < demo.len());
        let d = d.unwrap_or(&demo[0]);
        (d.rotation, d.scale)
    });
    // The demonstrated units stand where they were put.
    for (c, d) in candidates.iter_mut().zip(demo) {
        c.centre = d.uv;
    }
    let mut report = ReportPart {
        spacing: vec![spacing],
        ..ReportPart::NONE
    };
    report.notes.push(why);
    report.notes.push(gap_note(&surface, &accepted, spacing));
    Ok(Generation { candidates, report })
}

fn surface<'a>(cx: &Context<'a>) -> Surface<'a> {
    let (mesh, chart) = (cx.input.mesh, cx.input.chart);
    Surface {
        mesh,
        adjacency: Adjacency::new(mesh),
        chart,
        index: ChartIndex::new(chart, mesh.triangles.len()),
    }
}

/// The centres as candidates in the chart: UV, and the rotation of each one's transported
/// first step in UV plus `own`'s rotation (relative to the first axis) and scale.
fn in_chart(
    surface: &Surface,
    centres: &[Centre],
    own: impl Fn(&Centre) -> (f64, f64),
) -> Vec<Candidate> {
    let first_axis = centres
        .first()
        .and_then(|c| surface.uv(c.face, c.point, c.a))
        .map_or(0.0, |(_, d)| d.y.atan2(d.x).to_degrees());
    centres
        .iter()
        .filter_map(|c| {
            let (uv, d) = surface.uv(c.face, c.point, c.a)?;
            let axis = if d.length_squared() > 0.0 {
                d.y.atan2(d.x).to_degrees()
            } else {
                first_axis
            };
            let (rotation, scale) = own(c);
            Some(Candidate {
                centre: uv,
                rotation: axis + rotation,
                scale,
                index: c.index,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests;
