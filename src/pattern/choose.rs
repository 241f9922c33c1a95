//! The checks and choices before any unit is made: the input's validity, the pattern (`auto`'s
//! rule and a grid's fall-back to a line), the first axis and the count rules.
//!
//! Each is one function, called by [`super::infer`] in the order its errors are reported:
//! [`validate`], [`stroke_in_domain`], [`choose`], [`first_axis`], [`collinear_fallback`],
//! [`count_rule`].

use super::generator::Steps;
use super::{PatternError, PatternInput, PatternReport, stroke};
use crate::hints::Count;
use crate::vocab::{Pattern, Vocabulary};
use glam::DVec2;

/// Checks the demonstration (at least one unit, finite, positive scales), the shape (a ring
/// of three points or more) and the chart (faces, each with its UVs).
///
/// # Errors
/// [`PatternError::NoDemonstration`], [`PatternError::InvalidDemonstration`],
/// [`PatternError::EmptyShape`], [`PatternError::EmptyChart`].
pub fn validate(input: &PatternInput) -> Result<(), PatternError> {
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
    Ok(())
}

/// The stroke unwrapped across the period, or `None` without one (or with fewer than two
/// points).
///
/// # Errors
/// [`PatternError::NonFiniteStroke`].
pub fn stroke_in_domain(
    stroke: Option<&[DVec2]>,
    period: Option<DVec2>,
) -> Result<Option<Vec<DVec2>>, PatternError> {
    let Some(s) = stroke else {
        return Ok(None);
    };
    if let Some(point) = s.iter().position(|p| !p.is_finite()) {
        return Err(PatternError::NonFiniteStroke { point });
    }
    Ok(Some(stroke::unwrap(s, period)).filter(|l| l.len() >= 2))
}

/// The pattern to make, and why when `auto` chose it.
#[derive(Clone, Debug, PartialEq)]
pub struct Choice {
    /// The pattern, never [`Pattern::Auto`].
    pub kind: Pattern,
    /// [`PatternReport::reason`].
    pub reason: Option<String>,
}

/// The pattern asked for, or `auto`'s choice; checked against the demonstration.
///
/// # Errors
/// [`PatternError::TooFewUnits`], [`PatternError::NoStroke`].
pub fn choose(input: &PatternInput, has_stroke: bool) -> Result<Choice, PatternError> {
    let units = input.demonstrated.len();
    let mut reason = None;
    let kind = match input.pattern {
        Pattern::Auto => {
            let (kind, why) = match (has_stroke, units) {
                (true, _) => (Pattern::Stroke, "a stroke was drawn"),
                (false, 1) => (Pattern::Single, "one demonstrated unit"),
                (false, 2) => (Pattern::Line, "two demonstrated units"),
                (false, 3) => (Pattern::Grid, "three demonstrated units"),
                (false, _) => (Pattern::Single, "four or more demonstrated units"),
            };
            reason = Some(format!("{}: {why}", Pattern::Auto));
            kind
        }
        asked => asked,
    };
    let needed = match kind {
        Pattern::Single | Pattern::Fill => 1,
        Pattern::Grid => 3,
        _ => 2,
    };
    if units < needed {
        return Err(PatternError::TooFewUnits {
            pattern: input.pattern.name(),
            needed,
            got: units,
        });
    }
    if kind == Pattern::Stroke && !has_stroke {
        return Err(PatternError::NoStroke);
    }
    Ok(Choice { kind, reason })
}

/// The pattern's first axis, unit length: towards the second unit, or for one unit
/// [`PatternInput::first_axis`].
///
/// # Errors
/// [`PatternError::CoincidentUnits`], [`PatternError::InvalidFirstAxis`].
pub fn first_axis(input: &PatternInput, steps: &Steps) -> Result<DVec2, PatternError> {
    if steps.units.len() >= 2 {
        return Ok(steps.step(1)?.normalize());
    }
    let a = input.first_axis;
    if !(a.is_finite() && a.length() > 0.0) {
        return Err(PatternError::InvalidFirstAxis { x: a.x, y: a.y });
    }
    Ok(a.normalize())
}

/// A grid whose third unit lies within `collinear_degrees` of the line through the first two
/// is a line, and the reason says so.
///
/// # Errors
/// [`PatternError::CoincidentUnits`].
pub fn collinear_fallback(
    choice: Choice,
    steps: &Steps,
    collinear_degrees: f64,
) -> Result<Choice, PatternError> {
    if choice.kind != Pattern::Grid {
        return Ok(choice);
    }
    let (a, b) = (steps.step(1)?, steps.step(2)?);
    let angle = (a.perp_dot(b).abs() / (a.length() * b.length()))
        .asin()
        .to_degrees();
    // A NaN angle (a ratio rounded just over 1) is no reason to fall back.
    if angle.is_nan() || angle >= collinear_degrees {
        return Ok(choice);
    }
    Ok(Choice {
        kind: Pattern::Line,
        reason: Some(format!(
            "the third unit lies {angle:.2}° off the line through the first two (under \
             {collinear_degrees}°): the units are nearly collinear, so the pattern is a line"
        )),
    })
}

/// The count along each axis for the pattern made: `[n]` along the first, `[n, m]` for a grid
/// (or a grid asked for that became a line, which keeps `n`).
///
/// # Errors
/// [`PatternError::CountNotApplicable`], [`PatternError::CountBelowDemonstrated`].
pub fn count_rule(input: &PatternInput, kind: Pattern) -> Result<[Option<u32>; 2], PatternError> {
    let count = match (input.count, kind) {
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
            return Err(PatternError::CountNotApplicable {
                pattern: input.pattern.name(),
                given: spelled(c),
            });
        }
    };
    let needed: [u32; 2] = match kind {
        Pattern::Grid => [2, 2],
        Pattern::Scatter => [input.demonstrated.len() as u32, 0],
        _ => [2, 0],
    };
    for axis in 0..2 {
        if let Some(n) = count[axis]
            && n < needed[axis]
        {
            return Err(PatternError::CountBelowDemonstrated {
                axis,
                count: n,
                needed: needed[axis],
            });
        }
    }
    Ok(count)
}

/// A count as the hints write it.
fn spelled(c: Count) -> String {
    match c {
        Count::Along(n) => format!("[{n}]"),
        Count::Grid(n, m) => format!("[{n}, {m}]"),
    }
}

/// The report before any unit is generated: what was chosen and why, the first axis, the
/// period, the count asked for, and a note on a tapered annulus.
pub fn report(
    input: &PatternInput,
    choice: Choice,
    first_axis: DVec2,
    period: Option<DVec2>,
) -> PatternReport {
    let mut notes = Vec::new();
    if period.is_none()
        && let Some(seam) = input.chart.report.seam_rotation_degrees
    {
        notes.push(format!(
            "the region is a tapered annulus (seam rotation {seam:.2}°), charted with a cut: no \
             unit is imprinted across the cut, and whole units stay off it"
        ));
    }
    PatternReport {
        pattern: choice.kind,
        reason: choice.reason,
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
        notes,
    }
}
