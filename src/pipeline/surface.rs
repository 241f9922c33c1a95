//! From points in space to points in a chart: projection onto the surface, UV by barycentric
//! coordinates, tangent directions mapped into UV, and UV points located in the chart.
//!
//! [`ChartLocator`] buckets the chart's triangles into a uniform grid over their UV box
//! (`crate::cells`); a UV point is looked up in its cell, and in the cells of its copies one
//! and two periods away on a periodic chart. A point a hair outside every triangle (an outline
//! vertex on the region's border) takes the triangle of its cell it is least outside of, with
//! the weights clamped; a point in no triangle's cell is not located. Building is O(t) for t
//! chart triangles, about two per cell; a query is O(1) expected.

use super::session::laid::LaidCache;
use crate::cells::Grid;
use crate::mesh::bvh::{Bvh, ClosestPoint};
use crate::mesh::{Mesh, Vec3};
use crate::param::{Chart, ChartIndex};
use crate::pattern::domain::KeptDomain;
use glam::DVec2;

/// The largest grid side of a [`ChartLocator`], in cells.
const MAX_CELLS: usize = 1024;
/// How far outside a triangle (in barycentric weight) a point may be and still be located.
const OUTSIDE: f64 = 0.05;

/// UV triangles bucketed into a uniform grid over their box, at most 1024 cells a side.
pub struct TriangleGrid {
    grid: Grid,
}

impl TriangleGrid {
    /// The grid of `triangles` (item `i` is `triangles[i]`), cells `spread` times the side of
    /// a square of the mean triangle's share of the box.
    pub fn new(triangles: &[[DVec2; 3]], spread: f64) -> TriangleGrid {
        let corners = triangles.iter().flatten();
        let lo = corners.clone().fold(DVec2::INFINITY, |a, &b| a.min(b));
        let hi = corners.fold(DVec2::NEG_INFINITY, |a, &b| a.max(b));
        let size = (hi - lo).max(DVec2::splat(f64::MIN_POSITIVE));
        let n = triangles.len().max(1) as f64;
        let cell = (size.x * size.y / n).sqrt() * spread;
        let boxes =
            (triangles.iter()).map(|q| (q[0].min(q[1]).min(q[2]), q[0].max(q[1]).max(q[2])));
        TriangleGrid {
            grid: Grid::new(lo, hi, cell, MAX_CELLS, boxes),
        }
    }

    /// The triangles whose boxes meet the cell of `p`; none for a point outside the grid.
    pub fn at(&self, p: DVec2) -> &[u32] {
        match self.grid.cell_within(p) {
            Some((x, y)) => self.grid.items(x, y),
            None => &[],
        }
    }

    /// The triangles whose boxes share a cell with the box `[a, b]`, each once.
    pub fn near_box(&self, a: DVec2, b: DVec2) -> Vec<u32> {
        let Some(range) = self.grid.range(a, b) else {
            return Vec::new();
        };
        let mut out: Vec<u32> = self.grid.items_in(range).collect();
        out.sort_unstable();
        out.dedup();
        out
    }
}

/// A chart's triangles in a grid, for locating UV points.
pub struct ChartLocator {
    grid: TriangleGrid,
}

/// Where a UV point lies in a chart.
#[derive(Clone, Copy, Debug)]
pub struct Located {
    /// The chart entry whose triangle holds it.
    pub entry: usize,
    /// Its barycentric weights in that triangle (clamped into it when a hair outside).
    pub weights: [f64; 3],
    /// The whole number of periods by which the triangle's UV lies from the point: the point
    /// plus `shift` is in the triangle. Zero on a chart without a period.
    pub shift: DVec2,
}

impl ChartLocator {
    /// The grid of `chart`'s triangles.
    pub fn new(chart: &Chart) -> ChartLocator {
        ChartLocator {
            grid: TriangleGrid::new(&chart.corner_uv, 1.5),
        }
    }

    /// Where `uv` lies in `chart` (the chart this grid was made of).
    pub fn locate(&self, chart: &Chart, uv: DVec2) -> Option<Located> {
        let period = chart.period.unwrap_or(DVec2::ZERO);
        let shifts = [0.0, -1.0, 1.0, -2.0, 2.0].map(|k| period * k);
        let mut best: Option<(f64, usize, [f64; 3], DVec2)> = None;
        for (i, &shift) in shifts.iter().enumerate() {
            if i > 0 && period == DVec2::ZERO {
                break;
            }
            let c = uv + shift;
            let items = self.grid.at(c);
            for &entry in items {
                let Some(w) = weights(&chart.corner_uv[entry as usize], c) else {
                    continue;
                };
                let least = w[0].min(w[1]).min(w[2]);
                if best.is_none_or(|(b, ..)| least > b) {
                    best = Some((least, entry as usize, w, shift));
                }
            }
            if best.is_some_and(|(b, ..)| b >= 0.0) {
                break;
            }
        }
        let (least, entry, w, shift) = best.filter(|(b, ..)| *b > -OUTSIDE)?;
        let weights = if least < 0.0 {
            let w = w.map(|x| x.max(0.0));
            let sum: f64 = w.iter().sum();
            w.map(|x| x / sum)
        } else {
            w
        };
        Some(Located {
            entry,
            weights,
            shift,
        })
    }
}

/// What locating points in a chart needs, made once per chart: the mesh face → chart entry
/// index and the UV grid of its triangles.
pub struct ChartLookup {
    /// Each mesh face's entry in the chart.
    pub index: ChartIndex,
    /// The chart's triangles in a grid.
    pub locator: ChartLocator,
    /// The pattern's domain of the chart, built when a pattern is first inferred in it.
    pub domain: KeptDomain,
    /// The units laid at their true size in the chart, kept for the next pattern in it (an
    /// editing session's charts only; `None` elsewhere, where a chart serves one pattern).
    pub laid: Option<LaidCache>,
}

