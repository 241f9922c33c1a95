//! Blue noise: Bridson's Poisson-disc sampling at the demonstrated spacing.
//!
//! Every demonstrated unit is a sample and starts the active list. A sample taken from the
//! list tries [`TRIES`] candidates, uniformly distributed in the annulus between `r` and `2r`
//! around it; a candidate is accepted when it lies in the region (its centre, modulo the
//! period) and no sample is closer than `r` (distances measured modulo the period, so the
//! seam is invisible). A sample that yields nothing leaves the list. Random numbers come from
//! SplitMix64 seeded by the caller, so the result depends only on the inputs.
//!
//! # References
//!
//! - R. Bridson, "Fast Poisson Disk Sampling in Arbitrary Dimensions", SIGGRAPH sketches, 2007.
//! - G. L. Steele, D. Lea, C. H. Flood, "Fast splittable pseudorandom number generators",
//!   OOPSLA 2014 (SplitMix64).
//!
//! # Complexity
//!
//! O(n · TRIES) distance tests for n samples, through a hash grid of cell `r/√2`.

use super::PatternError;
use super::domain::Domain;
use super::generator::{Context, Generation, ReportPart};
use super::lattice::Candidate;
use glam::DVec2;
use rustc_hash::FxHashMap;

/// Candidates tried around each active sample.
pub const TRIES: usize = 30;

/// SplitMix64.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A uniform number in `[0, 1)`.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Samples in `domain` at least `r` apart (modulo the period), starting from `seeds` (which
/// are kept even if closer), at most `limit` in all (seeds included).
pub fn sample(domain: &Domain, seeds: &[DVec2], r: f64, seed: u64, limit: usize) -> Vec<DVec2> {
    let cell = r / std::f64::consts::SQRT_2;
    let period = domain.period;
    // Points are stored reduced into one period strip, so neighbours across the seam are
    // found by also looking one period to either side.
    let reduce = |p: DVec2| match period {
        Some(t) => {
            let k = ((p - domain.lo).dot(t) / t.length_squared()).floor();
            p - k * t
        }
        None => p,
    };
    let key = |p: DVec2| ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64);
    let mut grid: FxHashMap<(i64, i64), Vec<u32>> = FxHashMap::default();
    let mut points: Vec<DVec2> = Vec::new();
    let add = |p: DVec2, points: &mut Vec<DVec2>, grid: &mut FxHashMap<(i64, i64), Vec<u32>>| {
        let q = reduce(p);
        grid.entry(key(q)).or_default().push(points.len() as u32);
        points.push(q);
    };
    for &s in seeds {
        add(s, &mut points, &mut grid);
    }
    let far = |p: DVec2, points: &[DVec2], grid: &FxHashMap<(i64, i64), Vec<u32>>| {
        let q = reduce(p);
        let shifts: &[f64] = if period.is_some() {
            &[-1.0, 0.0, 1.0]
        } else {
            &[0.0]
        };
        shifts.iter().all(|&k| {
            let c = q + k * period.unwrap_or(DVec2::ZERO);
            let (x, y) = key(c);
            (x - 2..=x + 2).all(|gx| {
                (y - 2..=y + 2).all(|gy| {
                    grid.get(&(gx, gy))
                        .is_none_or(|v| v.iter().all(|&i| points[i as usize].distance(c) >= r))
                })
            })
        })
    };
    let mut rng = SplitMix64::new(seed);
    let mut active: Vec<u32> = (0..points.len() as u32).collect();
    while !active.is_empty() && points.len() < limit {
        let pick = (rng.next_f64() * active.len() as f64) as usize % active.len();
        let base = points[active[pick] as usize];
        let mut found = false;
        for _ in 0..TRIES {
            let angle = std::f64::consts::TAU * rng.next_f64();
            // Uniform by area in the annulus [r, 2r].
            let rho = r * (1.0 + 3.0 * rng.next_f64()).sqrt();
            let p = base + rho * DVec2::from_angle(angle);
            if domain.contains(p) && far(p, &points, &grid) {
                add(p, &mut points, &mut grid);
                active.push(points.len() as u32 - 1);
                found = true;
                break;
            }
        }
        if !found {
            active.swap_remove(pick);
        }
    }
    points
}

/// `scatter`: blue noise over the domain at the first two units' spacing, seeded by
/// [`super::PatternInput::seed`]; every generated unit takes the first unit's rotation and
/// scale.
///
/// # Errors
/// [`PatternError::CoincidentUnits`], and [`PatternError::TooManyUnits`] when the chart's area
/// holds more than [`super::PatternOptions::max_units`] units at that spacing.
pub(super) fn scatter(cx: &Context) -> Result<Generation, PatternError> {
    let demo = cx.steps.units;
    let s = cx.steps.step(1)?.length();
    let area: f64 = cx
        .input
        .chart
        .corner_uv
        .iter()
        .map(|q| (q[1] - q[0]).perp_dot(q[2] - q[0]).abs() / 2.0)
        .sum();
    let estimate = area / (s * s * 0.5);
    let max_units = cx.input.options.max_units;
    if estimate > max_units as f64 {
        return Err(PatternError::TooManyUnits {
            estimated: estimate as u64,
            limit: max_units,
        });
    }
    let seeds: Vec<DVec2> = demo.iter().map(|d| d.uv).collect();
    let limit = cx.count[0].map_or(usize::MAX, |n| n as usize);
    let points = sample(cx.domain, &seeds, s, cx.input.seed, limit);
    let candidates = points
        .into_iter()
        .enumerate()
        .map(|(k, c)| {
            let d = demo.get(k).unwrap_or(&demo[0]);
            Candidate {
                centre: if k < demo.len() { d.uv } else { c },
                rotation: cx.axis_angle + d.rotation,
                scale: d.scale,
                index: [k as i64, 0],
            }
        })
        .collect();
    let report = ReportPart {
        spacing: vec![s],
        ..ReportPart::NONE
    };
    Ok(Generation { candidates, report })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_is_deterministic_and_uniform_enough() {
        let mut a = SplitMix64::new(7);
        let mut b = SplitMix64::new(7);
        let xs: Vec<f64> = (0..10_000).map(|_| a.next_f64()).collect();
        assert!(xs.iter().all(|&x| (0.0..1.0).contains(&x)));
        assert_eq!(
            xs[9_999],
            (0..10_000).map(|_| b.next_f64()).last().unwrap_or(0.0)
        );
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        assert!((mean - 0.5).abs() < 0.02, "{mean}");
    }
}
