//! The `manifold-rust` checker, and the conversions between [`Mesh`] and its `Manifold`.
//!
//! [`to_manifold`] imports a mesh at full `f64` precision (`MeshGLP<f64, u32>`), [`to_mesh`]
//! exports one back (positions merged by Manifold, no properties). [`check`] reads Manifold's
//! import status, compares its vertex count with the input's, computes the signed volume of the
//! exported mesh (Manifold's `volume()` is absolute) and runs Manifold's self-intersection test.

use super::{Checker, CheckerReport, Failure, genus_of, used_vertices};
use crate::mesh::validate::Findings;
use crate::mesh::{Mesh, Vec3};
use ::manifold_rust::manifold::Manifold;
use ::manifold_rust::types::{Error as Status, MeshGLP};
use std::time::Instant;

/// The version of `manifold-rust` this crate is built with (checked against `Cargo.lock` by a
/// test).
pub const VERSION: &str = "0.19.6";

/// `mesh` as a Manifold; see [`Manifold::status`] for whether the import succeeded.
pub fn to_manifold(mesh: &Mesh) -> Manifold {
    let glp = MeshGLP::<f64, u32> {
        num_prop: 3,
        vert_properties: mesh.positions.iter().flat_map(|p| p.to_array()).collect(),
        tri_verts: mesh.triangles.iter().flatten().copied().collect(),
        ..MeshGLP::default()
    };
    Manifold::from_mesh_glp(&glp)
}

/// The triangles of a Manifold as a [`Mesh`] (empty for an empty Manifold).
pub fn to_mesh(manifold: &Manifold) -> Mesh {
    let glp = manifold.get_mesh_glp::<f64, u32>(-1);
    let np = (glp.num_prop as usize).max(3);
    let positions = glp
        .vert_properties
        .chunks_exact(np)
        .map(|p| Vec3::new(p[0], p[1], p[2]))
        .collect();
    let triangles = glp
        .tri_verts
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    Mesh::new(positions, triangles)
}

/// Manifold's status as a word, e.g. `NotManifold`.
pub fn status_name(status: Status) -> String {
    format!("{status:?}")
}

/// The `manifold-rust` checker; see the [module documentation](self).
pub fn check(mesh: &Mesh) -> CheckerReport {
    check_with(mesh, SelfIntersections::Test)
}

/// Whether [`check_with`] asks Manifold's own self-intersection test, which costs about as much
/// as the import (8 s each for 1.3 million triangles on a 2-core machine).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SelfIntersections {
    /// Run it: a crossing is a [`Failure::SelfIntersecting`].
    Test,
    /// Leave it to another checker (the pipeline's changed-face search, which also knows which
    /// crossings the input already had).
    Skip,
}

/// [`check`], with or without Manifold's self-intersection test.
pub fn check_with(mesh: &Mesh, self_intersections: SelfIntersections) -> CheckerReport {
    let clock = Instant::now();
    let mut failures = Vec::new();
    let (mut volume, mut genus) = (None, None);
    if mesh.triangles.is_empty() {
        failures.push(Failure::Empty);
    } else {
        let m = to_manifold(mesh);
        let status = m.status();
        if status != Status::NoError || m.is_empty() {
            failures.push(Failure::Rejected {
                status: status_name(status),
            });
        } else {
            let input = used_vertices(mesh);
            if m.num_vert() > input {
                failures.push(Failure::SplitVertices {
                    input,
                    manifold: m.num_vert(),
                });
            }
            let v = to_mesh(&m).signed_volume();
            if v.is_nan() || v <= 0.0 {
                failures.push(Failure::InsideOut { volume: v });
            }
            if self_intersections == SelfIntersections::Test && m.as_impl().is_self_intersecting() {
                failures.push(Failure::SelfIntersecting {
                    pairs: Findings {
                        count: 1,
                        first: Vec::new(),
                    },
                });
            }
            volume = Some(v);
            genus = Some(genus_of(m.num_vert(), m.num_edge(), m.num_tri()));
        }
    }
    CheckerReport::new(
        Checker::ManifoldRust,
        "manifold-rust",
        VERSION,
        failures,
        volume,
        genus,
        clock.elapsed().as_secs_f64(),
    )
}
