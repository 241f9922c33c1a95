//! The C++ Manifold checker, through `manifold-rs` (cargo feature `manifold-cpp`).
//!
//! The binding takes `f32` positions and says only whether the result is empty, so [`check`]
//! reads everything else from the mesh Manifold hands back: its vertex count against the
//! input's, its signed volume, and its genus. Overlapping components are found by importing
//! each connected component alone and unioning them (see the [parent module](super)); a mesh
//! of one component is imported once.

use super::{Checker, CheckerReport, Failure, genus_of, used_vertices};
use crate::mesh::adjacency::Adjacency;
use crate::mesh::validate::topology::face_components;
use crate::mesh::{Mesh, Vec3};
use manifold_rs::{Manifold, Mesh as CppMesh};
use std::time::Instant;

/// The version of `manifold-rs` this crate is built with (checked against `Cargo.lock` by a
/// test); it bundles the C++ Manifold 3.0.0.
pub const VERSION: &str = "0.7.0 (Manifold 3.0.0)";

/// A union is "smaller than its parts" when it loses more than this fraction of their volume:
/// well above the rounding of `f32` positions.
const OVERLAP_TOLERANCE: f64 = 1e-5;

/// `mesh` as a C++ Manifold (empty when the library refuses it).
pub fn to_manifold(mesh: &Mesh) -> Manifold {
    let vertices: Vec<f32> = mesh
        .positions
        .iter()
        .flat_map(|p| p.to_array().map(|x| x as f32))
        .collect();
    let indices: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
    CppMesh::new(&vertices, &indices).to_manifold()
}

/// The triangles of a C++ Manifold as a [`Mesh`].
pub fn to_mesh(manifold: &Manifold) -> Mesh {
    let m = manifold.to_mesh();
    let np = (m.num_props() as usize).max(3);
    let positions = m
        .vertices()
        .chunks_exact(np)
        .map(|p| Vec3::new(p[0] as f64, p[1] as f64, p[2] as f64))
        .collect();
    let triangles = m
        .indices()
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    Mesh::new(positions, triangles)
}

/// Each connected component of `mesh` as its own mesh, with only the vertices it uses, from
/// `label`, the component of each face, and their `count`.
fn components(mesh: &Mesh, label: &[u32], count: usize) -> Vec<Mesh> {
    let mut parts = vec![Mesh::default(); count];
    // Per vertex, the component it was last indexed in and its index there.
    let mut index: Vec<Option<(u32, u32)>> = vec![None; mesh.positions.len()];
    // Face by face in component order, so each vertex is indexed once per component.
    let mut order: Vec<usize> = (0..mesh.triangles.len()).collect();
    order.sort_by_key(|&f| label[f]);
    for f in order {
        let (t, c) = (&mesh.triangles[f], label[f]);
        let part = &mut parts[c as usize];
        let tri = t.map(|v| {
            let slot = &mut index[v as usize];
            match *slot {
                Some((component, i)) if component == c => i,
                _ => {
                    let i = part.positions.len() as u32;
                    *slot = Some((c, i));
                    part.positions.push(mesh.positions[v as usize]);
                    i
                }
            }
        });
        part.triangles.push(tri);
    }
    parts
}

/// Whether the union of `parts` (each read by Manifold) loses volume; `(sum, union)` if so.
fn overlap(parts: &[Manifold], volumes: &[f64]) -> Option<(f64, f64)> {
    if parts.len() < 2 {
        return None;
    }
    let mut union = parts[0].union(&parts[1]);
    for p in &parts[2..] {
        union = union.union(p);
    }
    let sum: f64 = volumes.iter().sum();
    let u = to_mesh(&union).signed_volume();
    (u < sum * (1.0 - OVERLAP_TOLERANCE)).then_some((sum, u))
}

/// One connected component of a mesh and its signed volume.
type Component = (Mesh, f64);

/// Whether the connected components of `mesh` overlap: its shells, and apart from them its
/// cavities (each turned outward), each group unioned among itself by Manifold, must keep the
/// sum of their volumes. A group of fewer than two components cannot overlap, so a mesh of one
/// shell (the usual case) costs one labelling of its faces and no import.
fn overlapping_components(mesh: &Mesh) -> Option<Failure> {
    let (label, count) = face_components(mesh, &Adjacency::new(mesh));
    if count < 2 {
        return None;
    }
    let (shells, cavities): (Vec<Component>, Vec<Component>) = components(mesh, &label, count)
        .into_iter()
        .map(|part| {
            let volume = part.signed_volume();
            (part, volume)
        })
        .filter(|&(_, volume)| volume != 0.0)
        .partition(|&(_, volume)| volume > 0.0);
    for (group, outward) in [(shells, true), (cavities, false)] {
        if group.len() < 2 {
            continue;
        }
        let (parts, volumes): (Vec<Manifold>, Vec<f64>) = group
            .iter()
            .map(|(part, volume)| {
                if outward {
                    (to_manifold(part), *volume)
                } else {
                    (to_manifold(&part.transformed(|p| p, true)), -volume)
                }
            })
            .unzip();
        if let Some((sum, union)) = overlap(&parts, &volumes) {
            return Some(Failure::OverlappingComponents { sum, union });
        }
    }
    None
}

/// The C++ Manifold checker; see the [module documentation](self).
pub fn check(mesh: &Mesh) -> CheckerReport {
    let clock = Instant::now();
    let mut failures = Vec::new();
    let (mut volume, mut genus) = (None, None);
    if mesh.triangles.is_empty() {
        failures.push(Failure::Empty);
    } else {
        let m = to_manifold(mesh);
        if m.is_empty() {
            failures.push(Failure::Rejected {
                status: "Empty".into(),
            });
        } else {
            let out = to_mesh(&m);
            let input = used_vertices(mesh);
            let vertices = used_vertices(&out);
            if vertices > input {
                failures.push(Failure::SplitVertices {
                    input,
                    manifold: vertices,
                });
            }
            let v = out.signed_volume();
            if v.is_nan() || v <= 0.0 {
                failures.push(Failure::InsideOut { volume: v });
            }
            let edges = Adjacency::new(&out).edge_count();
            genus = Some(genus_of(vertices, edges, out.triangles.len()));
            volume = Some(v);
            if let Some(overlapping) = overlapping_components(mesh) {
                failures.push(overlapping);
            }
        }
    }
    CheckerReport::new(
        Checker::ManifoldCpp,
        "Manifold (C++) via manifold-rs",
        VERSION,
        failures,
        volume,
        genus,
        clock.elapsed().as_secs_f64(),
    )
}
