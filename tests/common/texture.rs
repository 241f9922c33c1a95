//! Fixtures shared by the texture tests: unit polygons, a hand-made cylinder chart, and the
//! check that a result is a clean solid.

use glam::DVec2;
use std::f64::consts::TAU;
use tabby::mesh::validate::{ValidateOptions, ValidationReport, validate};
use tabby::mesh::{Mesh, primitives};
use tabby::texture::Placed;

/// A regular `n`-gon of circumradius `r` around `c`, counter-clockwise.
pub fn circle(c: DVec2, r: f64, n: usize) -> Vec<DVec2> {
    (0..n)
        .map(|i| c + r * DVec2::from_angle(TAU * i as f64 / n as f64))
        .collect()
}

/// A unit with `outer` as its only ring.
pub fn unit(outer: Vec<DVec2>) -> Placed {
    Placed {
        unit: 0,
        outer,
        holes: vec![],
    }
}

/// Twice the signed area of a ring.
pub fn area2(ring: &[DVec2]) -> f64 {
    (0..ring.len())
        .map(|i| ring[i].perp_dot(ring[(i + 1) % ring.len()]))
        .sum()
}

/// The side of `primitives::cylinder` unrolled by hand: u = r·angle, v = z, with the faces of
/// the last slice given u + 2πr at their seam corners.
pub fn cylinder_side(r: f64, segments: u32, stacks: u32) -> (Mesh, Vec<u32>, Vec<[DVec2; 3]>) {
    let mesh = primitives::cylinder(r, 1.0, segments, stacks);
    let mut faces = Vec::new();
    let mut uvs = Vec::new();
    for (f, t) in mesh.triangles.iter().enumerate() {
        let p = t.map(|v| mesh.positions[v as usize]);
        if p.iter().any(|q| q.x * q.x + q.y * q.y < 0.5 * r * r) {
            continue; // a cap
        }
        let mut uv = p.map(|q| DVec2::new(r * q.y.atan2(q.x).rem_euclid(TAU), q.z));
        let max = uv.iter().map(|q| q.x).fold(0.0, f64::max);
        for q in &mut uv {
            if max - q.x > r * std::f64::consts::PI {
                q.x += TAU * r;
            }
        }
        faces.push(f as u32);
        uvs.push(uv);
    }
    (mesh, faces, uvs)
}

/// The faces of `mesh` whose corners all lie on the plane z = `z`, with UV = (x, y).
pub fn plane_region(mesh: &Mesh, z: f64) -> (Vec<u32>, Vec<[DVec2; 3]>) {
    let mut faces = Vec::new();
    let mut uvs = Vec::new();
    for (f, t) in mesh.triangles.iter().enumerate() {
        let p = t.map(|v| mesh.positions[v as usize]);
        if p.iter().all(|q| q.z == z) {
            faces.push(f as u32);
            uvs.push(p.map(|q| DVec2::new(q.x, q.y)));
        }
    }
    (faces, uvs)
}

/// A unit polygon with the unit id `id`.
pub fn unit_id(id: u32, outer: Vec<DVec2>) -> Placed {
    Placed {
        unit: id,
        outer,
        holes: vec![],
    }
}

/// Asserts that `mesh` is a clean solid by our validator: printable (closed, oriented, of
/// positive volume), free of self-intersections and of distinct vertices within the weld
/// tolerance of each other (which a welding reader would turn into zero-area slivers); returns
/// the report for further checks.
pub fn assert_solid(mesh: &Mesh) -> ValidationReport {
    let report = validate(mesh, &ValidateOptions::DEFAULT);
    assert!(report.is_printable(), "{:?}", report.errors());
    if let Some(near) = tabby::verify::near_vertices(mesh, 10) {
        panic!("{near}");
    }
    assert_eq!(
        report.self_intersections.as_ref().map(|f| f.count),
        Some(0),
        "{:?}",
        report.warnings()
    );
    report
}

/// [`assert_solid`], and no vertex where the surface pinches (non-manifold vertices).
pub fn assert_vertex_manifold_solid(mesh: &Mesh) {
    let report = assert_solid(mesh);
    assert!(
        report.non_manifold_vertices.is_empty(),
        "{:?}",
        report.warnings()
    );
}
