//! From placements to the polygons the imprint takes.

use super::Layout;
use crate::param::Chart;
use crate::shape::{Placed, PolygonWithHoles};
use glam::DVec2;

/// The placed polygons the imprint takes; see the [pattern module](super): [`outlines`] with
/// their [`seam_copies`].
pub fn placed(layout: &Layout, shape: &[PolygonWithHoles], chart: &Chart) -> Vec<Placed> {
    seam_copies(outlines(layout, shape), chart)
}

/// Every placement's polygons in the chart, as the chart measures them: `shape` turned,
/// scaled and moved to the placement's centre. `outlines(..)[k]` belongs to placement `k`.
pub fn outlines(layout: &Layout, shape: &[PolygonWithHoles]) -> Vec<Vec<PolygonWithHoles>> {
    (layout.placements.iter())
        .map(|p| {
            let r = DVec2::from_angle(p.rotation.to_radians()) * p.scale;
            (shape.iter())
                .map(|s| {
                    let mut s = s.clone();
                    s.map(|q| p.center + r.rotate(q));
                    s
                })
                .collect()
        })
        .collect()
}

/// The polygons of every unit (`units[k]` of unit `k`) as [`Placed`]s; on a periodic chart,
/// copies shifted by whole periods are added wherever a unit's box meets the box of the
/// chart's UV triangles.
pub fn seam_copies(units: Vec<Vec<PolygonWithHoles>>, chart: &Chart) -> Vec<Placed> {
    let (lo, hi) = chart.corner_uv.iter().flatten().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(l, h), p| (l.min(*p), h.max(*p)),
    );
    let period = chart.period.filter(|t| t.length() > 0.0 && t.is_finite());
    let mut out = Vec::new();
    for (unit, polys) in units.into_iter().enumerate() {
        let Some((plo, phi)) = crate::shape::bounds(&polys) else {
            continue;
        };
        let shifts: Vec<DVec2> = match period {
            Some(t) => {
                let d = t.normalize();
                let (len, span) = (t.length(), |a: DVec2, b: DVec2| {
                    let c = [a, b, DVec2::new(a.x, b.y), DVec2::new(b.x, a.y)].map(|q| q.dot(d));
                    c.iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(x, y), &v| {
                            (x.min(v), y.max(v))
                        })
                });
                let ((u0, u1), (c0, c1)) = (span(plo, phi), span(lo, hi));
                let (k0, k1) = (
                    ((c0 - u1) / len).floor() as i64,
                    ((c1 - u0) / len).ceil() as i64,
                );
                (k0..=k1)
                    .map(|k| k as f64 * t)
                    .filter(|s| {
                        let (a, b) = (plo + *s, phi + *s);
                        a.cmple(hi).all() && b.cmpge(lo).all()
                    })
                    .collect()
            }
            None => vec![DVec2::ZERO],
        };
        for s in shifts {
            for poly in &polys {
                out.push(Placed {
                    unit: unit as u32,
                    outer: poly.outer.iter().map(|&q| q + s).collect(),
                    holes: poly
                        .holes
                        .iter()
                        .map(|h| h.iter().map(|&q| q + s).collect())
                        .collect(),
                });
            }
        }
    }
    out
}
