//! The region's UV domain: point location and footprint containment, modulo the period.
//!
//! The domain `D` is the union of a chart's UV triangles. On a periodic chart (period `T`) the
//! region is the strip `S = ∪ₖ (D + k·T)`; on any other chart `S = D`. Its border is made of
//! the triangle sides that no other region face shares: sides on a mesh edge with one region
//! face, and both copies of an edge the chart cut open, except the seam of a periodic chart
//! (where the neighbour sits one period away, so the side is inside `S`).
//!
//! - **Point location**: a uniform grid over the UV box, about one cell per triangle, lists the
//!   triangles whose boxes meet each cell; a point is inside a triangle when no two of the exact
//!   orientations (`robust::orient2d`) of its sides disagree in sign (points on a side count).
//! - **Footprints**: a ring lies wholly inside `S` when one of its vertices is in `S`, none of
//!   its edges meets a border edge (touching counts, so a unit that grazes the border does not
//!   fit), and no border vertex lies inside it (a hole of the region under the unit). A ring
//!   overlaps `S` when one of its vertices is in `S`, an edge meets the border, or a border
//!   vertex lies inside it. Border edges are found through a second uniform grid; on a periodic
//!   chart the tests run for every shift `k·T` that brings the ring over `D`'s box.
//!
//! - **Kept**: [`KeptDomain`] builds a chart's domain at its first use and hands out the same
//!   one after, for a chart that is used again (the editor's, between suggestions).
//!
//! # Complexity
//!
//! Building is O(F) for F region faces (plus the border's length); a point query is O(1) on a
//! chart of well-shaped triangles; a ring of n vertices costs O(n + the border edges near it).

use crate::mesh::Mesh;
use crate::param::Chart;
use crate::shape::ring;
use glam::DVec2;
use rustc_hash::{FxHashMap, FxHashSet};
use std::sync::OnceLock;

/// A uniform grid of item boxes: the items whose box meets each cell, in compressed rows.
#[derive(Debug)]
struct Grid {
    lo: DVec2,
    inv_cell: DVec2,
    nx: usize,
    ny: usize,
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Grid {
    /// A grid over `[lo, hi]` with about `target` cells, holding `boxes`.
    fn new(lo: DVec2, hi: DVec2, target: usize, boxes: &[(DVec2, DVec2)]) -> Grid {
        let size = (hi - lo).max(DVec2::splat(f64::MIN_POSITIVE));
        let aspect = size.x / size.y;
        let target = target.max(1) as f64;
        let nx = ((target * aspect).sqrt().ceil() as usize).clamp(1, 4096);
        let ny = ((target / aspect).sqrt().ceil() as usize).clamp(1, 4096);
        let inv_cell = DVec2::new(nx as f64 / size.x, ny as f64 / size.y);
        let mut grid = Grid {
            lo,
            inv_cell,
            nx,
            ny,
            start: Vec::new(),
            items: Vec::new(),
        };
        let ranges: Vec<Option<[usize; 4]>> = boxes
            .iter()
            .map(|&(a, b)| {
                let (x0, x1, y0, y1) = grid.cell_range(a, b);
                Some([x0, x1, y0, y1])
            })
            .collect();
        (grid.start, grid.items) = crate::cells::bucket(nx, ny, &ranges);
        grid
    }

    fn cell_range(&self, a: DVec2, b: DVec2) -> (usize, usize, usize, usize) {
        let ix = |x: f64| {
            (((x - self.lo.x) * self.inv_cell.x).floor().max(0.0) as usize).min(self.nx - 1)
        };
        let iy = |y: f64| {
            (((y - self.lo.y) * self.inv_cell.y).floor().max(0.0) as usize).min(self.ny - 1)
        };
        (ix(a.x), ix(b.x), iy(a.y), iy(b.y))
    }

    /// The items listed in the cells that box `[a, b]` meets (with repeats).
    fn query(&self, a: DVec2, b: DVec2, mut f: impl FnMut(u32) -> bool) -> bool {
        let (x0, x1, y0, y1) = self.cell_range(a, b);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let c = y * self.nx + x;
                for &i in &self.items[self.start[c] as usize..self.start[c + 1] as usize] {
                    if f(i) {
                        return true;
                    }
                }
            }
        }
        false
    }
}

fn bbox(points: impl IntoIterator<Item = DVec2>) -> (DVec2, DVec2) {
    points.into_iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(p), hi.max(p)),
    )
}

