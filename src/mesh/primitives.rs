//! Closed, outward-wound meshes made from parameters: for tests, benchmarks and examples.

use super::{Mesh, Vec3};

/// An axis-aligned cube with one corner at the origin and edges of length `size`, with 8
/// shared vertices and 12 triangles.
pub fn cube(size: f64) -> Mesh {
    let positions = (0..8)
        .map(|i| size * Vec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
        .collect();
    let triangles = vec![
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ];
    Mesh::new(positions, triangles)
}

/// A closed axis-aligned box from the origin to `size` whose six faces are `n × n` grids
/// (each cell two triangles), with shared vertices: a flat-faced mesh fine enough to cut into.
pub fn grid_box(n: u32, size: Vec3) -> Mesh {
    let n = n.max(1);
    let mut index: std::collections::HashMap<[u32; 3], u32> = std::collections::HashMap::new();
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    let mut vertex = |p: [u32; 3]| {
        *index.entry(p).or_insert_with(|| {
            positions.push(Vec3::new(p[0] as f64, p[1] as f64, p[2] as f64) / n as f64 * size);
            positions.len() as u32 - 1
        })
    };
    // Each face: an origin, two in-plane axes (right-handed with the outward normal).
    let faces: [([u32; 3], [u32; 3], [u32; 3]); 6] = [
        ([0, 0, n], [1, 0, 0], [0, 1, 0]),
        ([0, 0, 0], [0, 1, 0], [1, 0, 0]),
        ([0, 0, 0], [1, 0, 0], [0, 0, 1]),
        ([0, n, 0], [0, 0, 1], [1, 0, 0]),
        ([0, 0, 0], [0, 0, 1], [0, 1, 0]),
        ([n, 0, 0], [0, 1, 0], [0, 0, 1]),
    ];
    for (o, a, b) in faces {
        let at = |i: u32, j: u32| [0, 1, 2].map(|k| o[k] + i * a[k] + j * b[k]);
        for i in 0..n {
            for j in 0..n {
                let v00 = vertex(at(i, j));
                let v10 = vertex(at(i + 1, j));
                let v01 = vertex(at(i, j + 1));
                let v11 = vertex(at(i + 1, j + 1));
                triangles.push([v00, v10, v11]);
                triangles.push([v00, v11, v01]);
            }
        }
    }
    Mesh::new(positions, triangles)
}

/// A latitude–longitude sphere about the origin with `rings` bands (at least 2) and `segments`
/// slices (at least 3): `2 * segments * (rings - 1)` triangles.
pub fn uv_sphere(radius: f64, rings: u32, segments: u32) -> Mesh {
    let rings = rings.max(2);
    let segments = segments.max(3);
    let mut positions = vec![Vec3::new(0.0, 0.0, radius)];
    for r in 1..rings {
        let theta = std::f64::consts::PI * r as f64 / rings as f64;
        for s in 0..segments {
            let phi = std::f64::consts::TAU * s as f64 / segments as f64;
            positions.push(
                radius
                    * Vec3::new(
                        theta.sin() * phi.cos(),
                        theta.sin() * phi.sin(),
                        theta.cos(),
                    ),
            );
        }
    }
    positions.push(Vec3::new(0.0, 0.0, -radius));
    let south = positions.len() as u32 - 1;
    let at = |r: u32, s: u32| 1 + (r - 1) * segments + s % segments;
    let mut triangles = Vec::new();
    for s in 0..segments {
        triangles.push([0, at(1, s), at(1, s + 1)]);
        triangles.push([south, at(rings - 1, s + 1), at(rings - 1, s)]);
    }
    for r in 1..rings - 1 {
        for s in 0..segments {
            let (a, b, c, d) = (at(r, s), at(r, s + 1), at(r + 1, s), at(r + 1, s + 1));
            triangles.push([a, c, b]);
            triangles.push([b, c, d]);
        }
    }
    Mesh::new(positions, triangles)
}

/// A closed cylinder around the z axis from `z = 0` to `z = height`, with `segments` slices
/// and `stacks` bands on its side; the caps are fans about a centre vertex.
pub fn cylinder(radius: f64, height: f64, segments: u32, stacks: u32) -> Mesh {
    let segments = segments.max(3);
    let stacks = stacks.max(1);
    let mut positions = Vec::new();
    for k in 0..=stacks {
        let z = height * k as f64 / stacks as f64;
        for s in 0..segments {
            let phi = std::f64::consts::TAU * s as f64 / segments as f64;
            positions.push(Vec3::new(radius * phi.cos(), radius * phi.sin(), z));
        }
    }
    let at = |k: u32, s: u32| k * segments + s % segments;
    let bottom = positions.len() as u32;
    positions.push(Vec3::ZERO);
    positions.push(Vec3::new(0.0, 0.0, height));
    let top = bottom + 1;
    let mut triangles = Vec::new();
    for s in 0..segments {
        for k in 0..stacks {
            let (a, b, c, d) = (at(k, s), at(k, s + 1), at(k + 1, s), at(k + 1, s + 1));
            triangles.push([a, b, d]);
            triangles.push([a, d, c]);
        }
        triangles.push([bottom, at(0, s + 1), at(0, s)]);
        triangles.push([top, at(stacks, s), at(stacks, s + 1)]);
    }
    Mesh::new(positions, triangles)
}

/// A hollow tube around the z axis: outer radius `r`, wall `w`, height `h`, with `segments`
/// slices and `stacks` bands on each side, closed by two flat rings. Genus 1. Vertices: ring
/// `k` of the outer side is `k · segments ..`, the inner side follows.
pub fn tube(r: f64, w: f64, h: f64, segments: u32, stacks: u32) -> Mesh {
    let (n, m) = (segments.max(3), stacks.max(1));
    let mut positions = Vec::new();
    for radius in [r, r - w] {
        for k in 0..=m {
            let z = h * k as f64 / m as f64;
            for s in 0..n {
                let a = std::f64::consts::TAU * s as f64 / n as f64;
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

/// Splits every triangle of `mesh` into four at the midpoints of its sides (each side's
/// midpoint made once and shared by both faces of the side), `times` times: 4^`times` as
/// many triangles, the same surface, every new triangle similar to its parent. A closed,
/// welded mesh stays closed and welded.
pub fn subdivide(mesh: &Mesh, times: u32) -> Mesh {
    let mut mesh = mesh.clone();
    for _ in 0..times {
        let mut positions = mesh.positions.clone();
        let mut midpoint: std::collections::HashMap<[u32; 2], u32> =
            std::collections::HashMap::with_capacity(mesh.triangles.len() * 3 / 2);
        let mut mid = |a: u32, b: u32| {
            *midpoint.entry([a.min(b), a.max(b)]).or_insert_with(|| {
                positions.push(0.5 * (mesh.positions[a as usize] + mesh.positions[b as usize]));
                positions.len() as u32 - 1
            })
        };
        let mut triangles = Vec::with_capacity(4 * mesh.triangles.len());
        for &[a, b, c] in &mesh.triangles {
            let (ab, bc, ca) = (mid(a, b), mid(b, c), mid(c, a));
            triangles.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
        }
        mesh = Mesh::new(positions, triangles);
    }
    mesh
}

/// A sphere about the origin made from an icosahedron whose faces are split `subdivisions`
/// times (see [`subdivide`]) and whose vertices are pushed out to the sphere: `20 · 4^n`
/// nearly equilateral triangles.
pub fn icosphere(radius: f64, subdivisions: u32) -> Mesh {
    let g = (1.0 + 5f64.sqrt()) / 2.0;
    let positions = [
        [-1.0, g, 0.0],
        [1.0, g, 0.0],
        [-1.0, -g, 0.0],
        [1.0, -g, 0.0],
        [0.0, -1.0, g],
        [0.0, 1.0, g],
        [0.0, -1.0, -g],
        [0.0, 1.0, -g],
        [g, 0.0, -1.0],
        [g, 0.0, 1.0],
        [-g, 0.0, -1.0],
        [-g, 0.0, 1.0],
    ]
    .map(Vec3::from_array)
    .to_vec();
    let triangles = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    let fine = subdivide(&Mesh::new(positions, triangles), subdivisions);
    fine.transformed(|p| radius * p.normalize(), false)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn volumes_are_positive_and_close_to_the_smooth_shapes() {
        let s = uv_sphere(1.0, 64, 128);
        let v = 4.0 / 3.0 * std::f64::consts::PI;
        assert!((s.signed_volume() - v).abs() / v < 0.01);
        let c = cylinder(1.0, 2.0, 256, 3);
        let v = std::f64::consts::PI * 2.0;
        assert!((c.signed_volume() - v).abs() / v < 0.01);
        let i = icosphere(1.0, 4);
        assert_eq!(i.triangles.len(), 20 * 256);
        let v = 4.0 / 3.0 * std::f64::consts::PI;
        assert!((i.signed_volume() - v).abs() / v < 0.01);
    }

    #[test]
    fn subdividing_keeps_the_surface_and_quadruples_the_faces() {
        let c = cylinder(1.0, 2.0, 16, 1);
        let s = subdivide(&c, 2);
        s.sanity_check();
        assert_eq!(s.triangles.len(), 16 * c.triangles.len());
        assert!((s.signed_volume() - c.signed_volume()).abs() < 1e-12);
        assert!((s.area() - c.area()).abs() < 1e-12);
        // Welded: V − E + F = 2 for a sphere-like surface, E = 3F/2.
        let f = s.triangles.len() as i64;
        assert_eq!(s.positions.len() as i64 - 3 * f / 2 + f, 2);
    }
}
