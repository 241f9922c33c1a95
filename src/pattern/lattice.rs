//! Lines and lattices: the centres `o + i·a + j·b`, snapped to wrap a periodic chart.
//!
//! # Snapping
//!
//! On a chart with period `T` a lattice wraps without a break exactly when `T` is a lattice
//! vector, `T = p·a + q·b` for integers `p`, `q`. The real coefficients `(α, β)` of `T` in the
//! basis are rounded down and up; among those integer pairs (not both zero) the one whose
//! correction is smallest is taken, and the error `e = T − (p·a + q·b)` is spread over the
//! basis as `a′ = a + p·e/(p² + q²)`, `b′ = b + q·e/(p² + q²)`: the least change (in the sum
//! of squares) that makes `p·a′ + q·b′ = T`. If that snap makes neighbouring units overlap where
//! the demonstrated ones did not, the next least change is taken. A line is a lattice with `b` absent: it wraps
//! (`a′ = T/p`) when it runs more around the chart than across it (`|a·T̂| ≥ |a × T̂|`); a
//! line that runs more across becomes a helix that is not snapped.
//!
//! # Generation
//!
//! The index range is that of the corners of a box in lattice coordinates: the domain's box
//! grown by the footprint radius, or on a periodic chart the strip of one period along `T`
//! that starts just before the first unit and runs the way the first axis goes around. On a
//! periodic chart every lattice point is kept in
//! that strip only (one copy per unit; `placed` adds the copies across the seam), so indices
//! run from the first unit around the chart and the progressions break just before it.

use super::PatternError;
use super::domain::Domain;
use super::footprint;
use super::generator::{Context, Generation, ReportPart};
use crate::shape::PolygonWithHoles;
use glam::DVec2;

/// One unit before the containment test.
#[derive(Clone, Copy, Debug)]
pub struct Candidate {
    /// Its centre in UV.
    pub centre: DVec2,
    /// Its rotation in UV, degrees counter-clockwise from +u.
    pub rotation: f64,
    /// Its scale.
    pub scale: f64,
    /// Its lattice index (along the first axis, the second).
    pub index: [i64; 2],
}

/// A lattice and its progressions.
#[derive(Clone, Copy, Debug)]
pub struct Spec {
    /// The first unit's centre.
    pub origin: DVec2,
    /// The first axis' step.
    pub a: DVec2,
    /// The second axis' step (a grid).
    pub b: Option<DVec2>,
    /// The first unit's rotation relative to the first axis, and its step along each axis.
    pub rotation: [f64; 3],
    /// The first unit's scale, and its ratio along each axis.
    pub scale: [f64; 3],
    /// `[n, m]`: only indices `0 ≤ i < n`, `0 ≤ j < m`.
    pub count: [Option<u32>; 2],
}

/// The snap that made a lattice wrap.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Snap {
    /// The demonstrated steps (the first axis, then the second for a grid).
    pub from: Vec<[f64; 2]>,
    /// The snapped steps.
    pub to: Vec<[f64; 2]>,
    /// `T = p·a′ + q·b′`.
    pub period_in_steps: [i64; 2],
    /// The largest relative change of a step, `|a′ − a| / |a|`.
    pub relative_change: f64,
}

/// What [`generate`] made.
#[derive(Debug)]
pub struct Generated {
    /// The units, in index order.
    pub candidates: Vec<Candidate>,
    /// The snap, on a periodic chart.
    pub snap: Option<Snap>,
    /// The steps after snapping.
    pub steps: (DVec2, Option<DVec2>),
    /// On a periodic chart, the relative change of the least snap when it exceeded the limit
    /// and the lattice was left unsnapped (it does not wrap).
    pub refused_snap: Option<f64>,
}

fn arr(v: DVec2) -> [f64; 2] {
    [v.x, v.y]
}

/// A snapped basis and `[p, q]` with `T = p·a′ + q·b′`.
type Snapped = (DVec2, Option<DVec2>, [i64; 2]);

