//! `region: auto`: the surface the user meant, found from the first demonstrated unit.
//!
//! The paper's segmentation, adapted to whole faces:
//!
//! 1. **Features** ([`super::features`]): signed dihedral angles and normal curvatures across
//!    edges, angle deficits at vertices, geodesic distances from the demonstration.
//! 2. **Creases**: an edge is a crease when its dihedral angle is large, or when the surface's
//!    curvature across it leaves the range seen around the demonstration (a fillet beside a
//!    flat back, a rim beside a cylinder wall). This is the extrinsic term: the angle deficit
//!    cannot see a straight fold. Where the surface around the demonstration has near
//!    constant principal curvatures (a designer's plane, cylinder, cone or sphere), an edge is
//!    also a crease where a face's principal curvatures ([`super::curvature`]) leave them:
//!    a fillet bounds a face even where it is tangent to it.
//! 3. **Distortion** (Sheffer & Hart): at vertices sampled within `3R` of the demonstration
//!    (one per cell of `R / 2`),
//!    `D(i) = max over r ≤ R of |Σ K(j) over the disc of radius r| / 2π`, counting only vertices
//!    off the creases. A sample with `D ≥` [`DISTORTION_LIMIT`] at least `R` away from the
//!    demonstration is a cut candidate: a chart that reached past it would stretch.
//! 4. **Terminals**: the face holding the demonstration is fixed at 0; the far face of every
//!    crease (the one farther from the demonstration) and the faces around every distortion
//!    candidate are fixed at 1. They fall into groups (connected pieces, the largest
//!    [`MAX_FIELDS`] − 1 kept apart and the rest merged).
//! 5. **Harmonic fields** (Zheng & Tai 2010): one field per group, each 1 on its group and 0 on
//!    the others and on the demonstration, on the faces' dual graph. An edge's conductance is
//!    the cotangent-like ratio of its length to the distance between its faces' centroids,
//!    divided down where the edge is a crease, and more where it is concave. All fields share
//!    the same fixed set, so one Cholesky factorisation serves them all.
//! 6. **Cuts**: each field is cut along its best isoline: of the levels 0.02…0.98, the one
//!    whose cut edges are most crease-like on average (length-weighted), the highest level
//!    among near ties. A field with no crease-like cut (under 0.5) is cut at 0.5.
//! 7. **Region**: the faces below every field's level, connected to the demonstration, with
//!    pinches filled. [`auto_for`] joins the regions of demonstrated units that lie outside
//!    the first unit's, and every unit's footprint. When no field found a crease, or the region is the whole mesh, it falls
//!    back to a geodesic disc whose radius is where the disc's own distortion reaches the
//!    limit (at least `R`).
//!
//! # References
//! - A. Sheffer, J. C. Hart, "Seamster: inconspicuous low-distortion texture seam layout",
//!   IEEE Visualization 2002.
//! - Y. Zheng, C.-L. Tai, "Mesh decomposition with cross-boundary brushes", Computer Graphics
//!   Forum 29(2), 2010.
//!
//! # Complexity
//!
//! One geodesic distance pass and one sparse factorisation over the faces, a bounded Dijkstra
//! per distortion sample, one back-substitution per two fields.

use super::curvature::face_curvatures;
use super::distortion::{disc_radius, distortion_candidates};
use super::features::{Features, face_distances, vertex_distances};
use super::field::{FieldCut, best_cut, solve_fields};
use super::{RegionError, connected, fill_pinches};
use crate::mesh::adjacency::Adjacency;
use crate::mesh::{Mesh, Vec3};
use crate::vocab::RegionMethod;
use serde::Serialize;

pub use super::distortion::DISTORTION_LIMIT;

/// How crease-like a cut must be (its length-weighted mean crease strength) for the region
/// to be bounded by it rather than fall back to a disc.
pub const SUPPORTED: f64 = 0.75;

/// The most harmonic fields solved.
pub const MAX_FIELDS: usize = 6;

/// A dihedral angle that is a crease on a smooth surface, in radians (15°); on a coarse one
/// the limit is 1.5 times the angle most edges around the demonstration turn by.
const CREASE_ANGLE: f64 = 15.0 * std::f64::consts::PI / 180.0;

