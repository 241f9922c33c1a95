//! Pattern inference: from a few demonstrated units to every unit of the pattern, in UV.
//!
//! [`infer`] takes the demonstrated units, already mapped into a region's chart, and continues
//! them over the region's UV domain (the union of the chart's UV triangles, modulo the period
//! of a periodic chart); [`placed`] turns the result into the polygons the imprint takes.
//!
//! # Patterns
//!
//! - `single`: the demonstrated units only.
//! - `line`: the step `a = uv₁ − uv₀` from the first unit to the second; units at `uv₀ + i·a`
//!   for every whole `i` whose unit lies in the region, both ways.
//! - `grid`: the lattice `uv₀ + i·a + j·b`, `b = uv₂ − uv₀`. When the angle between `a` and `b`
//!   is under [`PatternOptions::collinear_degrees`] the third unit is taken as lying on the
//!   line, the pattern is a line, and the report says why.
//! - `stroke`: units along the stroke by arc length, at the spacing `|a|` ([`stroke`]).
//! - `scatter`: blue noise at the spacing `|a|`, deterministic from the seed ([`scatter`]).
//! - `auto`: a stroke → stroke; one unit → single; two → line; three → grid (or a line, as
//!   above); four or more → single.
//!
//! A pattern's first axis runs from the first unit to the second (for one unit it is
//! [`PatternInput::first_axis`]); a unit's rotation is relative to it, counter-clockwise in UV
//! (a chart's UV triangles are counter-clockwise for outward faces, so this is
//! counter-clockwise seen from outside). Along a stroke the first axis turns with the stroke.
//!
//! # Progressions
//!
//! The rotation continues by the difference between consecutive demonstrated units: unit `i`
//! of a line has `r₀ + i·(r₁ − r₀)`; a grid adds `j·(r₂ − r₀)`. The scale continues by the
//! ratio: `s₀ · (s₁/s₀)ⁱ · (s₂/s₀)ʲ`, a geometric progression, so it never reaches zero.
//! Scatter gives every unit the first unit's rotation and scale.
//!
//! # Count and edge
//!
//! `count` includes the demonstrated units and counts from the first unit along the first axis
//! (and the second, for a grid): `[n]` keeps `0 ≤ i < n`, `[n, m]` also `0 ≤ j < m`; for a
//! stroke it keeps the first `n` steps from the first unit, for scatter `n` units in all.
//! `edge: whole` keeps a unit only if its footprint (the outer rings of the shape, rotated,
//! scaled and moved) lies wholly inside the domain; `edge: clip` keeps it if it overlaps the
//! domain. A demonstrated unit that is not kept is an error that names it; a generated unit
//! whose centre lies in the region but whose footprint does not fit is dropped and counted in
//! [`PatternReport::dropped_outside`]. Containment is decided by exact predicates
//! ([`domain`]).
//!
//! # Periodic charts
//!
//! On a chart with a period `T` (the side of a cylinder) a line that runs around and every grid
//! are snapped minimally so that `T` is a lattice vector ([`lattice`]): a whole number of units
//! around, with no gap and no overlap at the seam. The report gives the snap (from → to). Each
//! unit appears once, its centre in the period strip that starts just before the first unit;
//! [`placed`] adds the copies shifted by whole periods that the imprint needs on the far side of
//! the seam. A line that runs more across the chart than around it is a helix and is not
//! snapped. A progression that does not come back to its start after a whole turn breaks just
//! before the first unit (the report says so).
//!
//! # Tapered annuli
//!
//! A tapered annulus (a cone's side) is charted with an ordinary cut ([`Chart::period`] is
//! `None`, the report gives the seam rotation): it unrolls to a sector. There a line or grid
//! whose first step runs around becomes rings about the sector's apex, each with its own whole
//! count from its length ([`taper`]); the report lists the rings. The cut is part of the
//! domain's border, so no unit is imprinted across it: with `edge: whole` the unit of a ring
//! that would cross it is dropped (a gap of one unit at most per ring), and the report notes it.
//!
//! # Complexity
//!
//! Building the domain is linear in the chart's faces; each candidate unit costs O(n) for a
//! footprint of n vertices plus the border edges near it. Lattices visit the index box that
//! covers the domain, at most [`PatternOptions::max_units`] index pairs.
//!
//! # Errors
//!
//! [`PatternError`]: no or invalid demonstration, too few units for the pattern, coincident
//! units, a missing or degenerate stroke, a count below the demonstration or one that does not
//! apply, an empty shape or chart, a chart that does not belong to the mesh, a demonstrated unit
//! outside the region, and more units than the limit.

