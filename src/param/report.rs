//! The chart in mesh terms, and how far it is from an isometry.
//!
//! Definitions, over the faces that are not slivers:
//!
//! - **area error** of a face: `|ln(uv area / 3D area)|` (0 for a perfect chart; 0.01 is a 1%
//!   area change). A folded face has no logarithm and is counted in `flipped_faces` instead.
//! - **angle error** of a corner: `|uv angle − 3D angle|`, in degrees.
//! - **scale**: `sqrt(Σ uv area / Σ 3D area)`, UV units per mesh unit (≈ 1 for ARAP).
//!
//! A periodic chart is turned so that its period runs along +u.
//!
//! Statistics are the median, the 95th percentile (nearest rank) and the maximum.

use super::arap::{Faces, Outcome, corner_uv};
use super::cut::{InitPlan, Plan};
use super::region::Region;
use super::{Chart, StopReason, TopologyKind};
use crate::mesh::Mesh;
use glam::DVec2;
use serde::Serialize;

/// The median, 95th percentile and maximum of a sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct AngleStats {
    /// The median.
    pub median: f64,
    /// The 95th percentile (nearest rank).
    pub p95: f64,
    /// The largest value.
    pub max: f64,
}

impl AngleStats {
    /// The statistics of `values` (all zero when empty).
    pub fn of(mut values: Vec<f64>) -> AngleStats {
        if values.is_empty() {
            return AngleStats::default();
        }
        values.sort_by(f64::total_cmp);
        let rank =
            |q: f64| values[((q * values.len() as f64).ceil() as usize).clamp(1, values.len()) - 1];
        AngleStats {
            median: rank(0.5),
            p95: rank(0.95),
            max: values[values.len() - 1],
        }
    }
}

/// How good a chart is; see the [module documentation](self) for the definitions.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DistortionReport {
    /// The region's topology before cutting.
    pub topology: TopologyKind,
    /// `|ln(uv area / 3D area)|` per face.
    pub area_error: AngleStats,
    /// `|uv angle − 3D angle|` per corner, in degrees.
    pub angle_error_degrees: AngleStats,
    /// UV units per mesh unit.
    pub scale: f64,
    /// ARAP iterations run.
    pub iterations: usize,
    /// Why ARAP stopped.
    pub stop: StopReason,
    /// The ARAP energy of the initial map, per unit area.
    pub initial_energy: f64,
    /// The ARAP energy of the chart, per unit area (Σ area · ‖J − R‖² / Σ area).
    pub energy: f64,
    /// The relative residual of the last global solve, recomputed term by term.
    pub solver_residual: f64,
    /// The translation period of a seamless annulus.
    pub period: Option<[f64; 2]>,
    /// Its length.
    pub period_length: Option<f64>,
    /// For an annulus, half the difference of its loops' total geodesic curvature (radians):
    /// 0 for a cylinder, the sector angle for a developable cone frustum.
    pub taper: Option<f64>,
    /// For a tapered annulus, charted with an ordinary seam, the rotation (degrees) that maps
    /// the near side of the seam onto the far side, fitted by least squares.
    pub seam_rotation_degrees: Option<f64>,
    /// Cone points cut to the border.
    pub cones_cut: usize,
    /// Edges cut open (cone cuts, region cuts and the seam).
    pub cut_edges: usize,
    /// Sliver faces skipped in the energy and these statistics.
    pub slivers: usize,
    /// Faces whose UV area is not positive.
    pub flipped_faces: usize,
    /// Whether the last ARAP iterate folded and an earlier, fold-free one was kept.
    pub fell_back: bool,
    /// Seconds to build and factor the ARAP matrix.
    pub factor_seconds: f64,
    /// Seconds per ARAP iteration.
    pub iteration_seconds: f64,
}

