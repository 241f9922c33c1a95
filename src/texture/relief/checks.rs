//! The relief's two checks (see the [relief's documentation](super)): border walls that would
//! lie on the neighbouring face, and self-intersections at the moved faces.
//!
//! # Complexity
//!
//! The border check is linear in the imprint's faces (an adjacency); the intersection check
//! builds a BVH of the result and tests each moved face against the faces whose boxes it
//! overlaps, O(n log n).
//!
//! # Errors
//!
//! [`ReliefError::BorderWall`] and [`ReliefError::SelfIntersection`], naming the unit.

use super::{BORDER_ANGLE_TOLERANCE, ReliefError};
use crate::index::OptIndex;
use crate::mesh::adjacency::Adjacency;
use crate::mesh::bvh::Bvh;
use crate::mesh::validate::intersect::{faces_intersect, is_degenerate};
use crate::mesh::{Aabb, Mesh, Vec3};
use crate::texture::extrude::blended;
use crate::texture::imprint::Imprint;
use rayon::prelude::*;
use std::f64::consts::TAU;

/// [`ReliefError::BorderWall`] for the first border edge whose wall meets its neighbour.
pub(super) fn check_border_walls(
    im: &Imprint,
    normals: &[Vec3],
    depth: f64,
    face_shape: &[OptIndex],
    unit_of: &impl Fn(OptIndex) -> u32,
) -> Result<(), ReliefError> {
    if depth == 0.0 {
        return Ok(());
    }
    let mesh = &im.mesh;
    let adjacency = Adjacency::new(mesh);
    let p = |v: u32| mesh.positions[v as usize];
    for (f, t) in mesh.triangles.iter().enumerate() {
        if !im.inside[f] {
            continue;
        }
        for k in 0..3 {
            let Some(g) = adjacency.neighbour(f as u32, k) else {
                continue;
            };
            if im.in_region[g as usize] {
                continue;
            }
            let (a, b, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            let Some(&o) = mesh.triangles[g as usize]
                .iter()
                .find(|&&v| v != a && v != b)
            else {
                continue;
            };
            let e = (p(b) - p(a)).normalize_or_zero();
            let perp = |v: Vec3| (v - e * v.dot(e)).normalize_or_zero();
            let m_f = perp(p(c) - p(a));
            let n_f = mesh.face_cross(f).normalize_or_zero();
            let m_g = perp(p(o) - p(a));
            let w = perp((blended(im, normals, a) + blended(im, normals, b)) * depth.signum());
            if m_f == Vec3::ZERO || m_g == Vec3::ZERO || w == Vec3::ZERO {
                continue;
            }
            // Angles about the edge from the patch's face, turning into the material.
            let angle = |v: Vec3| v.dot(-n_f).atan2(v.dot(m_f)).rem_euclid(TAU);
            let (ag, aw) = (angle(m_g), angle(w));
            let meets = if depth < 0.0 {
                aw >= ag - BORDER_ANGLE_TOLERANCE
            } else {
                aw <= ag + BORDER_ANGLE_TOLERANCE
            };
            if meets {
                return Err(ReliefError::BorderWall {
                    unit: unit_of(face_shape[f]),
                    edge: [a, b],
                });
            }
        }
    }
    Ok(())
}

/// [`ReliefError::SelfIntersection`] for the first moved face that meets another face.
pub(crate) fn check_intersections(
    mesh: &Mesh,
    face_shape: &[OptIndex],
    unit_of: &(impl Fn(OptIndex) -> u32 + Sync),
) -> Result<(), ReliefError> {
    let degenerate: Vec<bool> = mesh
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| mesh.positions[v as usize]);
            is_degenerate(a, b, c)
        })
        .collect();
    let bvh = Bvh::new(mesh);
    let moved = |f: u32| face_shape[f as usize].is_some();
    // Each moved face against the faces its box meets; a pair of moved faces is tested once.
    let hit = (0..mesh.triangles.len() as u32)
        .into_par_iter()
        .filter(|&f| moved(f) && !degenerate[f as usize])
        .find_map_first(|f| {
            let corners = mesh.triangles[f as usize].map(|v| mesh.positions[v as usize]);
            let mut found = None;
            bvh.for_each_in_box(&Aabb::of_points(&corners), |g| {
                if found.is_none()
                    && g != f
                    && !degenerate[g as usize]
                    && (!moved(g) || g > f)
                    && faces_intersect(mesh, f, g)
                {
                    found = Some(g);
                }
            });
            found.map(|g| (f, g))
        });
    if let Some((face, other)) = hit {
        return Err(ReliefError::SelfIntersection {
            unit: unit_of(face_shape[face as usize]),
            face,
            other,
        });
    }
    Ok(())
}