pub mod domain;
mod error;
mod keep;
pub mod lattice;
mod placed;
mod report;
pub mod scatter;
pub mod stroke;
pub mod taper;

pub use error::PatternError;
pub use placed::placed;
pub use report::{Layout, PatternReport, Ring};

use crate::hints::Count;
use crate::mesh::Mesh;
use crate::param::Chart;
use crate::shape::PolygonWithHoles;
use crate::vocab::{Edge, Pattern, Vocabulary};
use domain::Domain;
use glam::DVec2;
use lattice::{Candidate, Snap, Spec};

/// One demonstrated unit, already projected to the surface and mapped into the chart.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Demonstrated {
    /// Its centre in UV.
    pub uv: DVec2,
    /// Degrees counter-clockwise from the pattern's first axis: `element.rotation` plus its own.
    pub rotation: f64,
    /// Its scale (the element's times its own), > 0.
    pub scale: f64,
}

/// How [`infer`] decides.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PatternOptions {
    /// A third unit within this angle (degrees) of the line through the first two makes a
    /// line instead of a grid. Default: 10.
    pub collinear_degrees: f64,
    /// The most candidate units a pattern may visit (lattice index pairs, scatter samples).
    /// Default: 2 000 000.
    pub max_units: usize,
}

impl PatternOptions {
    /// The documented defaults.
    pub const DEFAULT: PatternOptions = PatternOptions {
        collinear_degrees: 10.0,
        max_units: 2_000_000,
    };
}

impl Default for PatternOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Everything [`infer`] needs.
#[derive(Clone, Copy, Debug)]
pub struct PatternInput<'a> {
    /// The pattern asked for.
    pub pattern: Pattern,
    /// A limit on repetitions.
    pub count: Option<Count>,
    /// Whether units are kept whole or clipped at the border.
    pub edge: Edge,
    /// The demonstrated units, at least one.
    pub demonstrated: &'a [Demonstrated],
    /// The user's stroke mapped into UV.
    pub stroke: Option<&'a [DVec2]>,
    /// For one unit: model +X (or +Y) projected into UV, unit length.
    pub first_axis: DVec2,
    /// The unit at scale 1, rotation 0, origin at its centre.
    pub shape: &'a [PolygonWithHoles],
    /// The mesh the chart belongs to (for the region's border: which sides are shared).
    pub mesh: &'a Mesh,
    /// The region's chart.
    pub chart: &'a Chart,
    /// Scatter's seed.
    pub seed: u64,
    /// How to decide.
    pub options: PatternOptions,
}

/// One unit of the pattern.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// Its centre in UV (on a periodic chart, within one period of the first unit).
    pub center: DVec2,
    /// Degrees counter-clockwise from +u: the shape's +X axis points this way.
    pub rotation: f64,
    /// The shape's scale.
    pub scale: f64,
    /// The demonstrated unit it continues, if it is one.
    pub demonstrated: Option<usize>,
}

/// The outer rings of `shape` for a unit at `center`, turned by `rotation` degrees and scaled.
pub fn footprint(
    shape: &[PolygonWithHoles],
    center: DVec2,
    rotation: f64,
    scale: f64,
) -> Vec<Vec<DVec2>> {
    let r = DVec2::from_angle(rotation.to_radians()) * scale;
    shape
        .iter()
        .map(|p| p.outer.iter().map(|&q| center + r.rotate(q)).collect())
        .collect()
}

/// The shortest copy of `d` modulo the period.
fn shortest(d: DVec2, period: Option<DVec2>) -> DVec2 {
    match period {
        Some(t) => d - (d.dot(t) / t.length_squared()).round() * t,
        None => d,
    }
}

