//! From a chart back to the surface: the 3D point of a UV point, for drawing a plan's units.
//!
//! Method: a UV point is located in the chart ([`ChartLocator`]) and lifted by its barycentric
//! coordinates in the triangle that holds it. A plan's polygons are lifted in parallel.
//!
//! # Complexity
//! Building: O(t) for t chart triangles. A query: O(1) expected.

use super::super::plan::Plan;
use super::super::report::DroppedUnit;
use super::LiveUnit;
use crate::mesh::{Mesh, Vec3};
use crate::param::Chart;
use crate::pipeline::surface::{ChartLocator, ChartLookup};
use glam::DVec2;
use rayon::prelude::*;

/// A chart's triangles in a grid, for lifting UV points to the surface.
pub struct ChartLift<'a> {
    mesh: &'a Mesh,
    chart: &'a Chart,
    locator: &'a ChartLocator,
}

impl<'a> ChartLift<'a> {
    /// Lifts from `chart`, a chart of `mesh`, through its lookup.
    pub fn new(mesh: &'a Mesh, chart: &'a Chart, lookup: &'a ChartLookup) -> ChartLift<'a> {
        ChartLift {
            mesh,
            chart,
            locator: &lookup.locator,
        }
    }

    /// The surface point at `uv` and the outward normal of its face.
    pub fn point(&self, uv: DVec2) -> Option<(Vec3, Vec3)> {
        let at = self.locator.locate(self.chart, uv)?;
        let face = self.chart.faces[at.entry] as usize;
        let [a, b, c] = self.mesh.corners(face);
        let w = at.weights;
        let point = a * w[0] + b * w[1] + c * w[2];
        Some((point, self.mesh.face_cross(face).normalize_or_zero()))
    }

    /// Every unit of `plan` on the surface, the `dropped` ones marked; a unit whose centre
    /// cannot be lifted is left out.
    pub fn units(&self, plan: &Plan, dropped: &[DroppedUnit]) -> Vec<LiveUnit> {
        // Each placed polygon's rings lifted (in parallel: a lattice's outlines are thousands
        // of points, each located in the chart), then gathered by unit in the plan's order.
        let lifted: Vec<Vec<Vec<[f64; 3]>>> = (plan.placed.par_iter())
            .map(|placed| {
                (std::iter::once(&placed.outer).chain(&placed.holes))
                    .flat_map(|ring| self.ring(ring))
                    .collect()
            })
            .collect();
        let mut outlines: Vec<Vec<Vec<[f64; 3]>>> = vec![Vec::new(); plan.report.units.len()];
        for (placed, pieces) in plan.placed.iter().zip(lifted) {
            if let Some(outline) = outlines.get_mut(placed.unit as usize) {
                outline.extend(pieces);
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
        let lookup = ChartLookup::new(&c, mesh.triangles.len());
        let lift = ChartLift::new(&mesh, &c, &lookup);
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