fn angles(p: [DVec2; 3]) -> [f64; 3] {
    std::array::from_fn(|k| {
        let (a, b) = (p[(k + 1) % 3] - p[k], p[(k + 2) % 3] - p[k]);
        a.perp_dot(b).abs().atan2(a.dot(b))
    })
}

/// Builds the chart from ARAP's outcome.
pub fn assemble(mesh: &Mesh, region: &Region, plan: &Plan, outcome: Outcome) -> Chart {
    let layout = &plan.layout;
    let faces = Faces::new(region);
    let outcome = period_along_u(outcome);
    let period = outcome.period.unwrap_or(DVec2::ZERO);
    let mut corners: Vec<[DVec2; 3]> = (0..region.faces.len())
        .map(|f| corner_uv(layout, &outcome.uv, period, f))
        .collect();
    let origin = corners
        .iter()
        .flatten()
        .fold(DVec2::splat(f64::INFINITY), |a, &b| a.min(b));
    corners.iter_mut().flatten().for_each(|p| *p -= origin);

    let mut vertex_uv = vec![DVec2::NAN; mesh.positions.len()];
    for (u, &v) in layout.unknown_vertex.iter().enumerate().rev() {
        vertex_uv[region.vertices[v as usize] as usize] = outcome.uv[u] - origin;
    }

    let Errors {
        area_error,
        angle_error,
        uv_area,
        xyz_area,
    } = Errors::of(&corners, &faces);

    let seam_rotation_degrees = match &plan.init {
        InitPlan::Annulus {
            split_from: Some(from),
            ..
        } => seam_rotation(&outcome.uv, from),
        _ => None,
    };
    let per_area = |e: f64| if xyz_area > 0.0 { e / xyz_area } else { e };
    let report = DistortionReport {
        topology: region.kind,
        area_error: AngleStats::of(area_error),
        angle_error_degrees: AngleStats::of(angle_error),
        scale: if xyz_area > 0.0 {
            (uv_area.max(0.0) / xyz_area).sqrt()
        } else {
            0.0
        },
        iterations: outcome.iterations,
        stop: outcome.stop,
        initial_energy: per_area(outcome.initial_energy),
        energy: per_area(outcome.energy),
        solver_residual: outcome.residual,
        period: outcome.period.map(|p| p.to_array()),
        period_length: outcome.period.map(|p| p.length()),
        taper: plan.taper,
        seam_rotation_degrees,
        cones_cut: plan.cones.len(),
        cut_edges: plan.cut_edges.len(),
        slivers: faces.sliver.iter().filter(|&&s| s).count(),
        flipped_faces: outcome.flipped,
        fell_back: outcome.fell_back,
        factor_seconds: outcome.factor_seconds,
        iteration_seconds: outcome.iteration_seconds,
    };
    let cut_edges = mesh_edges(region, &plan.cut_edges);
    let seam_edges = if outcome.period.is_some() {
        mesh_edges(region, &plan.seam_edges)
    } else {
        Vec::new()
    };
    Chart {
        faces: region.faces.clone(),
        corner_uv: corners,
        vertex_uv,
        period: outcome.period,
        cut_edges,
        seam_edges,
        report,
    }
}

/// A periodic chart turned so that its period runs along +u (ARAP leaves the rotation free).
fn period_along_u(mut outcome: Outcome) -> Outcome {
    if let Some(t) = outcome.period.filter(|t| t.length() > 0.0) {
        let d = t.normalize();
        let turn = |p: DVec2| DVec2::new(d.x * p.x + d.y * p.y, d.x * p.y - d.y * p.x);
        outcome.uv.iter_mut().for_each(|p| *p = turn(*p));
        outcome.period = Some(turn(t));
    }
    outcome
}

/// Local edges as mesh vertex pairs, the smaller first.
fn mesh_edges(region: &Region, edges: &[u32]) -> Vec<[u32; 2]> {
    edges
        .iter()
        .map(|&e| {
            let [a, b] = region
                .adjacency
                .edge(e)
                .map(|v| region.vertices[v as usize]);
            [a.min(b), a.max(b)]
        })
        .collect()
}

