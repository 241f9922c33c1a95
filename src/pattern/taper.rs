//! Rings on a tapered annulus: a cone's side unrolled to a sector.
//!
//! A tapered annulus is charted with an ordinary cut ([`crate::param`]): the two sides of the
//! cut are related by a rotation by the sector angle θ about the sector's apex `O`. The apex
//! is fitted from the cut's vertices: each has two UV copies `p`, `q`, and `O` lies on the
//! perpendicular bisector of `pq` where the chord subtends θ; of the two such points, the one
//! that agrees with the other vertices' is kept, and the candidates are averaged.
//!
//! In polar coordinates `(ρ, φ)` about `O`, a pattern whose first step runs more around than
//! across becomes rings. Ring 0 passes through the first unit at radius ρ₀ and holds
//! `n₀ = round(ρ₀·θ / |a|)` units at the angular step θ/n₀ (the spacing snapped so that a whole
//! number fits around, and reported); a grid adds ring `j` at `ρ₀ + j·(ρ₂ − ρ₀)` with its own
//! whole count `nⱼ = round(ρⱼ·θ / s)` at the same arc spacing `s = ρ₀·θ / n₀`, its phase moving
//! by `φ₂ − φ₀` per ring. Every unit turns with its ring: its rotation is the first unit's
//! plus the angle it is turned by about `O`.
//!
//! The chart's two sides of the cut match only up to the fit, so a unit is never imprinted
//! across the cut: with `edge: whole` a unit that crosses it does not fit (the cut is part of
//! the domain's border) and is dropped; the ring has a gap there, reported.

use super::generator::{Context, Generation};
use super::lattice::{Candidate, Snap, Spec, progression};
use crate::mesh::Mesh;
use crate::param::Chart;
use glam::DVec2;
use rustc_hash::FxHashMap;
use std::f64::consts::TAU;

/// The sector a tapered chart unrolls to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sector {
    /// Its apex in UV.
    pub apex: DVec2,
    /// Its angle θ, radians (> 0).
    pub angle: f64,
}

/// The sector of a tapered chart (one whose report gives a seam rotation), or `None`.
pub fn sector(mesh: &Mesh, chart: &Chart) -> Option<Sector> {
    let theta = chart.report.seam_rotation_degrees?.to_radians().abs();
    if chart.period.is_some() || !(theta > 1e-6 && theta < TAU) {
        return None;
    }
    let mut copies: FxHashMap<u32, Vec<DVec2>> = FxHashMap::default();
    let on_cut: rustc_hash::FxHashSet<u32> = chart.cut_edges.iter().flatten().copied().collect();
    for (&f, q) in chart.faces.iter().zip(&chart.corner_uv) {
        for (k, &v) in mesh.triangles.get(f as usize)?.iter().enumerate() {
            if on_cut.contains(&v) {
                let list = copies.entry(v).or_default();
                if list
                    .iter()
                    .all(|p| p.distance(q[k]) > 1e-9 * (1.0 + p.length()))
                {
                    list.push(q[k]);
                }
            }
        }
    }
    // The two apex candidates of every vertex with two copies.
    let mut keys: Vec<u32> = copies.keys().copied().collect();
    keys.sort_unstable();
    let candidates: Vec<[DVec2; 2]> = keys
        .iter()
        .filter_map(|v| {
            let c = &copies[v];
            (c.len() == 2).then(|| {
                let (p, q) = (c[0], c[1]);
                let (mid, half) = ((p + q) / 2.0, (q - p) / 2.0);
                let h = half.length() / (theta / 2.0).tan();
                let n = half.perp().normalize_or_zero();
                [mid + h * n, mid - h * n]
            })
        })
        .collect();
    let first = candidates.first()?;
    let score = |o: DVec2| -> f64 {
        candidates
            .iter()
            .map(|c| c[0].distance(o).min(c[1].distance(o)))
            .sum()
    };
    let o = if score(first[0]) <= score(first[1]) {
        first[0]
    } else {
        first[1]
    };
    let sum = candidates.iter().fold(DVec2::ZERO, |s, c| {
        s + if c[0].distance(o) <= c[1].distance(o) {
            c[0]
        } else {
            c[1]
        }
    });
    Some(Sector {
        apex: sum / candidates.len() as f64,
        angle: theta,
    })
}

/// The domain's extent about the apex `o`: its radii (grown by `margin`), and the least angle
/// from the first unit's (`phi_first`), wrapped to a half turn either way.
fn extent(o: DVec2, phi_first: f64, uv: &[[DVec2; 3]], margin: f64) -> ((f64, f64), f64) {
    let wrap = |x: f64| x - TAU * (x / TAU).round();
    let (mut radial, mut from) = ((f64::INFINITY, f64::NEG_INFINITY), f64::INFINITY);
    for p in uv.iter().flatten() {
        let d = *p - o;
        radial = (radial.0.min(d.length()), radial.1.max(d.length()));
        from = from.min(wrap(d.y.atan2(d.x) - phi_first));
    }
    ((radial.0 - margin, radial.1 + margin), from)
}