/// Edges bent more than this (60°) are left out of the reference around the demonstration.
const REFERENCE_ANGLE: f64 = 60.0 * std::f64::consts::PI / 180.0;

/// The `q`-quantile of `values` (0 when empty); sorts them.
fn percentile(values: &mut [f64], q: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    values[((values.len() - 1) as f64 * q).round() as usize]
}

/// How the automatic region was found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AutoReport {
    /// The segmentation radius used.
    pub radius: f64,
    /// `harmonic field` or `geodesic disc`.
    pub method: &'static str,
    /// The number of crease edges found.
    pub creases: usize,
    /// The number of distortion candidates that became terminals.
    pub distortion_candidates: usize,
    /// The number of harmonic fields solved (one per terminal group).
    pub fields: usize,
    /// The number of terminal faces fixed at 1.
    pub terminals: usize,
    /// The isoline level cut along.
    pub level: f64,
    /// The length-weighted mean crease strength of the cut's edges, 0…1.
    pub crease_support: f64,
    /// For a geodesic disc: its radius along the surface.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub disc_radius: Option<f64>,
    /// The demonstrated units outside the first unit's region whose own regions joined it
    /// ([`auto_for`]).
    #[serde(skip_serializing_if = "is_zero")]
    pub joined_units: usize,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// A demonstrated unit, as [`auto_for`] needs it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DemonstratedUnit {
    /// The face it stands on.
    pub face: u32,
    /// Its point on the surface.
    pub point: Vec3,
    /// How far along the surface its footprint reaches from the point (the half-diagonal of
    /// its box, scaled).
    pub reach: f64,
}

/// A region found by [`auto`].
pub struct AutoRegion {
    /// Sorted face indices.
    pub faces: Vec<u32>,
    /// How.
    pub report: AutoReport,
}

/// The region around `point` on face `seed`, with segmentation radius `radius` (> 0).
///
/// # Errors
/// [`RegionError::Solver`] when the field cannot be factored (a degenerate mesh).
pub fn auto(
    mesh: &Mesh,
    adjacency: &Adjacency,
    seed: u32,
    point: Vec3,
    radius: f64,
) -> Result<AutoRegion, RegionError> {
    let features = Features::new(mesh, adjacency);
    let (face_dist, entry) = face_distances(mesh, adjacency, seed, point, f64::INFINITY, |_| false);
    let vertex_dist = vertex_distances(mesh, &face_dist, &entry);
    let around = Around {
        seed,
        point,
        vertex_dist: &vertex_dist,
        radius,
    };
    let strength = crease_strengths(mesh, adjacency, &features, &around);
    let creases = strength.iter().filter(|&&s| s >= 1.0).count();
    // Which side of a crease is far: the one farther when no crease may be crossed.
    let (blocked_dist, _) = face_distances(mesh, adjacency, seed, point, f64::INFINITY, |e| {
        strength[e as usize] >= 1.0
    });

    let faces = mesh.triangles.len();
    let candidates =
        distortion_candidates(mesh, adjacency, &features, &strength, &vertex_dist, radius);
    let terminal = terminals(adjacency, &strength, &blocked_dist, &candidates, seed);
    let groups = terminal_groups(adjacency, &terminal);
    // The faces the region can reach at all.
    let piece = connected(adjacency, seed, &vec![true; faces]);

    let mut member: Vec<bool> = vec![true; faces];
    let mut cut = FieldCut {
        level: 1.0,
        crease_support: 0.0,
    };
    if !groups.is_empty() {
        let fields = solve_fields(mesh, adjacency, &features, &strength, seed, &piece, &groups)?;
        cut = cut_fields(adjacency, &features, &strength, &fields, &mut member);
    }
    for (f, m) in member.iter_mut().enumerate() {
        *m &= !terminal[f];
    }
    let region = connected(adjacency, seed, &member);
    // The report: by the harmonic field, or by a geodesic disc of radius `disc_radius`.
    let report = |disc_radius: Option<f64>| AutoReport {
        radius,
        method: if disc_radius.is_some() {
            "geodesic disc"
        } else {
            "harmonic field"
        },
        creases,
        distortion_candidates: candidates.len(),
        fields: groups.len(),
        terminals: groups.iter().map(Vec::len).sum(),
        level: cut.level,
        crease_support: cut.crease_support,
        disc_radius,
        joined_units: 0,
    };
    let supported = cut.crease_support >= SUPPORTED;
    let sliver = is_a_sliver(mesh, &region, radius) && region.len() < piece.len();
    if supported && !sliver && region.len() < faces {
        let region = fill_pinches(mesh, adjacency, &region);
        return Ok(AutoRegion {
            faces: region,
            report: report(None),
        });
    }

    // No crease bounds the demonstration: a geodesic disc, as large as its distortion allows.
    let r = disc_radius(mesh, &features, &vertex_dist, radius);
    let within: Vec<bool> = face_dist.iter().map(|&d| d <= r).collect();
    let disc = connected(adjacency, seed, &within);
    Ok(AutoRegion {
        faces: fill_pinches(mesh, adjacency, &disc),
        report: report(Some(r)),
    })
}

