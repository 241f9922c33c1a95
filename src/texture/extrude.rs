//! Raise (bump) or sink (emboss) the inside patches of an [`Imprint`], closed by construction.
//!
//! Every vertex of an inside patch moves by `depth · n(p)`, where `n(p)` is the normalized
//! blend of the vertex normals of the input: at an input vertex its own normal; at a crossing
//! on an input edge the blend of that edge's two normals by the crossing's `t` (the same from
//! both faces of the edge); inside an input face the barycentric blend of its corners' normals.
//! Vertex normals are angle-weighted over the *region's* faces only, so a flat region is raised
//! along its exact normal.
//!
//! Vertices on a patch boundary are duplicated: the base copy stays with the outside faces, the
//! offset copy goes with the patch. Every boundary edge `(a, b)` (directed as the patch
//! traverses it) gets a wall quad, triangles `(a, b, b′)` and `(a, b′, a′)`. That winding pairs
//! each wall edge with the opposite direction of its neighbour (outside face, patch, or the next
//! wall), so the result is closed and consistently oriented whenever the imprint is; a negative
//! depth (emboss) uses the same triangles, whose normals then turn by themselves.
//!
//! # Limitations
//!
//! This is the flat profile; [`relief`](super::relief()) adds the others. A patch cut at the
//! region's border gets a wall along the border edge; for an emboss (negative depth) where the
//! neighbouring face continues in the wall's direction (a pocket at a cube's edge) that wall
//! lies on the neighbour and the result self-intersects. `extrude` does not check this;
//! [`relief`](super::relief()) refuses it before output
//! ([`ReliefError::BorderWall`](super::ReliefError::BorderWall)), and also tests the result
//! for self-intersections.
//!
//! # Complexity
//!
//! Linear in the size of the mesh.
//!
//! # Errors
//!
//! [`ExtrudeError::NonFiniteDepth`] for a NaN or infinite depth, and
//! [`ExtrudeError::NoNormal`] when a patch vertex's blended normal vanishes (opposite normals
//! across a knife edge).

use super::imprint::{Imprint, VertexOrigin};
use crate::mesh::normals::vertex_normals;
use crate::mesh::{Mesh, Vec3};
use thiserror::Error;

/// How far to move the patches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExtrudeOptions {
    /// The offset along the surface normal: positive raises a bump, negative sinks an emboss.
    /// Default: 0.5 (model units, millimetres in a 3MF).
    pub depth: f64,
}

impl ExtrudeOptions {
    /// The defaults, as documented on each field.
    pub const DEFAULT: ExtrudeOptions = ExtrudeOptions { depth: 0.5 };
}

impl Default for ExtrudeOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Why an extrusion failed.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ExtrudeError {
    /// The depth is NaN or infinite.
    #[error("the extrusion depth {depth} is not finite")]
    NonFiniteDepth {
        /// The depth given.
        depth: f64,
    },
    /// The blended normal at a patch vertex is zero.
    #[error("patch vertex {vertex} has no normal (its neighbouring normals cancel)")]
    NoNormal {
        /// The output vertex of the imprint.
        vertex: u32,
    },
}

/// The angle-weighted vertex normals of the input mesh over the region's faces only.
pub(crate) fn region_normals(imprint: &Imprint) -> Vec<Vec3> {
    let mesh = &imprint.mesh;
    let region = Mesh::new(
        mesh.positions.clone(),
        mesh.triangles
            .iter()
            .zip(&imprint.in_region)
            .filter(|(_, r)| **r)
            .map(|(t, _)| *t)
            .collect(),
    );
    vertex_normals(&region)
}

/// The angle-weighted vertex normals of `mesh` (the input) over `region_faces` only: the same
/// as [`region_normals`] of any imprint of it, also where a footprint's triangulation left input
/// vertices out.
pub(crate) fn input_region_normals(mesh: &Mesh, region_faces: &[u32]) -> Vec<Vec3> {
    let region = Mesh::new(
        mesh.positions.clone(),
        (region_faces.iter())
            .filter_map(|&f| mesh.triangles.get(f as usize).copied())
            .collect(),
    );
    vertex_normals(&region)
}

/// The blended, normalized normal at output vertex `v` of the imprint.
pub(crate) fn blended(imprint: &Imprint, normals: &[Vec3], v: u32) -> Vec3 {
    blend(imprint, normals, v).normalize_or_zero()
}

/// The blend of input vertex normals at output vertex `v` of the imprint, not normalized: it
/// is linear along an input edge and inside an input face.
pub(crate) fn blend(imprint: &Imprint, normals: &[Vec3], v: u32) -> Vec3 {
    let n = |i: u32| normals[i as usize];
    match imprint.vertex_origin[v as usize] {
        VertexOrigin::Vertex(i) => n(i),
        VertexOrigin::Edge { a, b, t } => n(a) * (1.0 - t) + n(b) * t,
        VertexOrigin::Face {
            corners,
            barycentric: w,
            ..
        } => n(corners[0]) * w.x + n(corners[1]) * w.y + n(corners[2]) * w.z,
    }
}

/// The imprinted mesh with its inside patches offset by `options.depth` and walled in.
pub fn extrude(imprint: &Imprint, options: &ExtrudeOptions) -> Result<Mesh, ExtrudeError> {
    let depth = options.depth;
    if !depth.is_finite() {
        return Err(ExtrudeError::NonFiniteDepth { depth });
    }
    let mesh = &imprint.mesh;
    let normals = region_normals(imprint);
    let nv = mesh.positions.len();
    let mut in_patch = vec![false; nv];
    for (t, _) in mesh
        .triangles
        .iter()
        .zip(&imprint.inside)
        .filter(|(_, i)| **i)
    {
        for &v in t {
            in_patch[v as usize] = true;
        }
    }
    let mut positions = mesh.positions.clone();
    let mut top: Vec<u32> = (0..nv as u32).collect();
    for lp in &imprint.boundary_loops {
        for &v in lp {
            if top[v as usize] == v {
                top[v as usize] = positions.len() as u32;
                positions.push(mesh.positions[v as usize]);
            }
        }
    }
    for v in 0..nv as u32 {
        if !in_patch[v as usize] {
            continue;
        }
        let n = blended(imprint, &normals, v);
        if n == Vec3::ZERO {
            return Err(ExtrudeError::NoNormal { vertex: v });
        }
        positions[top[v as usize] as usize] = mesh.positions[v as usize] + n * depth;
    }
    let mut triangles: Vec<[u32; 3]> = mesh
        .triangles
        .iter()
        .zip(&imprint.inside)
        .map(|(t, &inside)| {
            if inside {
                t.map(|v| top[v as usize])
            } else {
                *t
            }
        })
        .collect();
    for lp in &imprint.boundary_loops {
        for i in 0..lp.len() {
            let (a, b) = (lp[i], lp[(i + 1) % lp.len()]);
            let (a2, b2) = (top[a as usize], top[b as usize]);
            triangles.push([a, b, b2]);
            triangles.push([a, b2, a2]);
        }
    }
    Ok(Mesh::new(positions, triangles))
}