/// The ways to snap `(a, b)` so that `t` is a lattice vector, the least change first; empty if
/// a line does not wrap.
fn snaps(a: DVec2, b: Option<DVec2>, t: DVec2) -> Vec<Snapped> {
    let d = t.normalize();
    let mut out: Vec<(f64, Snapped)> = Vec::new();
    match b {
        None => {
            let around = a.dot(d);
            if around.abs() < a.perp_dot(d).abs() {
                return Vec::new();
            }
            let alpha = t.length() / around;
            for p in [alpha.floor(), alpha.ceil()] {
                if p != 0.0 && !out.iter().any(|(_, s)| s.2[0] == p as i64) {
                    out.push(((t / p - a).length(), (t / p, None, [p as i64, 0])));
                }
            }
        }
        Some(b) => {
            let det = a.perp_dot(b);
            let (alpha, beta) = (t.perp_dot(b) / det, a.perp_dot(t) / det);
            for p in [alpha.floor(), alpha.ceil()] {
                for q in [beta.floor(), beta.ceil()] {
                    let pq = [p as i64, q as i64];
                    if (p == 0.0 && q == 0.0) || out.iter().any(|(_, s)| s.2 == pq) {
                        continue;
                    }
                    let e = t - (p * a + q * b);
                    let w = e / (p * p + q * q);
                    let (a2, b2) = (a + p * w, b + q * w);
                    if a2.perp_dot(b2).abs() <= 1e-12 * a2.length() * b2.length() {
                        continue;
                    }
                    out.push((e.length_squared() / (p * p + q * q), (a2, Some(b2), pq)));
                }
            }
        }
    }
    out.sort_by(|x, y| x.0.total_cmp(&y.0));
    out.into_iter().map(|(_, s)| s).collect()
}

/// The least snap, or `None` if a line does not wrap.
#[cfg(test)]
fn snap(a: DVec2, b: Option<DVec2>, t: DVec2) -> Option<Snapped> {
    snaps(a, b, t).into_iter().next()
}

/// The lattice points of `spec` over `domain`, with footprints of radius up to `margin`. Of
/// the ways to snap, the least change that `acceptable` accepts is taken (the least change if
/// it accepts none).
///
/// # Errors
/// [`PatternError::TooManyUnits`] when more than `max_units` index pairs would be visited.
pub fn generate(
    spec: &Spec,
    domain: &Domain,
    margin: f64,
    max_units: usize,
    acceptable: impl Fn(DVec2, Option<DVec2>) -> bool,
) -> Result<Generated, PatternError> {
    generate_within(spec, domain, margin, max_units, f64::INFINITY, acceptable)
}

/// As [`generate`], but a snap that changes a step by more than `max_snap` (relative) is not
/// made: the lattice keeps its demonstrated steps and does not wrap
/// ([`Generated::refused_snap`]).
///
/// # Errors
/// [`PatternError::TooManyUnits`] when more than `max_units` index pairs would be visited.
pub fn generate_within(
    spec: &Spec,
    domain: &Domain,
    margin: f64,
    max_units: usize,
    max_snap: f64,
    acceptable: impl Fn(DVec2, Option<DVec2>) -> bool,
) -> Result<Generated, PatternError> {
    let basis = snapped(spec, domain, acceptable);
    let (basis, refused_snap) = match &basis.snap {
        Some(s) if s.relative_change > max_snap => (
            Basis {
                a: spec.a,
                b: spec.b,
                snap: None,
                helix: false,
            },
            Some(s.relative_change),
        ),
        _ => (basis, None),
    };
    let (a, b) = (basis.a, basis.b);
    let o = spec.origin;
    let cover = match domain.period {
        Some(t) => Cover::strip(domain, o, a, b, t, margin),
        None => Cover::plain(domain, margin),
    };
    let lim = index_limits(spec, &basis, &cover)?;
    let lim = limit_visits(lim, max_units)?;
    let axis_angle = a.y.atan2(a.x).to_degrees();
    let mut candidates = Vec::new();
    for j in lim[1].0..=lim[1].1 {
        for i in lim[0].0..=lim[0].1 {
            let c = o + i as f64 * a + b.map_or(DVec2::ZERO, |b| j as f64 * b);
            let Some(c) = cover.place(c, basis.helix) else {
                continue;
            };
            let (fi, fj) = (i as f64, j as f64);
            candidates.push(Candidate {
                centre: c,
                rotation: axis_angle
                    + spec.rotation[0]
                    + fi * spec.rotation[1]
                    + fj * spec.rotation[2],
                scale: spec.scale[0] * spec.scale[1].powf(fi) * spec.scale[2].powf(fj),
                index: [i, j],
            });
        }
    }
    // The first unit first, the others in index order.
    candidates.sort_by_key(|c| c.index != [0, 0]);
    Ok(Generated {
        candidates,
        snap: basis.snap,
        steps: (a, b),
        refused_snap,
    })
}