/// The chart's per-face errors and total areas, over the faces that are not slivers.
struct Errors {
    /// Per face of positive UV area, `|ln(UV area / area)|`.
    area_error: Vec<f64>,
    /// Per corner, the angle's change in degrees.
    angle_error: Vec<f64>,
    uv_area: f64,
    xyz_area: f64,
}

impl Errors {
    fn of(corners: &[[DVec2; 3]], faces: &Faces) -> Errors {
        let (mut area_error, mut angle_error) = (Vec::new(), Vec::new());
        let (mut uv_area, mut xyz_area) = (0.0, 0.0);
        for (f, q) in corners.iter().enumerate() {
            if faces.sliver[f] {
                continue;
            }
            let a = 0.5 * (q[1] - q[0]).perp_dot(q[2] - q[0]);
            uv_area += a;
            xyz_area += faces.area[f];
            if a > 0.0 {
                area_error.push((a / faces.area[f]).ln().abs());
            }
            let (s, t) = (angles(*q), angles(faces.x[f]));
            for k in 0..3 {
                angle_error.push((s[k] - t[k]).abs().to_degrees());
            }
        }
        Errors {
            area_error,
            angle_error,
            uv_area,
            xyz_area,
        }
    }
}

/// The least-squares rotation angle (degrees) taking the near copies of the seam's vertices to
/// their far copies, about their centroids.
fn seam_rotation(uv: &[DVec2], from: &[(u32, u8)]) -> Option<f64> {
    let bases = from.iter().map(|&(b, _)| b as usize + 1).max()?;
    let mut near = vec![None; bases];
    let mut far = vec![None; bases];
    for (u, &(b, sheet)) in from.iter().enumerate() {
        let slot = if sheet == 0 { &mut near } else { &mut far };
        slot[b as usize] = Some(uv[u]);
    }
    let pairs: Vec<(DVec2, DVec2)> = near
        .iter()
        .zip(&far)
        .filter_map(|(a, b)| Some(((*a)?, (*b)?)))
        .collect();
    if pairs.len() < 2 {
        return None;
    }
    let n = pairs.len() as f64;
    let (ca, cb) = pairs
        .iter()
        .fold((DVec2::ZERO, DVec2::ZERO), |(x, y), (a, b)| {
            (x + *a / n, y + *b / n)
        });
    let (mut s, mut c) = (0.0, 0.0);
    for (a, b) in &pairs {
        let (p, q) = (*a - ca, *b - cb);
        s += p.perp_dot(q);
        c += p.dot(q);
    }
    Some(s.atan2(c).to_degrees())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_use_the_nearest_rank() {
        let s = AngleStats::of((1..=100).map(f64::from).collect());
        assert_eq!((s.median, s.p95, s.max), (50.0, 95.0, 100.0));
        assert_eq!(AngleStats::of(Vec::new()), AngleStats::default());
        assert_eq!(AngleStats::of(vec![3.0]).p95, 3.0);
    }

    #[test]
    fn a_report_serializes_with_its_topology_and_period() {
        let mesh = crate::mesh::primitives::cylinder(5.0, 10.0, 32, 4);
        let side: Vec<u32> = (0..mesh.triangles.len() as u32)
            .filter(|&f| mesh.face_cross(f as usize).normalize().z.abs() < 1e-9)
            .collect();
        let chart =
            super::super::chart(&mesh, &side, &super::super::ChartOptions::DEFAULT).expect("chart");
        let json = serde_json::to_value(&chart.report).expect("json");
        assert_eq!(json["topology"], "annulus");
        assert!(
            json["period_length"]
                .as_f64()
                .is_some_and(|t| t > 31.0 && t < 31.5)
        );
        assert!(json["angle_error_degrees"]["max"].is_number());
    }
}
