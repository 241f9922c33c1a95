//! What pattern inference did: the pattern made, its axes, spacing, snap and counts.

use super::Placement;
use super::lattice::Snap;
use crate::vocab::Pattern;
use serde::Serialize;

/// What [`super::infer`] did, for the tool's report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PatternReport {
    /// The pattern made: never [`Pattern::Auto`].
    pub pattern: Pattern,
    /// Why, when it is not what was asked for (or `auto` chose it).
    pub reason: Option<String>,
    /// The first axis in UV, unit length.
    pub first_axis: [f64; 2],
    /// The steps between units after any snap: the first axis, then the second for a grid.
    pub steps: Vec<[f64; 2]>,
    /// Their lengths (for a stroke or scatter, the one spacing).
    pub spacing: Vec<f64>,
    /// The snap that made the pattern wrap a periodic chart.
    pub snap: Option<Snap>,
    /// The chart's period.
    pub period: Option<[f64; 2]>,
    /// Units around the chart along the first axis (`|p|` when `T = p·a′`), on a periodic chart
    /// whose first axis wraps.
    pub units_around: Option<i64>,
    /// The rotation step along each axis, degrees.
    pub rotation_step_degrees: [f64; 2],
    /// The scale ratio along each axis.
    pub scale_ratio: [f64; 2],
    /// Units placed.
    pub units: usize,
    /// Of which demonstrated.
    pub demonstrated: usize,
    /// Generated units whose centre lies in the region but whose footprint does not fit
    /// (`edge: whole`), dropped.
    pub dropped_outside: usize,
    /// The count asked for: `[n, 0]` for `[n]`, `[n, m]` for a grid.
    pub count: Option<[u32; 2]>,
    /// On a tapered annulus, the apex of the sector it unrolls to, in UV.
    pub sector_apex: Option<[f64; 2]>,
    /// On a tapered annulus, the rings of units about the sector's apex.
    pub rings: Vec<Ring>,
    /// Anything else worth knowing (seams, tapers, breaks in a progression).
    pub notes: Vec<String>,
}

/// One ring of units on a tapered annulus.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Ring {
    /// Its radius about the sector's apex, in UV.
    pub radius: f64,
    /// Its whole count of units around (before units on the cut are dropped).
    pub around: i64,
}

/// The inferred pattern.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// Every unit, demonstrated ones included.
    pub placements: Vec<Placement>,
    /// What was done.
    pub report: PatternReport,
}
