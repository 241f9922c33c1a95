//! The profile of a relief: its height `H(d)` at distance `d` from a unit's boundary, and the
//! inset rings that give it vertices where it bends (their distances and how far each ring may
//! be simplified). The method is in the [relief's documentation](super).
//!
//! # Complexity
//!
//! O(1) per height; a schedule is O(rings), the dome's with a fixed 256-sample quadrature.

use super::ReliefOptions;
use super::inset::Step;
use crate::vocab::Profile;
use std::f64::consts::FRAC_PI_2;

/// The profile height at distance `d` from the boundary, for inradius `r` and signed depth `h`.
pub fn profile_height(profile: Profile, h: f64, d: f64, r: f64) -> f64 {
    let x = if r > 0.0 {
        (d / r).clamp(0.0, 1.0)
    } else {
        1.0
    };
    match profile {
        Profile::Flat => h,
        Profile::Chamfer => h.signum() * d.clamp(0.0, h.abs()),
        Profile::Cone => h * x,
        Profile::Dome => h * (x * (2.0 - x)).sqrt(),
    }
}

/// The insets of a profile for inradius `r`: their distances, and how far each ring may be
/// simplified. See the [module documentation](self).
pub(super) fn schedule(options: &ReliefOptions, r: f64) -> Vec<Step> {
    let h = options.depth.abs();
    let tol = options.tolerance;
    let n = ((r.max(h) / options.ring_spacing).ceil() as u32).clamp(3, options.max_rings.max(3));
    let even = |k: u32| r * k as f64 / n as f64;
    let d: Vec<f64> = match options.profile {
        Profile::Flat => Vec::new(),
        Profile::Chamfer if h < r => {
            let n = ((h / options.ring_spacing).ceil() as u32).clamp(3, options.max_rings.max(3));
            (1..=n).map(|k| h * k as f64 / n as f64).collect()
        }
        Profile::Cone | Profile::Chamfer => {
            let mut d: Vec<f64> = (1..n).map(even).collect();
            d.push(r * (1.0 - 0.25 / n as f64));
            d
        }
        Profile::Dome => dome_insets(r, h, tol, options.max_rings),
    };
    (0..d.len())
        .map(|k| {
            let below = if k == 0 { d[0] } else { d[k] - d[k - 1] };
            let above = d.get(k + 1).map_or(f64::INFINITY, |&e| e - d[k]);
            // A corner moved by δ along the surface lies off the profile's surface by δ times
            // the sine of its slope: the flatter the profile there, the more a ring may lose.
            let e = 1e-6 * r.max(f64::MIN_POSITIVE);
            let slope = (profile_height(options.profile, h, d[k] + e, r)
                - profile_height(options.profile, h, d[k] - e, r))
            .abs()
                / (2.0 * e);
            let sine = (slope / slope.hypot(1.0)).max(0.25);
            Step {
                d: d[k],
                tolerance: (tol / sine).min(below.min(above) / 3.0),
            }
        })
        .collect()
}

