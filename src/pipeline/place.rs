//! Unit polygons placed in a chart: a shape rotated, scaled and moved to each placement.

use crate::param::Chart;
use crate::shape::PolygonWithHoles;
use crate::texture::Placed;
use glam::DVec2;

/// One unit in the chart.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// Its centre in UV.
    pub center: DVec2,
    /// Degrees counter-clockwise from +u.
    pub angle: f64,
    /// Its scale.
    pub scale: f64,
}

/// The polygons of every placement, `unit` = placement index; on a periodic chart, a unit
/// whose box crosses the seam also gets copies shifted by ± the period.
pub fn placed(placements: &[Placement], shape: &[PolygonWithHoles], chart: &Chart) -> Vec<Placed> {
    let mut out = Vec::new();
    let (lo, hi) = chart_bounds(chart);
    for (i, p) in placements.iter().enumerate() {
        let rot = DVec2::from_angle(p.angle.to_radians());
        let map = |q: &DVec2| p.center + rot.rotate(*q * p.scale);
        for poly in shape {
            let base = Placed {
                unit: i as u32,
                outer: poly.outer.iter().map(map).collect(),
                holes: poly
                    .holes
                    .iter()
                    .map(|h| h.iter().map(map).collect())
                    .collect(),
            };
            if let Some(t) = chart.period {
                for k in [-1.0, 1.0] {
                    let shifted = shift(&base, t * k);
                    if overlaps(&shifted, lo, hi) {
                        out.push(shifted);
                    }
                }
            }
            out.push(base);
        }
    }
    out
}

fn shift(p: &Placed, d: DVec2) -> Placed {
    Placed {
        unit: p.unit,
        outer: p.outer.iter().map(|q| *q + d).collect(),
        holes: p
            .holes
            .iter()
            .map(|h| h.iter().map(|q| *q + d).collect())
            .collect(),
    }
}

fn overlaps(p: &Placed, lo: DVec2, hi: DVec2) -> bool {
    let (a, b) = p
        .outer
        .iter()
        .fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(a, b), q| {
            (a.min(*q), b.max(*q))
        });
    a.x <= hi.x && b.x >= lo.x && a.y <= hi.y && b.y >= lo.y
}

/// The box of the chart's UV triangles.
pub fn chart_bounds(chart: &Chart) -> (DVec2, DVec2) {
    chart
        .corner_uv
        .iter()
        .flatten()
        .fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(a, b), q| {
            (a.min(*q), b.max(*q))
        })
}
