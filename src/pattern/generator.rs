//! What every pattern generator shares: the demonstration's steps and progressions in, the
//! candidate units and the generator's part of the report out.
//!
//! [`super::infer`] checks the demonstration and chooses the pattern ([`super::choose`]), then
//! hands a [`Context`] to the one generator of the pattern's kind: [`single`] here,
//! [`super::lattice::line_or_grid`] (with [`super::taper::ring_pattern`] on a tapered annulus),
//! [`super::stroke::along`] and [`super::scatter::scatter`]. Each returns a [`Generation`]; its
//! [`ReportPart`] is written into the report before the footprints are tested
//! ([`super::keep::finish`]).

use super::domain::Domain;
use super::lattice::{Candidate, Snap};
use super::{Demonstrated, PatternError, PatternInput, PatternReport, Ring, shortest};
use glam::DVec2;

/// The demonstrated units' steps from the first unit, modulo the chart's period.
#[derive(Clone, Copy, Debug)]
pub struct Steps<'a> {
    /// The demonstrated units, at least one.
    pub units: &'a [Demonstrated],
    /// The chart's period.
    pub period: Option<DVec2>,
    /// A step no longer than this joins coincident units.
    pub coincident: f64,
}

impl<'a> Steps<'a> {
    /// The steps of `units` over `domain`.
    pub fn new(units: &'a [Demonstrated], domain: &Domain) -> Steps<'a> {
        Steps {
            units,
            period: domain.period,
            coincident: 1e-9 * domain.diagonal().max(f64::MIN_POSITIVE),
        }
    }

    /// The shortest step from the first unit to unit `k`.
    ///
    /// # Errors
    /// [`PatternError::CoincidentUnits`] when the two units coincide.
    pub fn step(&self, k: usize) -> Result<DVec2, PatternError> {
        let d = shortest(self.units[k].uv - self.units[0].uv, self.period);
        let distance = d.length();
        if distance <= self.coincident {
            return Err(PatternError::CoincidentUnits {
                first: 0,
                second: k,
                distance,
            });
        }
        Ok(d)
    }

    /// The rotation from the first unit to unit `k`, degrees (0 without unit `k`).
    pub fn rotation_step(&self, k: usize) -> f64 {
        let first = self.units[0].rotation;
        self.units.get(k).map_or(0.0, |d| d.rotation - first)
    }

    /// The scale ratio from the first unit to unit `k` (1 without unit `k`).
    pub fn scale_ratio(&self, k: usize) -> f64 {
        let first = self.units[0].scale;
        self.units.get(k).map_or(1.0, |d| d.scale / first)
    }
}

/// Everything a generator needs.
#[derive(Clone, Copy)]
pub struct Context<'a> {
    /// What [`super::infer`] was given.
    pub input: &'a PatternInput<'a>,
    /// The region's UV domain.
    pub domain: &'a Domain,
    /// The demonstrated units' steps.
    pub steps: Steps<'a>,
    /// `[n, m]`: the count along each axis, if limited.
    pub count: [Option<u32>; 2],
    /// The first axis' angle, degrees counter-clockwise from +u.
    pub axis_angle: f64,
    /// The largest footprint radius of a demonstrated unit.
    pub margin: f64,
}

/// A generator's part of the [`PatternReport`].
#[derive(Clone, Debug, PartialEq)]
pub struct ReportPart {
    /// [`PatternReport::steps`].
    pub steps: Vec<[f64; 2]>,
    /// [`PatternReport::spacing`].
    pub spacing: Vec<f64>,
    /// [`PatternReport::snap`].
    pub snap: Option<Snap>,
    /// [`PatternReport::units_around`].
    pub units_around: Option<i64>,
    /// [`PatternReport::rotation_step_degrees`].
    pub rotation_step_degrees: [f64; 2],
    /// [`PatternReport::scale_ratio`].
    pub scale_ratio: [f64; 2],
    /// [`PatternReport::sector_apex`].
    pub sector_apex: Option<[f64; 2]>,
    /// [`PatternReport::rings`].
    pub rings: Vec<Ring>,
    /// Appended to [`PatternReport::notes`].
    pub notes: Vec<String>,
}

impl ReportPart {
    /// Nothing to report: no steps, no progression.
    pub const NONE: ReportPart = ReportPart {
        steps: Vec::new(),
        spacing: Vec::new(),
        snap: None,
        units_around: None,
        rotation_step_degrees: [0.0; 2],
        scale_ratio: [1.0; 2],
        sector_apex: None,
        rings: Vec::new(),
        notes: Vec::new(),
    };

    /// The steps `a` (and `b`) with their lengths, for [`Self::steps`] and [`Self::spacing`].
    pub fn with_steps(self, a: DVec2, b: Option<DVec2>) -> ReportPart {
        let steps: Vec<DVec2> = std::iter::once(a).chain(b).collect();
        ReportPart {
            steps: steps.iter().map(|v| [v.x, v.y]).collect(),
            spacing: steps.iter().map(|v| v.length()).collect(),
            ..self
        }
    }

    /// Writes this part into `report`.
    pub fn apply(self, report: &mut PatternReport) {
        report.steps = self.steps;
        report.spacing = self.spacing;
        report.snap = self.snap;
        report.units_around = self.units_around;
        report.rotation_step_degrees = self.rotation_step_degrees;
        report.scale_ratio = self.scale_ratio;
        report.sector_apex = self.sector_apex;
        report.rings = self.rings;
        report.notes.extend(self.notes);
    }
}

/// What a generator made.
#[derive(Debug)]
pub struct Generation {
    /// The units before the containment test, the first unit first.
    pub candidates: Vec<Candidate>,
    /// The generator's part of the report.
    pub report: ReportPart,
}

/// `single`: the demonstrated units as given.
pub fn single(cx: &Context) -> Generation {
    let candidates = cx
        .steps
        .units
        .iter()
        .enumerate()
        .map(|(k, d)| Candidate {
            centre: d.uv,
            rotation: cx.axis_angle + d.rotation,
            scale: d.scale,
            index: [k as i64, 0],
        })
        .collect();
    Generation {
        candidates,
        report: ReportPart::NONE,
    }
}