/// Whether `region` is too small to be one: a region holds at least the area of a disc of
/// half the segmentation `radius`.
fn is_a_sliver(mesh: &Mesh, region: &[u32], radius: f64) -> bool {
    let area: f64 = region
        .iter()
        .map(|&f| mesh.face_cross(f as usize).length() / 2.0)
        .sum();
    area < std::f64::consts::PI * (radius / 2.0).powi(2)
}

/// Terminals: the far face of every crease (the one farther from `seed` when no crease may be
/// crossed, by `blocked_dist`), and the faces around distortion candidates; never the seed.
fn terminals(
    adjacency: &Adjacency,
    strength: &[f64],
    blocked_dist: &[f64],
    candidates: &[u32],
    seed: u32,
) -> Vec<bool> {
    let mut terminal = vec![false; blocked_dist.len()];
    for (e, &s) in strength.iter().enumerate() {
        if s < 1.0 {
            continue;
        }
        if let [s, t] = adjacency.edge_sides(e as u32) {
            let (f, g) = (s.face() as usize, t.face() as usize);
            let far = if blocked_dist[f] >= blocked_dist[g] {
                f
            } else {
                g
            };
            terminal[far] = true;
        }
    }
    for &v in candidates {
        for &f in adjacency.vertex_faces(v) {
            terminal[f as usize] = true;
        }
    }
    terminal[seed as usize] = false;
    terminal
}

/// Removes from `member` the faces beyond the fields' cuts, and returns the cut of their sum.
fn cut_fields(
    adjacency: &Adjacency,
    features: &Features,
    strength: &[f64],
    fields: &[Vec<f64>],
    member: &mut [bool],
) -> FieldCut {
    let faces = member.len();
    // The chance of reaching some terminal before the demonstration, cut along its best
    // isoline.
    let total: Vec<f64> = (0..faces)
        .map(|f| fields.iter().map(|field| field[f]).sum())
        .collect();
    let cut = best_cut(adjacency, features, strength, &total);
    for f in 0..faces {
        if total[f] >= cut.level {
            member[f] = false;
        }
    }
    // Each field cut along its own best isoline too, where that isoline follows creases.
    for field in fields {
        let own = best_cut(adjacency, features, strength, field);
        if own.crease_support >= 0.5 {
            for f in 0..faces {
                if field[f] >= own.level {
                    member[f] = false;
                }
            }
        }
    }
    cut
}