/// The basis a lattice is generated on: snapped on a periodic chart, unless it is a helix.
struct Basis {
    /// The first axis' step.
    a: DVec2,
    /// The second axis' step (a grid).
    b: Option<DVec2>,
    /// The snap that made it wrap.
    snap: Option<Snap>,
    /// A line across a periodic chart, not snapped.
    helix: bool,
}

/// `spec`'s steps snapped to `domain`'s period: the least change that `acceptable` accepts,
/// or the least change.
fn snapped(
    spec: &Spec,
    domain: &Domain,
    acceptable: impl Fn(DVec2, Option<DVec2>) -> bool,
) -> Basis {
    let (a, b) = (spec.a, spec.b);
    let unsnapped = Basis {
        a,
        b,
        snap: None,
        helix: false,
    };
    let Some(t) = domain.period else {
        return unsnapped;
    };
    let all = snaps(a, b, t);
    let chosen = all
        .iter()
        .find(|s| acceptable(s.0, s.1))
        .or(all.first())
        .copied();
    let Some((a2, b2, pq)) = chosen else {
        return Basis {
            helix: true,
            ..unsnapped
        };
    };
    let mut from = vec![arr(a)];
    let mut to = vec![arr(a2)];
    let mut change = (a2 - a).length() / a.length();
    if let (Some(b), Some(b2)) = (b, b2) {
        from.push(arr(b));
        to.push(arr(b2));
        change = change.max((b2 - b).length() / b.length());
    }
    Basis {
        a: a2,
        b: b2,
        snap: Some(Snap {
            from,
            to,
            period_in_steps: pq,
            relative_change: change,
        }),
        helix: false,
    }
}

/// On a periodic chart, the strip of one period along `T̂` that the lattice covers.
#[derive(Clone, Copy, Debug)]
struct Strip {
    /// `T̂`.
    d: DVec2,
    /// Across the chart, `T̂⊥`.
    n: DVec2,
    /// Where the strip starts along `T̂`.
    start: f64,
    /// `|T|`.
    len: f64,
    /// The range across, grown by the footprint radius.
    lo: f64,
    hi: f64,
}

/// The box to cover, as corners, and on a periodic chart the strip.
struct Cover {
    corners: [DVec2; 4],
    strip: Option<Strip>,
}

impl Cover {
    /// The domain's box grown by `margin`.
    fn plain(domain: &Domain, margin: f64) -> Cover {
        let (lo, hi) = (domain.lo - margin, domain.hi + margin);
        Cover {
            corners: [lo, hi, DVec2::new(lo.x, hi.y), DVec2::new(hi.x, lo.y)],
            strip: None,
        }
    }

    /// The strip of period `t` from just before the first unit at `o`, in the direction the
    /// first axis (or the second, if the first runs straight across) goes around.
    fn strip(
        domain: &Domain,
        o: DVec2,
        a: DVec2,
        b: Option<DVec2>,
        t: DVec2,
        margin: f64,
    ) -> Cover {
        let (d, len) = (t.normalize(), t.length());
        let n = d.perp();
        let steps = [a.dot(d).abs(), b.map_or(0.0, |b| b.dot(d).abs())];
        let delta = steps
            .into_iter()
            .filter(|&s| s > 1e-9 * len)
            .fold(len, f64::min)
            / 2.0;
        let around = if a.dot(d).abs() > 1e-9 * len {
            a.dot(d)
        } else {
            b.map_or(1.0, |b| b.dot(d))
        };
        let start = if around >= 0.0 {
            o.dot(d) - delta
        } else {
            o.dot(d) + delta - len
        };
        let (lo, hi) = [
            domain.lo,
            domain.hi,
            DVec2::new(domain.lo.x, domain.hi.y),
            DVec2::new(domain.hi.x, domain.lo.y),
        ]
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
            (l.min(p.dot(n)), h.max(p.dot(n)))
        });
        let (lo, hi) = (lo - margin, hi + margin);
        Cover {
            corners: [
                start * d + lo * n,
                (start + len) * d + lo * n,
                start * d + hi * n,
                (start + len) * d + hi * n,
            ],
            strip: Some(Strip {
                d,
                n,
                start,
                len,
                lo,
                hi,
            }),
        }
    }

    /// The lattice point `c` where it is kept: in the strip (a helix's point moved into it by
    /// whole periods), or in the box; `None` outside.
    fn place(&self, mut c: DVec2, helix: bool) -> Option<DVec2> {
        match self.strip {
            Some(s) => {
                let k = ((c.dot(s.d) - s.start) / s.len).floor();
                if helix {
                    c -= k * s.len * s.d;
                } else if k != 0.0 {
                    return None;
                }
                let across = c.dot(s.n);
                if across < s.lo || across > s.hi {
                    None
                } else {
                    Some(c)
                }
            }
            None => {
                let (lo, hi) = (self.corners[0], self.corners[1]);
                if c.cmplt(lo).any() || c.cmpgt(hi).any() {
                    None
                } else {
                    Some(c)
                }
            }
        }
    }
}