impl ChartLookup {
    /// The lookup of `chart`, a chart of a mesh of `faces` faces.
    pub fn new(chart: &Chart, faces: usize) -> ChartLookup {
        ChartLookup {
            index: ChartIndex::new(chart, faces),
            locator: ChartLocator::new(chart),
            domain: KeptDomain::new(),
            laid: None,
        }
    }

    /// As [`ChartLookup::new`], for a chart that serves pattern after pattern (an editing
    /// session's): it keeps its units laid at their true size.
    pub fn keeping_units(chart: &Chart, faces: usize) -> ChartLookup {
        ChartLookup {
            laid: Some(LaidCache::default()),
            ..ChartLookup::new(chart, faces)
        }
    }
}

/// The barycentric weights of `p` in the UV triangle `q`; `None` for a degenerate one.
pub fn weights(q: &[DVec2; 3], p: DVec2) -> Option<[f64; 3]> {
    let area = (q[1] - q[0]).perp_dot(q[2] - q[0]);
    if area == 0.0 {
        return None;
    }
    let w1 = (p - q[0]).perp_dot(q[2] - q[0]) / area;
    let w2 = (q[1] - q[0]).perp_dot(p - q[0]) / area;
    Some([1.0 - w1 - w2, w1, w2])
}

/// The closest surface point to `p`, which exists for any mesh with a face.
pub fn project(bvh: &Bvh, mesh: &Mesh, p: Vec3) -> Option<ClosestPoint> {
    bvh.closest_point(mesh, p)
}

/// The UV of a surface point on chart entry `entry`.
pub fn uv_of(chart: &Chart, entry: usize, at: &ClosestPoint) -> DVec2 {
    let [a, b, c] = chart.corner_uv[entry];
    let w = at.barycentric;
    a * w.x + b * w.y + c * w.z
}

/// The UV direction of the 3D direction `d` on chart entry `entry` (face `face`): `d` is
/// projected onto the face's plane and mapped by the face's linear map from 3D to UV. `None`
/// when `d` is (nearly) normal to the face.
pub fn uv_direction(mesh: &Mesh, chart: &Chart, entry: usize, d: Vec3) -> Option<DVec2> {
    let face = chart.faces[entry] as usize;
    let [p0, p1, p2] = mesh.corners(face);
    let (e1, e2) = (p1 - p0, p2 - p0);
    let n = e1.cross(e2);
    let nn = n.length_squared();
    if nn == 0.0 {
        return None;
    }
    let tangent = d - n * (d.dot(n) / nn);
    if tangent.length_squared() < 1e-6 * d.length_squared() {
        return None;
    }
    // tangent = a·e1 + b·e2: solve the 2×2 normal equations.
    let (g11, g12, g22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let (r1, r2) = (tangent.dot(e1), tangent.dot(e2));
    let det = g11 * g22 - g12 * g12;
    let a = (r1 * g22 - r2 * g12) / det;
    let b = (g11 * r2 - g12 * r1) / det;
    let [u0, u1, u2] = chart.corner_uv[entry];
    let out = (u1 - u0) * a + (u2 - u0) * b;
    (out.length() > 0.0).then(|| out.normalize())
}

/// The pattern's first axis for a single unit on chart entry `entry`: model +X projected onto
/// the tangent plane, or +Y where X is nearly normal (hints.md), as a UV unit vector.
pub fn default_axis(mesh: &Mesh, chart: &Chart, entry: usize) -> DVec2 {
    let face = chart.faces[entry] as usize;
    let n = mesh.face_cross(face).normalize_or_zero();
    let d = if n.x.abs() > 0.9 { Vec3::Y } else { Vec3::X };
    uv_direction(mesh, chart, entry, d).unwrap_or(DVec2::X)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::param::{ChartIndex, ChartOptions, chart};

    #[test]
    fn uv_directions_follow_a_flat_chart() {
        // A square in the z = 0 plane: its chart is a rigid motion of the plane.
        let mesh = Mesh::new(
            vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(10.0, 0.0, 0.0),
                Vec3::new(10.0, 10.0, 0.0),
                Vec3::new(0.0, 10.0, 0.0),
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        );
        let c = chart(&mesh, &[0, 1], &ChartOptions::DEFAULT).unwrap();
        let x = uv_direction(&mesh, &c, 0, Vec3::X).unwrap();
        let y = uv_direction(&mesh, &c, 0, Vec3::Y).unwrap();
        assert!((x.dot(y)).abs() < 1e-6, "{x} ⟂ {y}");
        // Counter-clockwise seen from +z: X turned by +90° is Y.
        assert!((x.perp() - y).length() < 1e-6, "{x} then {y}");
        assert!(uv_direction(&mesh, &c, 0, Vec3::Z).is_none());
        let bvh = Bvh::new(&mesh);
        let at = project(&bvh, &mesh, Vec3::new(2.0, 7.0, 3.0)).unwrap();
        let index = ChartIndex::new(&c, 2);
        let entry = index.entry(at.face).unwrap();
        let origin = project(&bvh, &mesh, Vec3::ZERO).unwrap();
        let o = uv_of(&c, index.entry(origin.face).unwrap(), &origin);
        let d = uv_of(&c, entry, &at) - o;
        assert!((d - (x * 2.0 + y * 7.0)).length() < 1e-6, "{d}");
    }
}