/// The region of a whole demonstration: [`auto`] from the first unit, joined by the region
/// of every unit that lies outside it (a user who demonstrates across a crease means both
/// sides), the footprint disc of every unit (its faces within its reach), and, when the
/// pieces are still apart, the faces on the way between them (within twice the farthest reach
/// of the shortest way from the first unit). `units` is not empty.
///
/// # Errors
/// As [`auto`].
pub fn auto_for(
    mesh: &Mesh,
    adjacency: &Adjacency,
    units: &[DemonstratedUnit],
    radius: f64,
) -> Result<AutoRegion, RegionError> {
    let Some(first) = units.first() else {
        return Ok(AutoRegion {
            faces: Vec::new(),
            report: AutoReport::empty(radius),
        });
    };
    let mut found = auto(mesh, adjacency, first.face, first.point, radius)?;
    let faces = mesh.triangles.len();
    let mut member = vec![false; faces];
    let add = |member: &mut [bool], list: &[u32]| {
        for &f in list {
            member[f as usize] = true;
        }
    };
    add(&mut member, &found.faces);
    for unit in &units[1..] {
        if !member[unit.face as usize] {
            let other = auto(mesh, adjacency, unit.face, unit.point, radius)?;
            add(&mut member, &other.faces);
            found.report.joined_units += 1;
        }
    }
    for unit in units {
        add(
            &mut member,
            &super::within(mesh, adjacency, unit.face, unit.point, unit.reach),
        );
    }
    let reached = |member: &[bool]| {
        let piece = connected(adjacency, first.face, member);
        units.iter().all(|u| piece.binary_search(&u.face).is_ok())
    };
    if !reached(&member) {
        let slack = 2.0 * units.iter().map(|u| u.reach).fold(0.0, f64::max);
        let (from_first, _) = face_distances(
            mesh,
            adjacency,
            first.face,
            first.point,
            f64::INFINITY,
            |_| false,
        );
        for unit in &units[1..] {
            let way = from_first[unit.face as usize];
            let (from_unit, _) =
                face_distances(mesh, adjacency, unit.face, unit.point, way + slack, |_| {
                    false
                });
            for f in 0..faces {
                if from_first[f] + from_unit[f] <= way + slack {
                    member[f] = true;
                }
            }
        }
    }
    let region = connected(adjacency, first.face, &member);
    found.faces = fill_pinches(mesh, adjacency, &region);
    Ok(found)
}

impl AutoReport {
    /// The report of a region with no demonstration.
    fn empty(radius: f64) -> AutoReport {
        AutoReport {
            radius,
            method: "geodesic disc",
            creases: 0,
            distortion_candidates: 0,
            fields: 0,
            terminals: 0,
            level: 1.0,
            crease_support: 0.0,
            disc_radius: Some(0.0),
            joined_units: 0,
        }
    }
}

/// Where the demonstration is: its face and point, the vertices' distances from it, and the
/// segmentation radius.
struct Around<'a> {
    seed: u32,
    point: Vec3,
    vertex_dist: &'a [f64],
    radius: f64,
}

/// Per edge, how much of a crease it is: 1 or more is a crease.
///
/// The reference is the surface around the demonstration: the edges of the faces within
/// `radius / 6` of it (at least the seed face's), leaving out those over the crease angle.
/// An edge is measured against the largest dihedral angle and the range of curvatures seen
/// there, so a coarse cylinder's facets are not creases on a cylinder, but a fillet's are on
/// a flat face.
fn crease_strengths(
    mesh: &Mesh,
    adjacency: &Adjacency,
    features: &Features,
    around: &Around,
) -> Vec<f64> {
    let (vertex_dist, radius) = (around.vertex_dist, around.radius);
    // Curvature across an edge, over a width of at least a tenth of the radius: a sliver's
    // tiny width would turn a small angle into a sharp bend.
    let curvature = |e: usize| features.dihedral[e] / features.width[e].max(radius / 10.0);
    let near: Vec<u32> = (0..adjacency.edge_count() as u32)
        .filter(|&e| {
            let [a, b] = adjacency.edge(e);
            vertex_dist[a as usize] + vertex_dist[b as usize] <= radius
                && features.dihedral[e as usize].abs() < REFERENCE_ANGLE
        })
        .collect();
    let mut angles: Vec<f64> = near
        .iter()
        .map(|&e| features.dihedral[e as usize].abs())
        .collect();
    let mut bends: Vec<f64> = near.iter().map(|&e| curvature(e as usize)).collect();
    let theta_max = percentile(&mut angles, 0.85);
    let (lo, hi) = (percentile(&mut bends, 0.05), percentile(&mut bends, 0.95));
    let angle_limit = CREASE_ANGLE.max(1.5 * theta_max);
    let margin = ((hi - lo) / 2.0).max(1.0 / radius);
    let steps = curvature_steps(mesh, adjacency, features, around, angle_limit);
    (0..adjacency.edge_count())
        .map(|e| {
            let d = features.dihedral[e];
            if d == 0.0 {
                return 0.0;
            }
            let k = curvature(e);
            let excess = (k - hi).max(lo - k).max(0.0);
            // Below two degrees the curvature estimate is noise.
            let bend = if d.abs() >= 2f64.to_radians() {
                excess / margin
            } else {
                0.0
            };
            let step = steps.as_ref().map_or(0.0, |s| s[e]);
            (d.abs() / angle_limit).max(bend).max(step)
        })
        .collect()
}

