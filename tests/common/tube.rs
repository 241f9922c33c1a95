//! A thin-walled tube made by code, shared by the hole and verification tests.

use glam::DVec2;
use std::f64::consts::TAU;
use tabby::mesh::Mesh;

pub use tabby::mesh::primitives::tube;

/// The outer side of [`tube`] as a region with UV = (r·angle, z), the last slice's seam
/// corners at u + 2πr: the faces and their corner UVs.
pub fn outer_side(mesh: &Mesh, r: f64, segments: u32, stacks: u32) -> (Vec<u32>, Vec<[DVec2; 3]>) {
    let count = (2 * segments * stacks) as usize;
    let faces: Vec<u32> = (0..mesh.triangles.len() as u32)
        .filter(|&f| {
            let t = mesh.triangles[f as usize];
            t.iter().all(|&v| v < (stacks + 1) * segments)
        })
        .collect();
    assert_eq!(faces.len(), count);
    let uvs = faces
        .iter()
        .map(|&f| {
            let p = mesh.triangles[f as usize].map(|v| mesh.positions[v as usize]);
            let mut uv = p.map(|q| DVec2::new(r * q.y.atan2(q.x).rem_euclid(TAU), q.z));
            let max = uv.iter().map(|q| q.x).fold(0.0, f64::max);
            for q in &mut uv {
                if max - q.x > r * std::f64::consts::PI {
                    q.x += TAU * r;
                }
            }
            uv
        })
        .collect();
    (faces, uvs)
}