/// Rings about the apex, from the first unit at `spec.origin`.
pub struct Rings {
    /// Units in ring 0.
    pub around: i64,
    /// The snapped first step (the chord from the first unit to the next in ring 0).
    pub step: DVec2,
    /// Per ring: its radius about the apex and its whole count.
    pub rings: Vec<super::Ring>,
    /// The units.
    pub candidates: Vec<Candidate>,
}

/// The rings of `spec` over the chart's UV triangles `uv`, footprints of radius up to
/// `margin`; `None` when the first step runs more across than around (or the first unit
/// sits on the apex). See the [module documentation](self).
pub fn rings(sector: &Sector, spec: &Spec, uv: &[[DVec2; 3]], margin: f64) -> Option<Rings> {
    let (origin, a, b) = (spec.origin, spec.a, spec.b);
    let (rotation, scale, count) = (spec.rotation, spec.scale, spec.count);
    let o = sector.apex;
    let rho0 = origin.distance(o);
    if rho0 <= 0.0 {
        return None;
    }
    let er = (origin - o) / rho0;
    let (radial, from) = extent(o, er.y.atan2(er.x), uv, margin);
    let wrap = |x: f64| x - TAU * (x / TAU).round();
    let et = er.perp();
    if a.dot(et).abs() < a.dot(er).abs() {
        return None;
    }
    let sign = a.dot(et).signum();
    let n0 = ((rho0 * sector.angle / a.length()).round() as i64).max(1);
    let arc = rho0 * sector.angle / n0 as f64;
    let phi0 = er.y.atan2(er.x);
    let (drho, dphi) = match b {
        Some(b) => {
            let c2 = origin + b;
            let d = c2 - o;
            let mut dphi = d.y.atan2(d.x) - phi0;
            dphi = wrap(dphi);
            (d.length() - rho0, dphi)
        }
        None => (0.0, 0.0),
    };
    let (mut j0, mut j1) = (0i64, 0i64);
    if b.is_some() && drho != 0.0 {
        let (x, y) = ((radial.0 - rho0) / drho, (radial.1 - rho0) / drho);
        (j0, j1) = (x.min(y).floor() as i64, x.max(y).ceil() as i64);
    }
    if let Some(m) = count[1] {
        (j0, j1) = (j0.max(0), j1.min(m as i64 - 1));
    }
    let axis = a.y.atan2(a.x).to_degrees();
    let mut out = Vec::new();
    let mut rings = Vec::new();
    for j in j0..=j1 {
        let rho = rho0 + j as f64 * drho;
        if rho <= 0.0 || rho < radial.0 || rho > radial.1 {
            continue;
        }
        let n = ((rho * sector.angle / arc).round() as i64).max(1);
        let last = count[0].map_or(n - 1, |c| (c as i64 - 1).min(n - 1));
        rings.push(super::Ring {
            radius: rho,
            around: n,
        });
        for i in 0..=last {
            let mut turn = j as f64 * dphi + sign * i as f64 * sector.angle / n as f64;
            // Into the sector: past the cut, a unit continues on the other side of it.
            turn -= sector.angle * ((turn - from) / sector.angle).floor();
            let centre = o + rho * DVec2::from_angle(phi0 + turn);
            let (fi, fj) = (i as f64, j as f64);
            out.push(Candidate {
                centre,
                rotation: axis
                    + turn.to_degrees()
                    + rotation[0]
                    + fi * rotation[1]
                    + fj * rotation[2],
                scale: scale[0] * scale[1].powf(fi) * scale[2].powf(fj),
                index: [i, j],
            });
        }
    }
    let step = o + rho0 * DVec2::from_angle(phi0 + sign * sector.angle / n0 as f64) - origin;
    Some(Rings {
        around: n0,
        step,
        rings,
        candidates: out,
    })
}

/// `line` or `grid` on a tapered annulus: `spec`'s rings about the sector's apex, with their
/// part of the report (the snap of the first step, the rings, the apex); `None` when the
/// region is not a tapered annulus or the first step runs more across than around.
pub(super) fn ring_pattern(cx: &Context, spec: &Spec) -> Option<Generation> {
    let chart = cx.input.chart;
    let sec = sector(cx.input.mesh, chart)?;
    let r = rings(&sec, spec, &chart.corner_uv, cx.margin)?;
    let a = spec.a;
    let mut report = progression(spec).with_steps(r.step, spec.b);
    report.units_around = Some(r.around);
    report.rings = r.rings;
    report.sector_apex = Some([sec.apex.x, sec.apex.y]);
    report.snap = Some(Snap {
        from: vec![[a.x, a.y]],
        to: vec![[r.step.x, r.step.y]],
        period_in_steps: [r.around, 0],
        relative_change: (r.step - a).length() / a.length(),
    });
    report.notes.push(format!(
        "rings about the sector's apex ({:.3}, {:.3}), sector angle {:.3}°: each ring has its \
         own whole count at the first ring's spacing; units that would cross the cut are dropped",
        sec.apex.x,
        sec.apex.y,
        sec.angle.to_degrees()
    ));
    Some(Generation {
        candidates: r.candidates,
        report,
    })
}
