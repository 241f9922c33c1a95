//! Chords across a patch: interior edges of an inside patch whose two ends lie on the patch's
//! boundary, split at their midpoints before a profile moves the patch.
//!
//! A profile is zero on the boundary, so a chord would stay on the surface while the faces on
//! both sides of it rise: the raised patch would touch the surface along a line. That happens
//! where a unit narrows to a neck (two units that barely overlap) or in a unit thinner than its
//! first inset. The textured mesh is still closed there, but the bump pinches to zero
//! thickness, and as a solid of its own ([`separate`](crate::texture::separate())) the chord
//! would be an edge of four faces. Splitting each chord at its midpoint gives it a vertex off
//! the boundary, which the profile raises by its height there.
//!
//! Splitting the chord `(a, b)` with the midpoint `m` replaces each of its two faces `(a, b, c)`
//! by `(a, m, c)` and `(m, b, c)`; both faces share `m`, so the mesh stays closed and oriented.
//! `m` lies on the segment `ab`, which is straight on the surface because both faces lie in
//! input faces (it is inside one input face, or on the edge between two). Its UV in each face
//! is the midpoint of that face's UVs of `a` and `b`, and its origin is its barycentric
//! position in the input face of the first face.
//!
//! # Complexity
//!
//! Linear in the patch faces, plus a hash map over the chords.

use crate::mesh::{Mesh, Vec3};
use crate::texture::imprint::{Imprint, VertexOrigin};
use glam::DVec3;
use rustc_hash::{FxHashMap, FxHashSet};

/// The undirected key of an edge.
fn key(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

/// Barycentric coordinates of `p` in the triangle `t` (least squares off its plane).
pub(super) fn barycentric(p: Vec3, t: [Vec3; 3]) -> DVec3 {
    let (e0, e1, d) = (t[1] - t[0], t[2] - t[0], p - t[0]);
    let (d00, d01, d11) = (e0.dot(e0), e0.dot(e1), e1.dot(e1));
    let (d20, d21) = (d.dot(e0), d.dot(e1));
    let den = d00 * d11 - d01 * d01;
    if den.abs() <= f64::MIN_POSITIVE {
        return DVec3::splat(1.0 / 3.0);
    }
    let v = (d11 * d20 - d01 * d21) / den;
    let w = (d00 * d21 - d01 * d20) / den;
    DVec3::new(1.0 - v - w, v, w)
}

/// Splits every chord of the inside patches of `im` (an imprint of `input`); returns how many.
pub fn split_chords(im: &mut Imprint, input: &Mesh) -> usize {
    let mut on_boundary = vec![false; im.mesh.positions.len()];
    let mut loop_edges: FxHashSet<(u32, u32)> = FxHashSet::default();
    for lp in &im.boundary_loops {
        for (i, &v) in lp.iter().enumerate() {
            on_boundary[v as usize] = true;
            loop_edges.insert(key(v, lp[(i + 1) % lp.len()]));
        }
    }
    let mut chords: FxHashMap<(u32, u32), Vec<u32>> = FxHashMap::default();
    let is_chord = |a: u32, b: u32| {
        on_boundary[a as usize] && on_boundary[b as usize] && !loop_edges.contains(&key(a, b))
    };
    for (f, t) in im.mesh.triangles.iter().enumerate() {
        if !im.inside[f] {
            continue;
        }
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if is_chord(a, b) {
                chords.entry(key(a, b)).or_default().push(f as u32);
            }
        }
    }
    let mut order: Vec<(u32, u32)> = chords.keys().copied().collect();
    order.sort_unstable();
    let mut split = 0;
    for edge in order {
        let faces = chords[&edge].clone();
        // An interior edge of a closed patch has exactly two faces, both inside.
        if faces.len() != 2 {
            continue;
        }
        let (a, b) = edge;
        let m = im.mesh.positions.len() as u32;
        let p = (im.mesh.positions[a as usize] + im.mesh.positions[b as usize]) * 0.5;
        let origin = im.face_origin[faces[0] as usize];
        let corners = input.triangles[origin as usize];
        im.mesh.positions.push(p);
        im.vertex_origin.push(VertexOrigin::Face {
            face: origin,
            corners,
            barycentric: barycentric(p, corners.map(|v| input.positions[v as usize])),
        });
        for f in faces {
            let t = im.mesh.triangles[f as usize];
            let Some(k) = (0..3).find(|&k| key(t[k], t[(k + 1) % 3]) == edge) else {
                continue;
            };
            let (p, q, r) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            let f2 = im.mesh.triangles.len() as u32;
            im.mesh.triangles[f as usize] = [p, m, r];
            im.mesh.triangles.push([m, q, r]);
            let uv = im.face_uv[f as usize].map(|uv| {
                let (up, uq, ur) = (uv[k], uv[(k + 1) % 3], uv[(k + 2) % 3]);
                let um = (up + uq) * 0.5;
                ([up, um, ur], [um, uq, ur])
            });
            im.face_uv[f as usize] = uv.map(|u| u.0);
            im.face_uv.push(uv.map(|u| u.1));
            im.inside.push(im.inside[f as usize]);
            im.level.push(im.level[f as usize]);
            im.in_region.push(im.in_region[f as usize]);
            im.face_origin.push(im.face_origin[f as usize]);
            // The side (q, r) now belongs to the new face.
            if let Some(list) = chords.get_mut(&key(q, r)) {
                for g in list.iter_mut().filter(|g| **g == f) {
                    *g = f2;
                }
            }
        }
        split += 1;
    }
    split
}