/// The part of a face's principal curvatures that the surface around the demonstration may
/// vary by, over the segmentation radius: on a cylinder of radius 10 with `R = 9`, a fillet
/// of radius 2 leaves it by 7 times this.
const CURVATURE_MARGIN: f64 = 0.5;

/// Per edge, the curvature term of its crease strength, when the surface around the
/// demonstration is a designer's face: principal curvatures that vary there by less than
/// [`CURVATURE_MARGIN`] / `radius` (a plane, a cylinder, a cone, a sphere; not a scan, whose
/// curvatures are noise at the scale of its edges, where the term is `None`). A face
/// *deviates* by how far its principal curvatures ([`face_curvatures`]) leave the median
/// around the demonstration, in units of that margin; an edge between a face that keeps to
/// the surface (under half a margin) and one that leaves it is a crease as strong as the
/// deviation. So a cylinder's side ends where its fillet's curvature starts, even where the
/// fillet is tangent to it.
fn curvature_steps(
    mesh: &Mesh,
    adjacency: &Adjacency,
    features: &Features,
    around: &Around,
    angle_limit: f64,
) -> Option<Vec<f64>> {
    let radius = around.radius;
    let sharp = |e: u32| features.dihedral[e as usize].abs() >= angle_limit;
    let curvatures = face_curvatures(mesh, adjacency, features, radius / 20.0, sharp);
    // The reference: the faces within a quarter of the radius, reached without crossing a
    // sharp edge (a long sliver counts from where it is entered).
    let (dist, _) = face_distances(
        mesh,
        adjacency,
        around.seed,
        around.point,
        radius / 4.0,
        sharp,
    );
    let near: Vec<usize> = (0..mesh.triangles.len())
        .filter(|&f| dist[f].is_finite())
        .collect();
    if near.is_empty() {
        return None;
    }
    let margin = CURVATURE_MARGIN / radius;
    let mut reference = [0.0; 2];
    for (k, r) in reference.iter_mut().enumerate() {
        let mut values: Vec<f64> = near.iter().map(|&f| curvatures[f][k]).collect();
        if percentile(&mut values, 0.95) - percentile(&mut values, 0.05) > margin {
            return None;
        }
        *r = percentile(&mut values, 0.5);
    }
    let deviation: Vec<f64> = curvatures
        .iter()
        .map(|&[hi, lo]| (hi - reference[0]).abs().max((lo - reference[1]).abs()) / margin)
        .collect();
    let steps = (0..adjacency.edge_count() as u32)
        .map(|e| match adjacency.edge_sides(e) {
            [s, t] => {
                let (a, b) = (deviation[s.face() as usize], deviation[t.face() as usize]);
                if a.min(b) < 0.5 { a.max(b) } else { 0.0 }
            }
            _ => 0.0,
        })
        .collect();
    Some(steps)
}

/// The terminal faces in edge-connected groups: the largest [`MAX_FIELDS`] − 1 apart, the
/// rest merged into one.
fn terminal_groups(adjacency: &Adjacency, terminal: &[bool]) -> Vec<Vec<u32>> {
    let mut seen = vec![false; terminal.len()];
    let mut groups: Vec<Vec<u32>> = Vec::new();
    for start in 0..terminal.len() {
        if !terminal[start] || seen[start] {
            continue;
        }
        seen[start] = true;
        let mut group = vec![start as u32];
        let mut k = 0;
        while k < group.len() {
            for g in adjacency.neighbours(group[k]) {
                if let Some(g) = (g != crate::mesh::adjacency::NO_FACE).then_some(g)
                    && terminal[g as usize]
                    && !seen[g as usize]
                {
                    seen[g as usize] = true;
                    group.push(g);
                }
            }
            k += 1;
        }
        groups.push(group);
    }
    groups.sort_by_key(|g| std::cmp::Reverse(g.len()));
    if groups.len() > MAX_FIELDS {
        let rest: Vec<u32> = groups.drain(MAX_FIELDS - 1..).flatten().collect();
        groups.push(rest);
    }
    groups
}