/// The index ranges `[(i₀, i₁), (j₀, j₁)]` that cover `cover`, within `spec.count`.
fn index_limits(
    spec: &Spec,
    basis: &Basis,
    cover: &Cover,
) -> Result<[(i64, i64); 2], PatternError> {
    let (o, a, b) = (spec.origin, basis.a, basis.b);
    let coords = |p: DVec2| -> (f64, f64) {
        let q = p - o;
        match b {
            Some(b) => {
                let det = a.perp_dot(b);
                (q.perp_dot(b) / det, a.perp_dot(q) / det)
            }
            None => (q.dot(a) / a.length_squared(), 0.0),
        }
    };
    let mut range = [(f64::INFINITY, f64::NEG_INFINITY); 2];
    for &c in &cover.corners {
        let (i, j) = coords(c);
        range[0] = (range[0].0.min(i), range[0].1.max(i));
        range[1] = (range[1].0.min(j), range[1].1.max(j));
    }
    if basis.helix
        && let Some(s) = cover.strip
    {
        // A helix: the indices whose centre lies between the chart's borders.
        let across = a.dot(s.n);
        let (i0, i1) = ((s.lo - o.dot(s.n)) / across, (s.hi - o.dot(s.n)) / across);
        range[0] = (i0.min(i1), i0.max(i1));
    }
    let mut lim = [
        (range[0].0.floor() as i64 - 1, range[0].1.ceil() as i64 + 1),
        (0, 0),
    ];
    if b.is_some() {
        lim[1] = (range[1].0.floor() as i64 - 1, range[1].1.ceil() as i64 + 1);
    }
    for (axis, n) in spec.count.iter().enumerate() {
        if let Some(n) = n {
            lim[axis] = (lim[axis].0.max(0), lim[axis].1.min(*n as i64 - 1));
        }
    }
    Ok(lim)
}

/// `lim`, if it visits at most `max_units` index pairs.
///
/// # Errors
/// [`PatternError::TooManyUnits`].
fn limit_visits(lim: [(i64, i64); 2], max_units: usize) -> Result<[(i64, i64); 2], PatternError> {
    let visits = (lim[0].1 - lim[0].0 + 1).max(0) as f64 * (lim[1].1 - lim[1].0 + 1).max(0) as f64;
    if !visits.is_finite() || visits > max_units as f64 {
        return Err(PatternError::TooManyUnits {
            estimated: if visits.is_finite() {
                visits as u64
            } else {
                u64::MAX
            },
            limit: max_units,
        });
    }
    Ok(lim)
}