/// The region's UV domain; see the [module documentation](self).
#[derive(Debug)]
pub struct Domain {
    triangles: Vec<[DVec2; 3]>,
    triangle_grid: Grid,
    border: Vec<[DVec2; 2]>,
    /// For each border edge, whether it is a side of an edge the chart cut open (the region
    /// goes on beyond it, elsewhere in the chart) rather than of the region's own border.
    cut_side: Vec<bool>,
    border_grid: Grid,
    /// The UV box of `D`.
    pub lo: DVec2,
    /// The UV box of `D`.
    pub hi: DVec2,
    /// The chart's period.
    pub period: Option<DVec2>,
    /// The range of `p · T̂` over `D` (periodic charts only).
    along: (f64, f64),
}

/// How far outside a triangle, relative to the domain's diagonal, a point on a periodic chart
/// still counts as inside it (see [`Domain::contains`]).
pub const SEAM_TOLERANCE: f64 = 1e-9;

impl Domain {
    /// The domain of `chart`, a chart of a region of `mesh`.
    ///
    /// # Errors
    /// The first chart face that is not a face of `mesh`.
    pub fn new(mesh: &Mesh, chart: &Chart) -> Result<Domain, u32> {
        let mut uses: FxHashMap<[u32; 2], u32> = FxHashMap::default();
        for &f in &chart.faces {
            let t = mesh.triangles.get(f as usize).ok_or(f)?;
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *uses.entry([a.min(b), a.max(b)]).or_default() += 1;
            }
        }
        let seam: FxHashSet<[u32; 2]> = chart.seam_edges.iter().copied().collect();
        let cut: FxHashSet<[u32; 2]> = chart
            .cut_edges
            .iter()
            .copied()
            .filter(|e| chart.period.is_none() || !seam.contains(e))
            .collect();
        let (mut border, mut cut_side) = (Vec::new(), Vec::new());
        for (&f, q) in chart.faces.iter().zip(&chart.corner_uv) {
            let t = mesh.triangles[f as usize];
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let e = [a.min(b), a.max(b)];
                let open = uses.get(&e) == Some(&1);
                if open || cut.contains(&e) {
                    border.push([q[k], q[(k + 1) % 3]]);
                    cut_side.push(!open);
                }
            }
        }
        let triangles = chart.corner_uv.clone();
        let (lo, hi) = bbox(triangles.iter().flatten().copied());
        let boxes: Vec<_> = triangles.iter().map(|t| bbox(t.iter().copied())).collect();
        let triangle_grid = Grid::new(lo, hi, triangles.len(), &boxes);
        let boxes: Vec<_> = border.iter().map(|s| bbox(s.iter().copied())).collect();
        let border_grid = Grid::new(lo, hi, border.len(), &boxes);
        let period = chart.period.filter(|t| t.length() > 0.0 && t.is_finite());
        let along = match period {
            Some(t) => {
                let d = t.normalize();
                triangles
                    .iter()
                    .flatten()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                        (a.min(p.dot(d)), b.max(p.dot(d)))
                    })
            }
            None => (0.0, 0.0),
        };
        Ok(Domain {
            triangles,
            triangle_grid,
            border,
            cut_side,
            border_grid,
            lo,
            hi,
            period,
            along,
        })
    }

    /// The diagonal of `D`'s box.
    pub fn diagonal(&self) -> f64 {
        (self.hi - self.lo).length()
    }

    /// The shifts `k` for which `k·T` moves points whose `p · T̂` spans `[min, max]` over `D`
    /// (just `0` on a chart without a period).
    pub fn shifts(&self, min: f64, max: f64) -> std::ops::RangeInclusive<i64> {
        match self.period {
            Some(t) => {
                let len = t.length();
                let k0 = ((min - self.along.1) / len).ceil() as i64;
                let k1 = ((max - self.along.0) / len).floor() as i64;
                k0..=k1
            }
            None => 0..=0,
        }
    }

    fn along_range(&self, points: &[DVec2]) -> (f64, f64) {
        match self.period {
            Some(t) => {
                let d = t.normalize();
                points
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                        (a.min(p.dot(d)), b.max(p.dot(d)))
                    })
            }
            None => (0.0, 0.0),
        }
    }

    fn offset(&self, k: i64) -> DVec2 {
        self.period.map_or(DVec2::ZERO, |t| k as f64 * t)
    }

    /// Whether `p` lies in `D` itself (not shifted). On a periodic chart the two copies of a
    /// seam edge are shifted by `T` in floating point, so they are not exactly parallel: a point
    /// on the seam can fall between them by a rounding error. There, and only there, a point
    /// within [`SEAM_TOLERANCE`] × the domain's diagonal of a triangle counts as inside it.
    fn in_triangles(&self, p: DVec2) -> bool {
        let eps = match self.period {
            Some(_) => SEAM_TOLERANCE * self.diagonal(),
            None => 0.0,
        };
        let margin = DVec2::splat(eps);
        if !(p.cmpge(self.lo - margin).all() && p.cmple(self.hi + margin).all()) {
            return false;
        }
        self.triangle_grid.query(p - margin, p + margin, |i| {
            let [a, b, c] = self.triangles[i as usize];
            let s = [
                ring::orient(a, b, p),
                ring::orient(b, c, p),
                ring::orient(c, a, p),
            ];
            let pos = s.iter().any(|&x| x > 0.0);
            let neg = s.iter().any(|&x| x < 0.0);
            if !(pos && neg) {
                return true;
            }
            if eps == 0.0 {
                return false;
            }
            // Signed distances to the three sides' lines, in the triangle's orientation.
            let sign = ring::orient(a, b, c).signum();
            [(a, b, s[0]), (b, c, s[1]), (c, a, s[2])]
                .iter()
                .all(|&(u, v, o)| sign * o >= -eps * (v - u).length())
        })
    }

    /// Whether `p` lies in the region's domain `S` (modulo the period).
    pub fn contains(&self, p: DVec2) -> bool {
        let (a, b) = self.along_range(&[p]);
        self.shifts(a, b)
            .any(|k| self.in_triangles(p - self.offset(k)))
    }

    /// Whether a border edge meets the ring `r` (shifted by `-k·T`), or a border vertex lies
    /// inside it; with `cuts` false, the sides of cut edges do not count.
    fn ring_meets_border(&self, r: &[DVec2], cuts: bool) -> bool {
        let counts = |e: u32| cuts || !self.cut_side[e as usize];
        let n = r.len();
        for i in 0..n {
            let (a, b) = (r[i], r[(i + 1) % n]);
            let hit = self.border_grid.query(a.min(b), a.max(b), |e| {
                let [c, d] = self.border[e as usize];
                counts(e) && ring::segments_intersect(a, b, c, d)
            });
            if hit {
                return true;
            }
        }
        let (lo, hi) = bbox(r.iter().copied());
        self.border_grid.query(lo, hi, |e| {
            let c = self.border[e as usize][0];
            counts(e) && c.cmpge(lo).all() && c.cmple(hi).all() && ring::point_inside(c, r)
        })
    }

    fn meets_border(&self, r: &[DVec2], cuts: bool) -> bool {
        let (a, b) = self.along_range(r);
        self.shifts(a, b).any(|k| {
            let o = self.offset(k);
            if o == DVec2::ZERO {
                self.ring_meets_border(r, cuts)
            } else {
                let shifted: Vec<DVec2> = r.iter().map(|&p| p - o).collect();
                self.ring_meets_border(&shifted, cuts)
            }
        })
    }

    /// Whether every ring lies wholly inside the domain (closed rings, counter-clockwise or
    /// not); a ring that touches the border does not.
    pub fn fits(&self, rings: &[Vec<DVec2>]) -> bool {
        rings
            .iter()
            .all(|r| !r.is_empty() && self.contains(r[0]) && !self.meets_border(r, true))
    }

    /// Whether rings around a point `center` of the domain meet none of the region's own
    /// border: they may cross edges the chart cut open, where the region goes on (a unit laid
    /// at its true size is carried to both sides of such a cut).
    pub fn fits_across_cuts(&self, center: DVec2, rings: &[Vec<DVec2>]) -> bool {
        self.contains(center) && rings.iter().all(|r| !self.meets_border(r, false))
    }

    /// Whether some ring overlaps the domain.
    pub fn overlaps(&self, rings: &[Vec<DVec2>]) -> bool {
        rings
            .iter()
            .any(|r| r.iter().any(|&p| self.contains(p)) || self.meets_border(r, true))
    }

    /// The number of border edges (for the report).
    pub fn border_edges(&self) -> usize {
        self.border.len()
    }

    /// Whether this is the domain of `chart`: the same UV triangles, bit for bit, and the same
    /// period. O(F).
    pub fn is_of(&self, chart: &Chart) -> bool {
        let period = chart.period.filter(|t| t.length() > 0.0 && t.is_finite());
        self.triangles == chart.corner_uv && self.period == period
    }
}