/// The default segmentation radius: three times the demonstrated spacing (the distance from
/// the first unit to the nearest other one), or six unit sizes with one unit. It does not
/// change when only the unit is resized and there are two units or more.
pub fn default_radius(points: &[Vec3], unit_size: f64) -> f64 {
    let spacing = points[1..]
        .iter()
        .map(|p| (*p - points[0]).length())
        .filter(|&d| d > 0.0)
        .fold(f64::INFINITY, f64::min);
    if spacing.is_finite() {
        3.0 * spacing
    } else {
        6.0 * unit_size
    }
}

impl AutoReport {
    /// One line for the region report's `method`.
    pub fn describe(&self) -> String {
        match self.disc_radius {
            Some(r) => {
                format!(
                    "{}: geodesic disc of radius {r:.3} (no crease bounds the demonstration; segmentation radius {:.3})",
                    RegionMethod::Auto,
                    self.radius
                ) + &self.joined()
            }
            None => {
                format!(
                    "{}: harmonic field, {} field{} cut along {} crease edge{} (segmentation radius {:.3})",
                    RegionMethod::Auto,
                    self.fields,
                    if self.fields == 1 { "" } else { "s" },
                    self.creases,
                    if self.creases == 1 { "" } else { "s" },
                    self.radius
                ) + &self.joined()
            }
        }
    }

    /// The words for the joined units' regions, if any.
    fn joined(&self) -> String {
        match self.joined_units {
            0 => String::new(),
            1 => "; joined with the region of 1 other demonstrated unit".to_owned(),
            n => format!("; joined with the regions of {n} other demonstrated units"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives::{cylinder, grid_box};
    use crate::region::tests::{centre, welded};

    #[test]
    fn the_default_radius_follows_the_spacing_not_the_unit() {
        let points = [
            Vec3::ZERO,
            Vec3::new(4.0, 0.0, 0.0),
            Vec3::new(0.0, 3.0, 0.0),
        ];
        assert_eq!(default_radius(&points, 1.0), 9.0);
        assert_eq!(default_radius(&points, 5.0), 9.0);
        assert_eq!(default_radius(&points[..1], 2.0), 12.0);
    }

    #[test]
    fn a_box_face_is_its_own_region() {
        let (m, a) = welded(&grid_box(6, Vec3::new(20.0, 20.0, 20.0)));
        let top = (0..m.triangles.len() as u32)
            .find(|&f| m.face_cross(f as usize).normalize().z > 0.99)
            .unwrap();
        let found = auto(&m, &a, top, centre(&m, top), 10.0).unwrap();
        assert!(
            found
                .faces
                .iter()
                .all(|&f| m.face_cross(f as usize).normalize().z > 0.99)
        );
        assert_eq!(found.faces.len(), 6 * 6 * 2);
        assert_eq!(found.report.method, "harmonic field");
        assert!(found.report.crease_support >= SUPPORTED);
    }

    #[test]
    fn the_region_holds_the_seed_in_one_piece() {
        let (m, a) = welded(&cylinder(8.0, 30.0, 48, 12));
        for seed in (0..m.triangles.len() as u32).step_by(97) {
            let found = auto(&m, &a, seed, centre(&m, seed), 6.0).unwrap();
            assert!(found.faces.binary_search(&seed).is_ok());
            let mut member = vec![false; m.triangles.len()];
            for &f in &found.faces {
                member[f as usize] = true;
            }
            assert_eq!(connected(&a, seed, &member).len(), found.faces.len());
            assert!(found.faces.len() < m.triangles.len());
        }
    }
}