/// The lattice of a `line` (`grid` false) or a `grid` from the demonstration: rings about the
/// apex on a tapered annulus ([`super::taper::ring_pattern`]), else the lattice snapped to a
/// periodic chart.
///
/// # Errors
/// [`PatternError::CoincidentUnits`], [`PatternError::TooManyUnits`].
pub(super) fn line_or_grid(cx: &Context, grid: bool) -> Result<Generation, PatternError> {
    let spec = spec(cx, grid)?;
    if cx.domain.period.is_none()
        && let Some(rings) = super::taper::ring_pattern(cx, &spec)
    {
        return Ok(rings);
    }
    let shape = cx.input.shape;
    let acceptable = |a2, b2| keeps_apart(shape, &spec, a2, b2);
    let options = &cx.input.options;
    let mut g = generate_within(
        &spec,
        cx.domain,
        cx.margin,
        options.max_units,
        options.max_snap,
        acceptable,
    )?;
    let mut report = progression(&spec).with_steps(g.steps.0, g.steps.1);
    if let (Some(change), Some(t)) = (g.refused_snap, cx.domain.period) {
        let before = g.candidates.len();
        g.candidates = seam::apart_across_the_seam(shape, g.candidates, t, cx.margin);
        report.notes.push(format!(
            "wrapping the pattern round the chart would change its steps by {:.1}%, more than \
             the limit of {:.1}%: it does not wrap, and {} units that would overlap their \
             neighbours across the seam are left out",
            100.0 * change,
            100.0 * options.max_snap,
            before - g.candidates.len()
        ));
    } else if let Some(s) = &g.snap {
        report.units_around = (s.period_in_steps[1] == 0).then_some(s.period_in_steps[0].abs());
        let turn = s.period_in_steps[0] as f64 * spec.rotation[1]
            + s.period_in_steps[1] as f64 * spec.rotation[2];
        if (turn / 360.0 - (turn / 360.0).round()).abs() > 1e-9
            || (spec.scale[1] != 1.0 || spec.scale[2] != 1.0)
        {
            report.notes.push(
                "the rotation or scale progression does not come back to its start after a \
                 whole turn: it breaks just before the first unit"
                    .into(),
            );
        }
    } else if cx.domain.period.is_some() {
        report.notes.push(
            "the line runs across the chart more than around it: a helix, not snapped".into(),
        );
    }
    report.snap = g.snap;
    Ok(Generation {
        candidates: g.candidates,
        report,
    })
}

/// The lattice the demonstration gives: its steps from the first unit and the rotation and
/// scale progressions along them.
pub(super) fn spec(cx: &Context, grid: bool) -> Result<Spec, PatternError> {
    let steps = &cx.steps;
    let first = steps.units[0];
    let a = steps.step(1)?;
    let b = if grid { Some(steps.step(2)?) } else { None };
    Ok(Spec {
        origin: first.uv,
        a,
        b,
        rotation: [
            first.rotation,
            steps.rotation_step(1),
            if grid { steps.rotation_step(2) } else { 0.0 },
        ],
        scale: [
            first.scale,
            steps.scale_ratio(1),
            if grid { steps.scale_ratio(2) } else { 1.0 },
        ],
        count: cx.count,
    })
}

/// The report's progressions of `spec`: the rotation step and scale ratio along each axis.
pub(super) fn progression(spec: &Spec) -> ReportPart {
    ReportPart {
        rotation_step_degrees: [spec.rotation[1], spec.rotation[2]],
        scale_ratio: [spec.scale[1], spec.scale[2]],
        ..ReportPart::NONE
    }
}

/// Whether the snapped steps `(a2, b2)` keep apart the neighbours that `spec`'s own steps keep
/// apart: a snap must not make neighbours overlap that the demonstration keeps apart.
fn keeps_apart(shape: &[PolygonWithHoles], spec: &Spec, a2: DVec2, b2: Option<DVec2>) -> bool {
    let touch = |a: DVec2, b: Option<DVec2>, i: f64, j: f64| {
        let offset = i * a + j * b.unwrap_or(DVec2::ZERO);
        let base = footprint(shape, DVec2::ZERO, spec.rotation[0], spec.scale[0]);
        let other = footprint(
            shape,
            offset,
            spec.rotation[0] + i * spec.rotation[1] + j * spec.rotation[2],
            spec.scale[0] * spec.scale[1].powf(i) * spec.scale[2].powf(j),
        );
        base.iter()
            .any(|p| other.iter().any(|q| crate::shape::ring::rings_touch(p, q)))
    };
    let neighbours: &[(f64, f64)] = if spec.b.is_some() {
        &[(1.0, 0.0), (0.0, 1.0), (1.0, 1.0), (1.0, -1.0)]
    } else {
        &[(1.0, 0.0)]
    };
    neighbours
        .iter()
        .all(|&(i, j)| !touch(a2, b2, i, j) || touch(spec.a, spec.b, i, j))
}

mod seam;
#[cfg(test)]
mod tests;
