//! From points in space to points in a chart: projection onto the surface, UV by barycentric
//! coordinates, and tangent directions mapped into UV.

use crate::mesh::bvh::{Bvh, ClosestPoint};
use crate::mesh::{Mesh, Vec3};
use crate::param::Chart;
use glam::DVec2;

/// Where each face of the mesh sits in a chart: `slot[face]` is its index in `chart.faces`.
pub struct ChartIndex {
    slot: Vec<Option<u32>>,
}

impl ChartIndex {
    /// The index of `chart` over a mesh of `faces` faces.
    pub fn new(chart: &Chart, faces: usize) -> ChartIndex {
        let mut slot = vec![None; faces];
        for (i, &f) in chart.faces.iter().enumerate() {
            slot[f as usize] = Some(i as u32);
        }
        ChartIndex { slot }
    }

    /// The entry of `face` in the chart, if it is charted.
    pub fn entry(&self, face: u32) -> Option<usize> {
        self.slot[face as usize].map(|i| i as usize)
    }
}

/// The closest surface point to `p`, which exists for any mesh with a face.
pub fn project(bvh: &Bvh, mesh: &Mesh, p: Vec3) -> Option<ClosestPoint> {
    bvh.closest_point(mesh, p)
}

/// The UV of a surface point on chart entry `entry`.
pub fn uv_of(chart: &Chart, entry: usize, at: &ClosestPoint) -> DVec2 {
    let [a, b, c] = chart.corner_uv[entry];
    let w = at.barycentric;
    a * w.x + b * w.y + c * w.z
}

/// The UV direction of the 3D direction `d` on chart entry `entry` (face `face`): `d` is
/// projected onto the face's plane and mapped by the face's linear map from 3D to UV. `None`
/// when `d` is (nearly) normal to the face.
pub fn uv_direction(mesh: &Mesh, chart: &Chart, entry: usize, d: Vec3) -> Option<DVec2> {
    let face = chart.faces[entry] as usize;
    let [p0, p1, p2] = mesh.corners(face);
    let (e1, e2) = (p1 - p0, p2 - p0);
    let n = e1.cross(e2);
    let nn = n.length_squared();
    if nn == 0.0 {
        return None;
    }
    let tangent = d - n * (d.dot(n) / nn);
    if tangent.length_squared() < 1e-6 * d.length_squared() {
        return None;
    }
    // tangent = a·e1 + b·e2: solve the 2×2 normal equations.
    let (g11, g12, g22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let (r1, r2) = (tangent.dot(e1), tangent.dot(e2));
    let det = g11 * g22 - g12 * g12;
    let a = (r1 * g22 - r2 * g12) / det;
    let b = (g11 * r2 - g12 * r1) / det;
    let [u0, u1, u2] = chart.corner_uv[entry];
    let out = (u1 - u0) * a + (u2 - u0) * b;
    (out.length() > 0.0).then(|| out.normalize())
}

/// The pattern's first axis for a single unit on chart entry `entry`: model +X projected onto
/// the tangent plane, or +Y where X is nearly normal (hints.md), as a UV unit vector.
pub fn default_axis(mesh: &Mesh, chart: &Chart, entry: usize) -> DVec2 {
    let face = chart.faces[entry] as usize;
    let n = mesh.face_cross(face).normalize_or_zero();
    let d = if n.x.abs() > 0.9 { Vec3::Y } else { Vec3::X };
    uv_direction(mesh, chart, entry, d).unwrap_or(DVec2::X)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::param::{ChartOptions, chart};

    #[test]
    fn uv_directions_follow_a_flat_chart() {
        // A square in the z = 0 plane: its chart is a rigid motion of the plane.
        let mesh = Mesh::new(
            vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(10.0, 0.0, 0.0),
                Vec3::new(10.0, 10.0, 0.0),
                Vec3::new(0.0, 10.0, 0.0),
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        );
        let c = chart(&mesh, &[0, 1], &ChartOptions::DEFAULT).unwrap();
        let x = uv_direction(&mesh, &c, 0, Vec3::X).unwrap();
        let y = uv_direction(&mesh, &c, 0, Vec3::Y).unwrap();
        assert!((x.dot(y)).abs() < 1e-6, "{x} ⟂ {y}");
        // Counter-clockwise seen from +z: X turned by +90° is Y.
        assert!((x.perp() - y).length() < 1e-6, "{x} then {y}");
        assert!(uv_direction(&mesh, &c, 0, Vec3::Z).is_none());
        let bvh = Bvh::new(&mesh);
        let at = project(&bvh, &mesh, Vec3::new(2.0, 7.0, 3.0)).unwrap();
        let index = ChartIndex::new(&c, 2);
        let entry = index.entry(at.face).unwrap();
        let origin = project(&bvh, &mesh, Vec3::ZERO).unwrap();
        let o = uv_of(&c, index.entry(origin.face).unwrap(), &origin);
        let d = uv_of(&c, entry, &at) - o;
        assert!((d - (x * 2.0 + y * 7.0)).length() < 1e-6, "{d}");
    }
}
