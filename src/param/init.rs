//! The initial map: Tutte's embedding of a disk, or the harmonic map of an annulus.
//!
//! Both minimise `Σ w_ij |z_j − z_i|²` with positive weights: the symmetrised mean-value
//! weights `w_ij = tan(α/2) / |x_i − x_j|` summed over the corners `α` at either end of the
//! edge (Floater 2003). Positive weights make a disk with a convex boundary embed without
//! folds (Tutte, Floater), which cotangent weights do not promise.
//!
//! - **Disk**: the boundary loop goes on a circle, spaced by 3D arc length and traversed
//!   counter-clockwise; the interior is the weighted average of its neighbours. The map is
//!   then scaled so that its area is the region's.
//! - **Annulus**: `h` is 0 on the first loop and 1 on the second, harmonic inside; `θ` is
//!   harmonic with a jump of exactly 1 across the seam (the sheet offsets) and free
//!   boundaries. The map is `(L θ, H h)`, with `L` the mean loop length and `H` the area over
//!   `L`, and period `(L, 0)`; it is mirrored if its signed area comes out negative.

use super::ChartError;
use super::cut::{InitPlan, Layout, Plan};
use super::linear::{System, Term};
use super::region::Region;
use glam::DVec2;

/// An initial map: a UV per unknown of the plan's layout, and the period if it has one.
#[derive(Clone, Debug, PartialEq)]
pub struct InitialMap {
    /// One UV per unknown.
    pub uv: Vec<DVec2>,
    /// The period, for a periodic layout.
    pub period: Option<DVec2>,
}

/// The mean-value weight terms of a layout: two per corner.
fn mean_value_terms(region: &Region, layout: &Layout, period: u32, sheets: bool) -> Vec<Term> {
    let mut terms = Vec::with_capacity(6 * region.mesh.triangles.len());
    for f in 0..region.mesh.triangles.len() {
        let p = region.mesh.corners(f);
        for k in 0..3 {
            let c = 3 * f + k;
            let i = layout.corner_unknown[c];
            for other in [(k + 1) % 3, (k + 2) % 3] {
                let third = 3 - k - other;
                let (a, b) = (p[other] - p[k], p[third] - p[k]);
                let angle = a
                    .cross(b)
                    .length()
                    .atan2(a.dot(b))
                    .clamp(1e-6, std::f64::consts::PI - 1e-6);
                let len = a.length();
                let mut w = (0.5 * angle).tan() / len;
                if !w.is_finite() || w <= 0.0 {
                    w = 1.0;
                }
                let j = layout.corner_unknown[3 * f + other];
                let ds = if sheets {
                    layout.corner_sheet[3 * f + other] as i8 - layout.corner_sheet[c] as i8
                } else {
                    0
                };
                terms.push(Term::edge(i, j, ds, period, w));
            }
        }
    }
    terms
}

/// The signed area of the layout's faces under `uv` (with the period added on sheet 1).
pub fn signed_area(region: &Region, layout: &Layout, uv: &[DVec2], period: DVec2) -> f64 {
    (0..region.mesh.triangles.len())
        .map(|f| {
            let q: [DVec2; 3] = std::array::from_fn(|k| {
                let c = 3 * f + k;
                uv[layout.corner_unknown[c] as usize] + layout.corner_sheet[c] as f64 * period
            });
            0.5 * (q[1] - q[0]).perp_dot(q[2] - q[0])
        })
        .sum()
}

/// Builds the initial map of `plan`.
pub fn initial_map(region: &Region, plan: &Plan) -> Result<InitialMap, ChartError> {
    let area = region.mesh.area();
    match &plan.init {
        InitPlan::Disk { boundary } => disk_map(region, &plan.layout, boundary, area),
        InitPlan::Annulus {
            periodic,
            split_from,
        } => annulus_map(region, periodic, split_from.as_deref(), area),
    }
}

