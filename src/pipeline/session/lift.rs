//! From a chart back to the surface: the 3D point of a UV point, for drawing a plan's units.
//!
//! Method: the chart's triangles are bucketed into a uniform grid over their UV box
//! (`crate::cells`); a UV point is looked up in its cell, and in the cells of its copies one
//! and two periods away on a periodic chart, and lifted by its barycentric coordinates in the
//! triangle that holds it. A point a hair outside every triangle (an outline vertex on the
//! region's border) takes the triangle of its cell it is least outside of, with the weights
//! clamped; a point in no triangle's cell is not lifted.
//!
//! # Complexity
//! Building: O(t) for t chart triangles, about two per cell. A query: O(1) expected.

use super::super::plan::Plan;
use super::super::report::DroppedUnit;
use super::LiveUnit;
use crate::mesh::{Mesh, Vec3};
use crate::param::Chart;
use glam::DVec2;

/// The largest grid side, in cells.
const MAX_CELLS: usize = 1024;
/// How far outside a triangle (in barycentric weight) a point may be and still be lifted.
const OUTSIDE: f64 = 0.05;

/// A chart's triangles in a grid, for lifting UV points to the surface.
pub struct ChartLift<'a> {
    mesh: &'a Mesh,
    chart: &'a Chart,
    lo: DVec2,
    cell: f64,
    nx: usize,
    ny: usize,
    start: Vec<u32>,
    items: Vec<u32>,
}

impl<'a> ChartLift<'a> {
    /// The grid of `chart`, a chart of `mesh`.
    pub fn new(mesh: &'a Mesh, chart: &'a Chart) -> ChartLift<'a> {
        let corners = chart.corner_uv.iter().flatten();
        let lo = corners.clone().fold(DVec2::INFINITY, |a, &b| a.min(b));
        let hi = corners.fold(DVec2::NEG_INFINITY, |a, &b| a.max(b));
        let size = (hi - lo).max(DVec2::splat(f64::MIN_POSITIVE));
        let n = chart.corner_uv.len().max(1) as f64;
        let cell = ((size.x * size.y / n).sqrt() * 1.5)
            .max(size.max_element() / MAX_CELLS as f64)
            .max(f64::MIN_POSITIVE);
        let side = |s: f64| ((s / cell).ceil() as usize).clamp(1, MAX_CELLS);
        let (nx, ny) = (side(size.x), side(size.y));
        let mut lift = ChartLift {
            mesh,
            chart,
            lo,
            cell,
            nx,
            ny,
            start: Vec::new(),
            items: Vec::new(),
        };
        let ranges: Vec<Option<[usize; 4]>> = (chart.corner_uv.iter())
            .map(|q| {
                let a = q[0].min(q[1]).min(q[2]);
                let b = q[0].max(q[1]).max(q[2]);
                let (x0, y0) = lift.cell_of(a)?;
                let (x1, y1) = lift.cell_of(b)?;
                Some([x0, x1, y0, y1])
            })
            .collect();
        (lift.start, lift.items) = crate::cells::bucket(nx, ny, &ranges);
        lift
    }

    /// The cell of `p`, clamped into the grid; `None` for a non-finite point.
    fn cell_of(&self, p: DVec2) -> Option<(usize, usize)> {
        let c = (p - self.lo) / self.cell;
        if !c.is_finite() {
            return None;
        }
        let clamp = |v: f64, n: usize| (v.max(0.0) as usize).min(n - 1);
        Some((clamp(c.x, self.nx), clamp(c.y, self.ny)))
    }

    /// The surface point at `uv` and the outward normal of its face.
    pub fn point(&self, uv: DVec2) -> Option<(Vec3, Vec3)> {
        let period = self.chart.period.unwrap_or(DVec2::ZERO);
        let copies = [0.0, -1.0, 1.0, -2.0, 2.0].map(|k| uv + period * k);
        let mut best: Option<(f64, usize, [f64; 3])> = None;
        for (i, &c) in copies.iter().enumerate() {
            if i > 0 && period == DVec2::ZERO {
                break;
            }
            let inside_grid = (c - self.lo).cmpge(DVec2::ZERO).all()
                && (c - self.lo)
                    .cmple(DVec2::new(self.nx as f64, self.ny as f64) * self.cell)
                    .all();
            let Some((x, y)) = self.cell_of(c).filter(|_| inside_grid) else {
                continue;
            };
            let cell = y * self.nx + x;
            let items = &self.items[self.start[cell] as usize..self.start[cell + 1] as usize];
            for &entry in items {
                let Some(w) = weights(&self.chart.corner_uv[entry as usize], c) else {
                    continue;
                };
                let least = w[0].min(w[1]).min(w[2]);
                if best.is_none_or(|(b, _, _)| least > b) {
                    best = Some((least, entry as usize, w));
                }
            }
            if best.is_some_and(|(b, _, _)| b >= 0.0) {
                break;
            }
        }
        let (least, entry, w) = best.filter(|(b, _, _)| *b > -OUTSIDE)?;
        let w = if least < 0.0 {
            let w = w.map(|x| x.max(0.0));
            let sum: f64 = w.iter().sum();
            w.map(|x| x / sum)
        } else {
            w
        };
        let face = self.chart.faces[entry] as usize;
        let [a, b, c] = self.mesh.corners(face);
        let point = a * w[0] + b * w[1] + c * w[2];
        Some((point, self.mesh.face_cross(face).normalize_or_zero()))
    }

    /// Every unit of `plan` on the surface, the `dropped` ones marked; a unit whose centre
    /// cannot be lifted is left out.
    pub fn units(&self, plan: &Plan, dropped: &[DroppedUnit]) -> Vec<LiveUnit> {
        let mut outlines: Vec<Vec<Vec<[f64; 3]>>> = vec![Vec::new(); plan.report.units.len()];
        for placed in &plan.placed {
            let Some(outline) = outlines.get_mut(placed.unit as usize) else {
                continue;
            };
            for ring in std::iter::once(&placed.outer).chain(&placed.holes) {
                outline.extend(self.ring(ring));
            }
        }
        (plan.report.units.iter().zip(outlines).enumerate())
            .filter_map(|(k, (unit, outline))| {
                let (center, normal) = self.point(DVec2::from_array(unit.uv))?;
                Some(LiveUnit {
                    center: center.to_array(),
                    normal: normal.to_array(),
                    outline,
                    demonstrated: unit.demonstrated,
                    dropped: dropped.iter().any(|d| d.unit == k),
                })
            })
            .collect()
    }

    /// A closed UV ring on the surface, as the pieces that lift.
    fn ring(&self, ring: &[DVec2]) -> Vec<Vec<[f64; 3]>> {
        let mut pieces: Vec<Vec<[f64; 3]>> = vec![Vec::new()];
        for p in ring.iter().chain(ring.first()) {
            match self.point(*p) {
                Some((q, _)) => pieces.last_mut().expect("one piece").push(q.to_array()),
                None if pieces.last().is_some_and(|l| !l.is_empty()) => pieces.push(Vec::new()),
                None => {}
            }
        }
        pieces.retain(|p| p.len() >= 2);
        pieces
    }
}

