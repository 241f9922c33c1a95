//! Units along a stroke: by arc length, at the spacing of the first two demonstrated units.
//!
//! The stroke is a polyline in UV. On a periodic chart each point is first moved by a whole
//! number of periods to the copy nearest its predecessor, so a stroke drawn across the seam
//! stays connected. The first unit is moved to the nearest point of the stroke, at arc length
//! `t₀`; units follow at `t₀ + k·s` for every whole `k` that stays on the stroke (`s` the
//! distance between the first two units). Each unit turns with the stroke: its rotation is
//! the direction of the stroke's segment there plus its rotation relative to the first axis,
//! and the progressions continue per step `k`.

use super::PatternError;
use super::generator::{Context, Generation, ReportPart};
use super::lattice::Candidate;
use glam::DVec2;

/// The stroke with every point moved to the period copy nearest its predecessor.
pub fn unwrap(points: &[DVec2], period: Option<DVec2>) -> Vec<DVec2> {
    let mut out: Vec<DVec2> = Vec::with_capacity(points.len());
    for &p in points {
        let q = match (out.last(), period) {
            (Some(&prev), Some(t)) => {
                let k = ((prev - p).dot(t) / t.length_squared()).round();
                p + k * t
            }
            _ => p,
        };
        if out.last() != Some(&q) {
            out.push(q);
        }
    }
    out
}

/// The arc length of the point of `line` nearest `p`.
fn nearest_arc(line: &[DVec2], p: DVec2) -> f64 {
    let (mut best, mut best_d, mut acc) = (0.0, f64::INFINITY, 0.0);
    for w in line.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = a.distance(b);
        let t = ((p - a).dot(b - a) / (len * len)).clamp(0.0, 1.0);
        let d = p.distance(a + t * (b - a));
        if d < best_d {
            (best, best_d) = (acc + t * len, d);
        }
        acc += len;
    }
    best
}

/// The point at arc length `s` and the direction of its segment.
fn at(line: &[DVec2], s: f64) -> (DVec2, DVec2) {
    let mut acc = 0.0;
    for w in line.windows(2) {
        let len = w[0].distance(w[1]);
        if s <= acc + len {
            let t = ((s - acc) / len).clamp(0.0, 1.0);
            return (w[0] + t * (w[1] - w[0]), (w[1] - w[0]) / len);
        }
        acc += len;
    }
    let n = line.len();
    (line[n - 1], (line[n - 1] - line[n - 2]).normalize())
}

/// The units along `line` (at least two distinct points), from the first unit at `first`,
/// with `spacing > 0`; `rotation` and `scale` are `[first, step]` and `[first, ratio]`.
pub fn generate(
    line: &[DVec2],
    first: DVec2,
    spacing: f64,
    rotation: [f64; 2],
    scale: [f64; 2],
    count: Option<u32>,
) -> Vec<Candidate> {
    let total: f64 = line.windows(2).map(|w| w[0].distance(w[1])).sum();
    let t0 = nearest_arc(line, first);
    let k0 = if count.is_some() {
        0
    } else {
        -((t0 / spacing).floor() as i64)
    };
    let mut k1 = ((total - t0) / spacing).floor() as i64;
    if let Some(n) = count {
        k1 = k1.min(n as i64 - 1);
    }
    (k0..=k1)
        .map(|k| {
            let (c, dir) = at(line, t0 + k as f64 * spacing);
            Candidate {
                centre: c,
                rotation: dir.y.atan2(dir.x).to_degrees() + rotation[0] + k as f64 * rotation[1],
                scale: scale[0] * scale[1].powf(k as f64),
                index: [k, 0],
            }
        })
        .collect()
}

/// `stroke`: the units along `line` at the first two units' spacing, with the progressions
/// per step.
///
/// # Errors
/// [`PatternError::CoincidentUnits`], and [`PatternError::TooManyUnits`] when the stroke is
/// longer than [`super::PatternOptions::max_units`] spacings.
pub(super) fn along(cx: &Context, line: &[DVec2]) -> Result<Generation, PatternError> {
    let steps = &cx.steps;
    let first = steps.units[0];
    let s = steps.step(1)?.length();
    let total: f64 = line.windows(2).map(|w| w[0].distance(w[1])).sum();
    let max_units = cx.input.options.max_units;
    if total / s > max_units as f64 {
        return Err(PatternError::TooManyUnits {
            estimated: (total / s) as u64,
            limit: max_units,
        });
    }
    let (rotation_step, ratio) = (steps.rotation_step(1), steps.scale_ratio(1));
    let candidates = generate(
        line,
        first.uv,
        s,
        [first.rotation, rotation_step],
        [first.scale, ratio],
        cx.count[0],
    );
    let report = ReportPart {
        spacing: vec![s],
        rotation_step_degrees: [rotation_step, 0.0],
        scale_ratio: [ratio, 1.0],
        ..ReportPart::NONE
    };
    Ok(Generation { candidates, report })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_follow_an_l_shaped_stroke_by_arc_length() {
        let line = [DVec2::ZERO, DVec2::new(10.0, 0.0), DVec2::new(10.0, 10.0)];
        let c = generate(
            &line,
            DVec2::new(0.0, 0.5),
            2.5,
            [0.0, 0.0],
            [1.0, 1.0],
            None,
        );
        assert_eq!(c.len(), 9);
        assert!((c[4].centre - DVec2::new(10.0, 0.0)).length() < 1e-12);
        assert!((c[6].centre - DVec2::new(10.0, 5.0)).length() < 1e-12);
        assert!((c[6].rotation - 90.0).abs() < 1e-12);
        let limited = generate(
            &line,
            DVec2::new(5.0, 0.0),
            2.5,
            [0.0, 0.0],
            [1.0, 1.0],
            Some(3),
        );
        assert_eq!(limited.len(), 3);
        assert!((limited[0].centre - DVec2::new(5.0, 0.0)).length() < 1e-12);
    }

    #[test]
    fn a_stroke_across_the_seam_is_unwrapped() {
        let t = DVec2::new(20.0, 0.0);
        let line = unwrap(&[DVec2::new(18.0, 0.0), DVec2::new(1.0, 1.0)], Some(t));
        assert!((line[1] - DVec2::new(21.0, 1.0)).length() < 1e-12);
    }
}
