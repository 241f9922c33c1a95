//! A thin-walled tube made by code, shared by the hole and verification tests.

use glam::DVec2;
use std::f64::consts::TAU;
use tabby::mesh::{Mesh, Vec3};

/// A hollow tube around the z axis: outer radius `r`, wall `w`, height `h`, with `segments`
/// slices and `stacks` bands on each side, closed by two flat rings. Genus 1. Vertices: ring
/// `k` of the outer side is `k · segments ..`, the inner side follows.
pub fn tube(r: f64, w: f64, h: f64, segments: u32, stacks: u32) -> Mesh {
    let (n, m) = (segments, stacks);
    let mut positions = Vec::new();
    for radius in [r, r - w] {
        for k in 0..=m {
            let z = h * k as f64 / m as f64;
            for s in 0..n {
                let a = TAU * s as f64 / n as f64;
                positions.push(Vec3::new(radius * a.cos(), radius * a.sin(), z));
            }
        }
    }
    let outer = |k: u32, s: u32| k * n + s % n;
    let inner = |k: u32, s: u32| (m + 1) * n + k * n + s % n;
    let mut triangles = Vec::new();
    let mut quad = |a: u32, b: u32, c: u32, d: u32| {
        triangles.push([a, b, c]);
        triangles.push([a, c, d]);
    };
    for s in 0..n {
        for k in 0..m {
            quad(
                outer(k, s),
                outer(k, s + 1),
                outer(k + 1, s + 1),
                outer(k + 1, s),
            );
            quad(
                inner(k, s + 1),
                inner(k, s),
                inner(k + 1, s),
                inner(k + 1, s + 1),
            );
        }
        quad(inner(0, s), inner(0, s + 1), outer(0, s + 1), outer(0, s));
        quad(outer(m, s), outer(m, s + 1), inner(m, s + 1), inner(m, s));
    }
    Mesh::new(positions, triangles)
}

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