/// A disk: Tutte's embedding with the boundary on a circle by arc length, scaled to `area`.
fn disk_map(
    region: &Region,
    layout: &Layout,
    boundary: &[u32],
    area: f64,
) -> Result<InitialMap, ChartError> {
    let n = layout.unknowns();
    let at = |u: u32| region.mesh.positions[layout.unknown_vertex[u as usize] as usize];
    let lengths: Vec<f64> = (0..boundary.len())
        .map(|i| at(boundary[i]).distance(at(boundary[(i + 1) % boundary.len()])))
        .collect();
    let total: f64 = lengths.iter().sum();
    let radius = total / std::f64::consts::TAU;
    let mut fixed = vec![false; n];
    let mut values = vec![[0.0; 2]; n];
    let mut s = 0.0;
    for (i, &u) in boundary.iter().enumerate() {
        let t = if total > 0.0 {
            s / total
        } else {
            i as f64 / boundary.len() as f64
        };
        let angle = std::f64::consts::TAU * t;
        fixed[u as usize] = true;
        values[u as usize] = [radius * angle.cos(), radius * angle.sin()];
        s += lengths[i];
    }
    let terms = mean_value_terms(region, layout, 0, false);
    let targets = vec![[0.0; 2]; terms.len()];
    let system = System::new(n, &fixed, &terms, "Tutte")?;
    let z = system.solve(&terms, &targets, &values);
    let mut uv: Vec<DVec2> = z.iter().map(|&[x, y]| DVec2::new(x, y)).collect();
    let uv_area = signed_area(region, layout, &uv, DVec2::ZERO);
    if uv_area > 0.0 && area > 0.0 {
        let scale = (area / uv_area).sqrt();
        uv.iter_mut().for_each(|p| *p *= scale);
    }
    Ok(InitialMap { uv, period: None })
}

/// An annulus: the harmonic height between its loops and the harmonic angle with a jump of
/// one turn across the seam; with `split_from`, laid out cut along the seam.
fn annulus_map(
    region: &Region,
    periodic: &Layout,
    split_from: Option<&[(u32, u8)]>,
    area: f64,
) -> Result<InitialMap, ChartError> {
    let m = periodic.unknowns();
    let period_var = m as u32;
    let loop_length = |ring: &[u32]| -> f64 {
        (0..ring.len())
            .map(|i| {
                let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
                region.mesh.positions[a as usize].distance(region.mesh.positions[b as usize])
            })
            .sum()
    };
    let l = 0.5 * (loop_length(&region.loops[0]) + loop_length(&region.loops[1]));
    let h_scale = if l > 0.0 { area / l } else { 1.0 };

    // h: 0 on the first loop, 1 on the second.
    let mut side = vec![None; region.vertex_count()];
    for (s, ring) in region.loops.iter().enumerate() {
        for &v in ring {
            side[v as usize] = Some(s as f64);
        }
    }
    let mut fixed = vec![false; m];
    let mut values = vec![[0.0; 2]; m];
    for u in 0..m {
        if let Some(s) = side[periodic.unknown_vertex[u] as usize] {
            fixed[u] = true;
            values[u] = [s, 0.0];
        }
    }
    let terms = mean_value_terms(region, periodic, period_var, false);
    let targets = vec![[0.0; 2]; terms.len()];
    let h = System::new(m, &fixed, &terms, "annulus height")?.solve(&terms, &targets, &values);

    // θ: a jump of 1 across the seam, one unknown pinned.
    let mut fixed = vec![false; m + 1];
    let mut values = vec![[0.0; 2]; m + 1];
    fixed[0] = true;
    fixed[m] = true;
    values[m] = [1.0, 0.0];
    let terms = mean_value_terms(region, periodic, period_var, true);
    let targets = vec![[0.0; 2]; terms.len()];
    let theta =
        System::new(m + 1, &fixed, &terms, "annulus angle")?.solve(&terms, &targets, &values);

    let mut uv: Vec<DVec2> = (0..m)
        .map(|u| DVec2::new(l * theta[u][0], h_scale * h[u][0]))
        .collect();
    let mut period = DVec2::new(l, 0.0);
    if signed_area(region, periodic, &uv, period) < 0.0 {
        uv.iter_mut().for_each(|p| p.x = -p.x);
        period.x = -period.x;
    }
    match split_from {
        None => Ok(InitialMap {
            uv,
            period: Some(period),
        }),
        Some(from) => Ok(InitialMap {
            uv: from
                .iter()
                .map(|&(u, sheet)| uv[u as usize] + sheet as f64 * period)
                .collect(),
            period: None,
        }),
    }
}