/// The barycentric weights of `p` in the UV triangle `q`; `None` for a degenerate one.
fn weights(q: &[DVec2; 3], p: DVec2) -> Option<[f64; 3]> {
    let area = (q[1] - q[0]).perp_dot(q[2] - q[0]);
    if area == 0.0 {
        return None;
    }
    let w1 = (p - q[0]).perp_dot(q[2] - q[0]) / area;
    let w2 = (q[1] - q[0]).perp_dot(p - q[0]) / area;
    Some([1.0 - w1 - w2, w1, w2])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::param::{ChartOptions, chart};

    #[test]
    fn a_flat_chart_lifts_back_to_its_points() {
        let mesh = crate::mesh::primitives::grid_box(4, Vec3::new(10.0, 6.0, 2.0));
        let top: Vec<u32> = (0..mesh.triangles.len() as u32)
            .filter(|&f| mesh.face_cross(f as usize).normalize().z > 0.99)
            .collect();
        let c = chart(&mesh, &top, &ChartOptions::DEFAULT).unwrap();
        let lift = ChartLift::new(&mesh, &c);
        for (entry, q) in c.corner_uv.iter().enumerate() {
            let centroid = (q[0] + q[1] + q[2]) / 3.0;
            let (p, n) = lift.point(centroid).unwrap();
            let [a, b, d] = mesh.corners(c.faces[entry] as usize);
            assert!((p - (a + b + d) / 3.0).length() < 1e-9, "{p}");
            assert!((n - Vec3::Z).length() < 1e-9, "{n}");
        }
        assert!(lift.point(DVec2::splat(1e6)).is_none());
    }
}
