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
//! - `fill`: the tiles of an image over the whole region: the lattice of the shape's box (the
//!   image's rectangle) from the first unit, turned by its rotation, or with one side from the
//!   first unit to the second; every tile that overlaps the region is kept whatever `edge`
//!   says (`fill`).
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

mod choose;
pub mod domain;
mod error;
mod fill;
mod generator;
pub mod grown;
mod keep;
pub mod lattice;
mod placed;
mod report;
pub mod scatter;
pub mod stroke;
pub mod taper;

pub use error::PatternError;
pub use placed::{outlines, placed, seam_copies};
pub use report::{Layout, PatternReport, Ring};

use crate::hints::Count;
use crate::mesh::Mesh;
use crate::param::Chart;
use crate::shape::PolygonWithHoles;
use crate::vocab::{Edge, Pattern};
use domain::Domain;
use generator::{Context, Steps};
use glam::DVec2;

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
    /// The largest relative change of a step (`|a′ − a| / |a|`) that snapping a line or grid
    /// to a periodic chart may make. A snap beyond it no longer keeps the spacing the user
    /// demonstrated (a grid of units 1.7 sizes apart round a cow's leg, a period of barely
    /// more than one step, is stretched by 65%), so the pattern keeps its steps and does not
    /// wrap: it breaks at the seam, the units that would overlap there left out, and the
    /// report says so. Default: no limit (`f64::INFINITY`): with a limit of 0.25 the cow's
    /// leg, unwrapped, left a unit across the seam without its shifted copy, which the
    /// imprint refuses; until that is mended every snap is made.
    pub max_snap: f64,
    /// A grid or scatter is grown on the surface ([`grown`]) rather than laid in the chart
    /// where the chart is closed or the 95th percentile of its faces' `|ln(uv area / area)|`
    /// exceeds this (0.1: about 10.5% stretched or shrunk). Default: 0.1.
    pub grow_area_error: f64,
}

impl PatternOptions {
    /// The documented defaults.
    pub const DEFAULT: PatternOptions = PatternOptions {
        collinear_degrees: 10.0,
        max_units: 2_000_000,
        max_snap: f64::INFINITY,
        grow_area_error: 0.1,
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
    choose::validate(input)?;
    let domain = Domain::new(input.mesh, input.chart)
        .map_err(|face| PatternError::ChartMismatch { face })?;
    infer_validated(input, &domain)
}

/// As [`infer`], in `domain`, the domain of `input.chart` on `input.mesh` built once and kept
/// with the chart ([`domain::KeptDomain`]), so that inferring again in the same chart does not
/// build it again.
///
/// `domain` must be that chart's (checked in debug builds): a domain of another chart is a bug
/// of the caller's, not an input error.
///
/// # Errors
/// See [`PatternError`].
pub fn infer_in(input: &PatternInput, domain: &Domain) -> Result<Layout, PatternError> {
    choose::validate(input)?;
    debug_assert!(domain.is_of(input.chart), "the domain of another chart");
    infer_validated(input, domain)
}

/// [`infer`] of a validated input in the domain of its chart.
fn infer_validated(input: &PatternInput, domain: &Domain) -> Result<Layout, PatternError> {
    let stroke = choose::stroke_in_domain(input.stroke, domain.period)?;
    let choice = choose::choose(input, stroke.is_some())?;
    let steps = Steps::new(input.demonstrated, domain);
    let first_axis = choose::first_axis(input, &steps)?;
    let choice = choose::collinear_fallback(choice, &steps, input.options.collinear_degrees)?;
    let count = choose::count_rule(input, choice.kind)?;
    let kind = choice.kind;
    let mut report = choose::report(input, choice, first_axis, domain.period);
    let cx = Context {
        input,
        domain,
        steps,
        count,
        axis_angle: first_axis.y.atan2(first_axis.x).to_degrees(),
        margin: margin(input),
    };
    let grow = match kind {
        Pattern::Grid | Pattern::Scatter => {
            let options = &input.options;
            grown::reason(input.chart, input.count.is_some(), options.grow_area_error)
        }
        _ => None,
    };
    // A pattern grown on the surface goes on across the chart's cuts, and its units may cross
    // them: each is laid on both sides (and round a cut's end) by its own map
    // (`pipeline::true_size`), whole. A lattice laid in the chart does not go on across a
    // cut, so its units on the far side would overlap one that crossed it.
    let across_cuts = grow.is_some();
    let made = match kind {
        // `kind` is never `Auto`: [`choose::choose`] resolved it.
        Pattern::Single | Pattern::Auto => generator::single(&cx),
        Pattern::Line => lattice::line_or_grid(&cx, false)?,
        Pattern::Grid => match grow {
            Some(why) => grown::grid(&cx, why)?,
            None => lattice::line_or_grid(&cx, true)?,
        },
        Pattern::Stroke => stroke::along(&cx, stroke.as_deref().unwrap_or_default())?,
        Pattern::Scatter => match grow {
            Some(why) => grown::scatter(&cx, why)?,
            None => scatter::scatter(&cx)?,
        },
        Pattern::Fill => fill::tiles(&cx)?,
    };
    made.report.apply(&mut report);
    keep::finish(input, domain, made.candidates, report, across_cuts)
}

/// The largest footprint radius of a demonstrated unit: the shape's radius times the largest
/// scale.
fn margin(input: &PatternInput) -> f64 {
    let radius = input
        .shape
        .iter()
        .flat_map(|p| p.outer.iter())
        .map(|q| q.length())
        .fold(0.0, f64::max);
    let scale_bound = input
        .demonstrated
        .iter()
        .map(|d| d.scale)
        .fold(0.0, f64::max);
    radius * scale_bound
}