/// One chart's [`Domain`], built at its first use and kept: [`KeptDomain::get_or_build`]
/// builds it once (O(F)) and returns the same one after (O(1)).
///
/// It must only ever be asked for the domain of one chart of one mesh (the chart it is kept
/// with); a debug build checks that the chart is the same.
#[derive(Debug, Default)]
pub struct KeptDomain {
    cell: OnceLock<Domain>,
}

impl KeptDomain {
    /// Nothing built yet.
    pub fn new() -> KeptDomain {
        KeptDomain::default()
    }

    /// The domain of `chart`, a chart of a region of `mesh`: the one kept, or built now.
    ///
    /// # Errors
    /// As [`Domain::new`]: the first chart face that is not a face of `mesh` (nothing is kept
    /// then).
    pub fn get_or_build(&self, mesh: &Mesh, chart: &Chart) -> Result<&Domain, u32> {
        if let Some(domain) = self.cell.get() {
            debug_assert!(domain.is_of(chart), "a kept domain asked for another chart");
            return Ok(domain);
        }
        let domain = Domain::new(mesh, chart)?;
        Ok(self.cell.get_or_init(|| domain))
    }

    /// Whether the domain has been built.
    pub fn is_built(&self) -> bool {
        self.cell.get().is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Vec3;
    use crate::param::{ChartOptions, chart};
    use crate::pattern::{Demonstrated, PatternInput, PatternOptions, infer, infer_in};
    use crate::shape::PolygonWithHoles;
    use crate::vocab::{Edge, Pattern};

    #[test]
    fn a_kept_domain_is_built_once_and_infers_what_a_new_one_does() {
        let mesh = crate::mesh::primitives::grid_box(6, Vec3::new(20.0, 12.0, 2.0));
        let top: Vec<u32> = (0..mesh.triangles.len() as u32)
            .filter(|&f| mesh.face_cross(f as usize).normalize().z > 0.99)
            .collect();
        let chart = chart(&mesh, &top, &ChartOptions::DEFAULT).unwrap();
        let kept = KeptDomain::new();
        assert!(!kept.is_built());
        let first: *const Domain = kept.get_or_build(&mesh, &chart).unwrap();
        let again: *const Domain = kept.get_or_build(&mesh, &chart).unwrap();
        assert!(kept.is_built());
        assert_eq!(first, again, "built once");
        let domain = kept.get_or_build(&mesh, &chart).unwrap();
        assert!(domain.is_of(&chart));
        let fresh = Domain::new(&mesh, &chart).unwrap();
        assert_eq!((domain.lo, domain.hi), (fresh.lo, fresh.hi));
        assert_eq!(domain.border_edges(), fresh.border_edges());
        // A pattern in the kept domain is the pattern `infer` makes.
        let center = (domain.lo + domain.hi) / 2.0 - DVec2::new(1.5, 0.0);
        let demonstrated = [center, center + DVec2::new(3.0, 0.0)].map(|uv| Demonstrated {
            uv,
            rotation: 0.0,
            scale: 1.0,
        });
        let shape = vec![PolygonWithHoles::new(crate::shape::circle(1.0, 0.01))];
        let input = PatternInput {
            pattern: Pattern::Line,
            count: None,
            edge: Edge::Whole,
            demonstrated: &demonstrated,
            stroke: None,
            first_axis: DVec2::X,
            shape: &shape,
            mesh: &mesh,
            chart: &chart,
            seed: 1,
            options: PatternOptions::DEFAULT,
        };
        let layout = infer(&input).unwrap();
        assert!(layout.placements.len() > 2);
        assert_eq!(infer_in(&input, domain).unwrap(), layout);
        // A chart of other faces is not this domain's.
        let fewer = chart_of(&mesh, &top[..top.len() - 4]);
        assert!(!domain.is_of(&fewer));
        // A chart naming a face beyond the mesh keeps nothing.
        let mut beyond = chart.clone();
        beyond.faces[0] = mesh.triangles.len() as u32;
        let none = KeptDomain::new();
        assert_eq!(
            none.get_or_build(&mesh, &beyond).err(),
            Some(mesh.triangles.len() as u32)
        );
        assert!(!none.is_built());
    }

    fn chart_of(mesh: &Mesh, faces: &[u32]) -> Chart {
        chart(mesh, faces, &ChartOptions::DEFAULT).unwrap()
    }
}
