//! The distance from a UV point to the nearest unit boundary, and which shape that boundary
//! belongs to: a uniform grid of boundary segments searched in growing square rings of cells.
//!
//! # Complexity
//!
//! Building is linear in the segments (times the cells each covers); a query visits the cells
//! within the distance found, about a constant number for points near a boundary.

use crate::cells::Grid;
use glam::DVec2;

/// Boundary segments of shapes, bucketed in a grid.
#[derive(Debug)]
pub struct Nearest {
    grid: Grid,
    segments: Vec<[DVec2; 2]>,
    shape: Vec<u32>,
}

/// The distance from `p` to the segment `s`.
pub(super) fn segment_distance(p: DVec2, s: &[DVec2; 2]) -> f64 {
    let d = s[1] - s[0];
    let len2 = d.length_squared();
    let t = if len2 > 0.0 {
        ((p - s[0]).dot(d) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(s[0] + t * d)
}

impl Nearest {
    /// A grid over the rings of `shapes` (each a list of rings); segment ids map to shape ids.
    pub fn new<'a>(shapes: impl IntoIterator<Item = &'a [Vec<DVec2>]>) -> Nearest {
        let mut segments = Vec::new();
        let mut shape = Vec::new();
        for (s, rings) in shapes.into_iter().enumerate() {
            for ring in rings {
                for i in 0..ring.len() {
                    segments.push([ring[i], ring[(i + 1) % ring.len()]]);
                    shape.push(s as u32);
                }
            }
        }
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        let mut total = 0.0;
        for s in &segments {
            lo = lo.min(s[0]).min(s[1]);
            hi = hi.max(s[0]).max(s[1]);
            total += s[0].distance(s[1]);
        }
        if segments.is_empty() {
            lo = DVec2::ZERO;
            hi = DVec2::ONE;
        }
        // About two segment lengths per cell, at most 2048 cells a side.
        let mean = total / segments.len().max(1) as f64;
        let boxes = segments.iter().map(|s| (s[0].min(s[1]), s[0].max(s[1])));
        Nearest {
            grid: Grid::new(lo, hi, 2.0 * mean, 2048, boxes),
            segments,
            shape,
        }
    }

    /// The distance from `p` to the nearest boundary segment and that segment's shape, or
    /// `None` when there is no segment (or `p` is not finite).
    pub fn nearest(&self, p: DVec2) -> Option<(f64, u32)> {
        if self.segments.is_empty() {
            return None;
        }
        let (cx, cy) = self.grid.cell_of(p)?;
        let (nx, ny) = self.grid.sides();
        let mut best: Option<(f64, u32)> = None;
        for r in 0..=nx.max(ny) {
            let (x0, x1) = (cx.saturating_sub(r), (cx + r).min(nx - 1));
            let (y0, y1) = (cy.saturating_sub(r), (cy + r).min(ny - 1));
            for y in y0..=y1 {
                for x in x0..=x1 {
                    // Only the cells on the ring's rim are new.
                    if x.abs_diff(cx) != r && y.abs_diff(cy) != r {
                        continue;
                    }
                    for &s in self.grid.items(x, y) {
                        let d = segment_distance(p, &self.segments[s as usize]);
                        if best.is_none_or(|(b, _)| d < b) {
                            best = Some((d, self.shape[s as usize]));
                        }
                    }
                }
            }
            // Every cell of the next ring is at least r cells away from p's cell.
            if let Some((b, _)) = best
                && b <= r as f64 * self.grid.cell()
            {
                break;
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_agrees_with_brute_force() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let shapes: Vec<Vec<Vec<DVec2>>> = (0..30)
            .map(|_| {
                let c = DVec2::new(next() * 50.0, next() * 20.0);
                vec![
                    (0..7)
                        .map(|k| c + (0.5 + next()) * DVec2::from_angle(k as f64 * 0.9))
                        .collect(),
                ]
            })
            .collect();
        let grid = Nearest::new(shapes.iter().map(|s| s.as_slice()));
        for _ in 0..500 {
            let p = DVec2::new(next() * 60.0 - 5.0, next() * 30.0 - 5.0);
            let (d, s) = grid.nearest(p).unwrap();
            let mut brute = (f64::INFINITY, 0);
            for (i, shape) in shapes.iter().enumerate() {
                let ring = &shape[0];
                for k in 0..ring.len() {
                    let e = segment_distance(p, &[ring[k], ring[(k + 1) % ring.len()]]);
                    if e < brute.0 {
                        brute = (e, i as u32);
                    }
                }
            }
            assert!((d - brute.0).abs() < 1e-12, "{p}: {d} vs {}", brute.0);
            if (d - brute.0).abs() == 0.0 {
                assert_eq!(s, brute.1);
            }
        }
    }
}