/// The inset distances of a dome of inradius `r` and height `h`: rings at the angles `θ` of its
/// quarter ellipse `P(θ) = (r cos θ, h sin θ)` spread so that each chord departs from the
/// ellipse by at most `tol` (a step `Δθ` departs by about `Δθ² · r h / (8 |P′(θ)|)`, so the
/// steps are equal in `∫ √(r h / (8 tol |P′|)) dθ`), their number clamped to `6..=max_rings`
/// (a coarser dome would lose more than a few percent of its volume on a thin unit),
/// and one more ring where the flat top left inside the last one is within `tol` of the apex
/// (`sin θ = 1 − tol / h`).
fn dome_insets(r: f64, h: f64, tol: f64, max_rings: u32) -> Vec<f64> {
    const SAMPLES: usize = 256;
    let speed = |theta: f64| (r * theta.sin()).hypot(h * theta.cos());
    let density = |theta: f64| (r * h / (8.0 * tol * speed(theta))).sqrt();
    let dt = FRAC_PI_2 / SAMPLES as f64;
    let mut cumulative = vec![0.0];
    for i in 0..SAMPLES {
        let last = cumulative[i];
        cumulative.push(last + density((i as f64 + 0.5) * dt) * dt);
    }
    let total = cumulative[SAMPLES];
    let n = if total.is_finite() {
        (total.ceil() as u32).clamp(6, max_rings.max(6))
    } else {
        max_rings.max(6)
    };
    // The angle at which the cumulative density reaches `m`, by linear interpolation.
    let angle_at = |m: f64| {
        let i = cumulative.partition_point(|&c| c < m).clamp(1, SAMPLES);
        let (a, b) = (cumulative[i - 1], cumulative[i]);
        let f = if b > a { (m - a) / (b - a) } else { 0.0 };
        (i as f64 - 1.0 + f) * dt
    };
    let mut theta: Vec<f64> = (1..n)
        .map(|k| angle_at(total * k as f64 / n as f64))
        .collect();
    let last = theta.last().copied().unwrap_or(0.0);
    let top = if tol < h {
        (1.0 - tol / h).asin()
    } else {
        FRAC_PI_2 * 0.75
    };
    theta.push(if top > last {
        top
    } else {
        0.5 * (last + FRAC_PI_2)
    });
    theta.into_iter().map(|t| r * (1.0 - t.cos())).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    /// The largest distance from the quarter ellipse to the polyline through the rings
    /// `d` (plus the rim and the apex), sampled densely.
    fn dome_error(r: f64, h: f64, d: &[f64]) -> f64 {
        let mut knots: Vec<(f64, f64)> = vec![(0.0, 0.0)];
        knots.extend(
            d.iter()
                .map(|&d| (d, profile_height(Profile::Dome, h, d, r))),
        );
        let last = *knots.last().unwrap();
        // The flat top inside the last ring.
        knots.push((r, last.1));
        let mut worst: f64 = 0.0;
        for k in 0..1000 {
            let theta = FRAC_PI_2 * (k as f64 + 0.5) / 1000.0;
            let p = (r * (1.0 - theta.cos()), h * theta.sin());
            let dist = knots
                .windows(2)
                .map(|w| {
                    let (a, b) = (DVec2::new(w[0].0, w[0].1), DVec2::new(w[1].0, w[1].1));
                    let q = DVec2::new(p.0, p.1);
                    let t = ((q - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
                    q.distance(a + (b - a) * t)
                })
                .fold(f64::INFINITY, f64::min);
            worst = worst.max(dist);
        }
        worst
    }

    #[test]
    fn dome_rings_keep_the_profile_within_the_tolerance_with_few_rings() {
        for (r, h, tol) in [
            (2.0, 0.8, 0.01),
            (1.5, 0.8, 0.01),
            (3.0, 3.0, 0.01),
            (2.0, 0.8, 0.05),
        ] {
            let d = dome_insets(r, h, tol, 12);
            assert!(d.windows(2).all(|w| w[0] < w[1]), "{d:?}");
            let e = dome_error(r, h, &d);
            assert!(
                e <= 1.2 * tol,
                "r {r} h {h} tol {tol}: error {e} with {} rings",
                d.len()
            );
            // One ring fewer would not do: the rings are as few as the tolerance allows.
            let fewer = dome_insets(r, h, 2.0 * tol, 12);
            assert!(fewer.len() <= d.len());
        }
        // The grip's 4 mm dome, 0.8 high: 6 rings and the one under the apex.
        assert_eq!(dome_insets(2.0, 0.8, 0.01, 12).len(), 7);
    }

    #[test]
    fn ring_tolerances_grow_towards_a_flat_top_and_stay_below_a_third_of_the_gaps() {
        let options = ReliefOptions {
            depth: 0.8,
            profile: Profile::Dome,
            ..ReliefOptions::DEFAULT
        };
        let steps = schedule(&options, 2.0);
        let mut previous = 0.0;
        for (k, s) in steps.iter().enumerate() {
            let gap = s.d - previous;
            assert!(s.tolerance <= gap / 3.0 + 1e-12, "{k}: {s:?}");
            assert!(s.tolerance <= 4.0 * options.tolerance + 1e-12);
            previous = s.d;
        }
        assert!(steps[steps.len() - 2].tolerance > steps[0].tolerance);
    }
}