/// Infers the pattern; see the [module documentation](self).
///
/// # Errors
/// See [`PatternError`].
pub fn infer(input: &PatternInput) -> Result<Layout, PatternError> {
    let demo = input.demonstrated;
    if demo.is_empty() {
        return Err(PatternError::NoDemonstration);
    }
    for (unit, d) in demo.iter().enumerate() {
        let bad = |what, value| Err(PatternError::InvalidDemonstration { unit, what, value });
        if !d.uv.is_finite() {
            return bad("uv", if d.uv.x.is_finite() { d.uv.y } else { d.uv.x });
        }
        if !d.rotation.is_finite() {
            return bad("rotation", d.rotation);
        }
        if !(d.scale.is_finite() && d.scale > 0.0) {
            return bad("scale", d.scale);
        }
    }
    if !input.shape.iter().any(|p| p.outer.len() >= 3) {
        return Err(PatternError::EmptyShape);
    }
    let chart = input.chart;
    if chart.faces.is_empty() || chart.faces.len() != chart.corner_uv.len() {
        return Err(PatternError::EmptyChart {
            faces: chart.faces.len(),
            uvs: chart.corner_uv.len(),
        });
    }
    let domain =
        Domain::new(input.mesh, chart).map_err(|face| PatternError::ChartMismatch { face })?;
    let stroke = match input.stroke {
        Some(s) => {
            if let Some(point) = s.iter().position(|p| !p.is_finite()) {
                return Err(PatternError::NonFiniteStroke { point });
            }
            Some(stroke::unwrap(s, domain.period)).filter(|l| l.len() >= 2)
        }
        None => None,
    };
    let mut reason = None;
    let chosen = match input.pattern {
        Pattern::Auto => {
            let (kind, why) = match (&stroke, demo.len()) {
                (Some(_), _) => (Pattern::Stroke, "a stroke was drawn"),
                (None, 1) => (Pattern::Single, "one demonstrated unit"),
                (None, 2) => (Pattern::Line, "two demonstrated units"),
                (None, 3) => (Pattern::Grid, "three demonstrated units"),
                (None, _) => (Pattern::Single, "four or more demonstrated units"),
            };
            reason = Some(format!("{}: {why}", Pattern::Auto));
            kind
        }
        asked => asked,
    };
    let needed = match chosen {
        Pattern::Single => 1,
        Pattern::Grid => 3,
        _ => 2,
    };
    if demo.len() < needed {
        return Err(PatternError::TooFewUnits {
            pattern: input.pattern.name(),
            needed,
            got: demo.len(),
        });
    }
    if chosen == Pattern::Stroke && stroke.is_none() {
        return Err(PatternError::NoStroke);
    }
    let period = domain.period;
    let step = |k: usize| -> Result<DVec2, PatternError> {
        let d = shortest(demo[k].uv - demo[0].uv, period);
        let distance = d.length();
        if distance <= 1e-9 * domain.diagonal().max(f64::MIN_POSITIVE) {
            return Err(PatternError::CoincidentUnits {
                first: 0,
                second: k,
                distance,
            });
        }
        Ok(d)
    };
    let first_axis = if demo.len() >= 2 {
        step(1)?.normalize()
    } else {
        let a = input.first_axis;
        if !(a.is_finite() && a.length() > 0.0) {
            return Err(PatternError::InvalidFirstAxis { x: a.x, y: a.y });
        }
        a.normalize()
    };
    let mut chosen = chosen;
    if chosen == Pattern::Grid {
        let (a, b) = (step(1)?, step(2)?);
        let angle = (a.perp_dot(b).abs() / (a.length() * b.length()))
            .asin()
            .to_degrees();
        if angle < input.options.collinear_degrees {
            chosen = Pattern::Line;
            reason = Some(format!(
                "the third unit lies {angle:.2}° off the line through the first two (under {}°): \
                 the units are nearly collinear, so the pattern is a line",
                input.options.collinear_degrees
            ));
        }
    }
    let count = match (input.count, chosen) {
        (None, _) => [None, None],
        (Some(Count::Along(n)), Pattern::Grid) => [Some(n), None],
        (Some(Count::Grid(n, m)), Pattern::Grid) => [Some(n), Some(m)],
        (Some(Count::Along(n)), Pattern::Line | Pattern::Stroke | Pattern::Scatter) => {
            [Some(n), None]
        }
        (Some(Count::Grid(n, _)), Pattern::Line) if input.pattern == Pattern::Grid => {
            [Some(n), None]
        }
        (Some(c), _) => {
            let given = match c {
                Count::Along(n) => format!("[{n}]"),
                Count::Grid(n, m) => format!("[{n}, {m}]"),
            };
            return Err(PatternError::CountNotApplicable {
                pattern: input.pattern.name(),
                given,
            });
        }
    };
    let along_needed: [u32; 2] = match chosen {
        Pattern::Grid => [2, 2],
        Pattern::Scatter => [demo.len() as u32, 0],
        _ => [2, 0],
    };
    for axis in 0..2 {
        if let Some(n) = count[axis]
            && n < along_needed[axis]
        {
            return Err(PatternError::CountBelowDemonstrated {
                axis,
                count: n,
                needed: along_needed[axis],
            });
        }
    }

    let radius = input
        .shape
        .iter()
        .flat_map(|p| p.outer.iter())
        .map(|q| q.length())
        .fold(0.0, f64::max);
    let axis_angle = first_axis.y.atan2(first_axis.x).to_degrees();
    let mut report = PatternReport {
        pattern: chosen,
        reason,
        first_axis: [first_axis.x, first_axis.y],
        steps: Vec::new(),
        spacing: Vec::new(),
        snap: None,
        period: period.map(|t| [t.x, t.y]),
        units_around: None,
        rotation_step_degrees: [0.0; 2],
        scale_ratio: [1.0; 2],
        units: 0,
        demonstrated: 0,
        dropped_outside: 0,
        count: match input.count {
            Some(Count::Along(n)) => Some([n, 0]),
            Some(Count::Grid(n, m)) => Some([n, m]),
            None => None,
        },
        sector_apex: None,
        rings: Vec::new(),
        notes: Vec::new(),
    };
    if period.is_none() && chart.report.seam_rotation_degrees.is_some() {
        report.notes.push(format!(
            "the region is a tapered annulus (seam rotation {:.2}°), charted with a cut: no unit \
             is imprinted across the cut, and whole units stay off it",
            chart.report.seam_rotation_degrees.unwrap_or(0.0)
        ));
    }
    let rot_step = |k: usize| demo.get(k).map_or(0.0, |d| d.rotation - demo[0].rotation);
    let scale_ratio = |k: usize| demo.get(k).map_or(1.0, |d| d.scale / demo[0].scale);
    let scale_bound = demo.iter().map(|d| d.scale).fold(0.0, f64::max);
    let margin = radius * scale_bound;

    let candidates: Vec<Candidate> = match chosen {
        // `chosen` is never `Auto`: it was resolved above.
        Pattern::Single | Pattern::Auto => demo
            .iter()
            .enumerate()
            .map(|(k, d)| Candidate {
                centre: d.uv,
                rotation: axis_angle + d.rotation,
                scale: d.scale,
                index: [k as i64, 0],
            })
            .collect(),
        Pattern::Line | Pattern::Grid => {
            let a = step(1)?;
            let b = if chosen == Pattern::Grid {
                Some(step(2)?)
            } else {
                None
            };
            let spec = Spec {
                origin: demo[0].uv,
                a,
                b,
                rotation: [
                    demo[0].rotation,
                    rot_step(1),
                    if b.is_some() { rot_step(2) } else { 0.0 },
                ],
                scale: [
                    demo[0].scale,
                    scale_ratio(1),
                    if b.is_some() { scale_ratio(2) } else { 1.0 },
                ],
                count,
            };
            report.rotation_step_degrees = [spec.rotation[1], spec.rotation[2]];
            report.scale_ratio = [spec.scale[1], spec.scale[2]];
            let sector = if period.is_none() {
                taper::sector(input.mesh, chart)
            } else {
                None
            };
            if let Some(sec) = sector
                && let Some(r) = taper::rings(&sec, &spec, &chart.corner_uv, margin)
            {
                report.steps = std::iter::once(r.step)
                    .chain(b)
                    .map(|v| [v.x, v.y])
                    .collect();
                report.spacing = std::iter::once(r.step)
                    .chain(b)
                    .map(|v| v.length())
                    .collect();
                report.units_around = Some(r.around);
                report.rings = r.rings;
                report.sector_apex = Some([sec.apex.x, sec.apex.y]);
                report.snap = Some(Snap {
                    from: vec![[a.x, a.y]],
                    to: vec![[r.step.x, r.step.y]],
                    period_in_steps: [r.around, 0],
                    relative_change: (r.step - a).length() / a.length(),
                });
                report.notes.push(format!(
                    "rings about the sector's apex ({:.3}, {:.3}), sector angle {:.3}°: each ring \
                     has its own whole count at the first ring's spacing; units that would cross \
                     the cut are dropped",
                    sec.apex.x,
                    sec.apex.y,
                    sec.angle.to_degrees()
                ));
                r.candidates
            } else {
                // A snap must not make neighbours overlap that the demonstration keeps apart.
                let shape = input.shape;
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
                let neighbours: &[(f64, f64)] = if b.is_some() {
                    &[(1.0, 0.0), (0.0, 1.0), (1.0, 1.0), (1.0, -1.0)]
                } else {
                    &[(1.0, 0.0)]
                };
                let acceptable = |a2: DVec2, b2: Option<DVec2>| {
                    neighbours
                        .iter()
                        .all(|&(i, j)| !touch(a2, b2, i, j) || touch(a, b, i, j))
                };
                let g =
                    lattice::generate(&spec, &domain, margin, input.options.max_units, acceptable)?;
                report.steps = std::iter::once(g.steps.0)
                    .chain(g.steps.1)
                    .map(|v| [v.x, v.y])
                    .collect();
                report.spacing = std::iter::once(g.steps.0)
                    .chain(g.steps.1)
                    .map(|v| v.length())
                    .collect();
                if let Some(s) = &g.snap {
                    report.units_around =
                        (s.period_in_steps[1] == 0).then_some(s.period_in_steps[0].abs());
                    let turn = s.period_in_steps[0] as f64 * spec.rotation[1]
                        + s.period_in_steps[1] as f64 * spec.rotation[2];
                    if (turn / 360.0 - (turn / 360.0).round()).abs() > 1e-9
                        || (spec.scale[1] != 1.0 || spec.scale[2] != 1.0)
                    {
                        report.notes.push(
                        "the rotation or scale progression does not come back to its start after \
                         a whole turn: it breaks just before the first unit"
                            .into(),
                    );
                    }
                } else if period.is_some() {
                    report.notes.push(
                        "the line runs across the chart more than around it: a helix, not snapped"
                            .into(),
                    );
                }
                report.snap = g.snap;
                g.candidates
            }
        }
        Pattern::Stroke => {
            let line = stroke.as_deref().unwrap_or_default();
            let s = step(1)?.length();
            report.spacing = vec![s];
            report.rotation_step_degrees = [rot_step(1), 0.0];
            report.scale_ratio = [scale_ratio(1), 1.0];
            let total: f64 = line.windows(2).map(|w| w[0].distance(w[1])).sum();
            if total / s > input.options.max_units as f64 {
                return Err(PatternError::TooManyUnits {
                    estimated: (total / s) as u64,
                    limit: input.options.max_units,
                });
            }
            stroke::generate(
                line,
                demo[0].uv,
                s,
                [demo[0].rotation, rot_step(1)],
                [demo[0].scale, scale_ratio(1)],
                count[0],
            )
        }
        Pattern::Scatter => {
            let s = step(1)?.length();
            report.spacing = vec![s];
            let area: f64 = chart
                .corner_uv
                .iter()
                .map(|q| (q[1] - q[0]).perp_dot(q[2] - q[0]).abs() / 2.0)
                .sum();
            let estimate = area / (s * s * 0.5);
            if estimate > input.options.max_units as f64 {
                return Err(PatternError::TooManyUnits {
                    estimated: estimate as u64,
                    limit: input.options.max_units,
                });
            }
            let seeds: Vec<DVec2> = demo.iter().map(|d| d.uv).collect();
            let limit = count[0].map_or(usize::MAX, |n| n as usize);
            let points = scatter::sample(&domain, &seeds, s, input.seed, limit);
            points
                .into_iter()
                .enumerate()
                .map(|(k, c)| {
                    let d = demo.get(k).unwrap_or(&demo[0]);
                    Candidate {
                        centre: if k < demo.len() { d.uv } else { c },
                        rotation: axis_angle + d.rotation,
                        scale: d.scale,
                        index: [k as i64, 0],
                    }
                })
                .collect()
        }
    };
    keep::finish(input, &domain, candidates, report)
}
