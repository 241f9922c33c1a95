//! Bumps and embosses on imprinted meshes: closed, manifold, oriented, free of
//! self-intersections, and with the volume change the patch area and depth predict.

use crate::common;

use common::texture::{area2, assert_solid, circle, cylinder_side, plane_region, unit};
use glam::DVec2;
use std::f64::consts::TAU;
use tabby::mesh::{Mesh, primitives};
use tabby::texture::{
    ExtrudeError, ExtrudeOptions, Imprint, ImprintOptions, Placed, UvRegion, VertexOrigin, extrude,
    imprint,
};

/// The cube's top face (z = 1) with UV = (x, y), imprinted with `units`.
fn cube_top(units: &[Placed]) -> Imprint {
    let cube = primitives::cube(1.0);
    let (faces, uvs) = plane_region(&cube, 1.0);
    let region = UvRegion {
        faces: &faces,
        corner_uv: &uvs,
    };
    imprint(&cube, &region, units, &ImprintOptions::DEFAULT).unwrap()
}

#[test]
fn a_bump_and_an_emboss_on_a_cube_face_change_the_volume_by_area_times_depth() {
    let ring = circle(DVec2::new(0.5, 0.45), 0.3, 48);
    let sq = vec![
        DVec2::new(0.05, 0.05),
        DVec2::new(0.2, 0.05),
        DVec2::new(0.2, 0.2),
        DVec2::new(0.05, 0.2),
    ];
    let area = (area2(&ring) + area2(&sq)) / 2.0;
    let im = cube_top(&[unit(ring), unit(sq)]);
    for depth in [0.2, -0.2, 0.01] {
        let out = extrude(&im, &ExtrudeOptions { depth }).unwrap();
        assert_solid(&out);
        let dv = out.signed_volume() - 1.0;
        assert!(
            (dv - area * depth).abs() < 1e-9,
            "depth {depth}: {dv} vs {}",
            area * depth
        );
    }
}

/// A bump cut at the region's border: its wall there rises from the border edge. (An emboss
/// at a border whose neighbour continues along the wall direction would put its wall on the
/// neighbouring face; that case needs the border clamped, see the module docs.)
#[test]
fn a_bump_across_the_region_border_stays_closed() {
    let sq = vec![
        DVec2::new(0.7, 0.3),
        DVec2::new(1.3, 0.3),
        DVec2::new(1.3, 0.6),
        DVec2::new(0.7, 0.6),
    ];
    let im = cube_top(&[unit(sq)]);
    {
        let depth = 0.1;
        let out = extrude(&im, &ExtrudeOptions { depth }).unwrap();
        assert_solid(&out);
        assert!((out.signed_volume() - 1.0 - 0.3 * 0.3 * depth).abs() < 1e-9);
    }
}

#[test]
fn bumps_and_embosses_on_a_cylinder_side_across_its_seam_stay_closed() {
    let r = 1.0;
    let (mesh, faces, uvs) = cylinder_side(r, 64, 8);
    let region = UvRegion {
        faces: &faces,
        corner_uv: &uvs,
    };
    let mut units = Vec::new();
    for i in 0..6 {
        let c = DVec2::new(TAU * r * i as f64 / 6.0 + 0.05, 0.5);
        units.push(unit(circle(c, 0.3, 40)));
    }
    // The unit at u ≈ 0 crosses the seam: its copy at u + T.
    units.push(unit(circle(DVec2::new(TAU * r + 0.05, 0.5), 0.3, 40)));
    let im = imprint(&mesh, &region, &units, &ImprintOptions::DEFAULT).unwrap();
    assert_eq!(im.boundary_loops.len(), 6);
    let area: f64 = 6.0 * area2(&circle(DVec2::ZERO, 0.3, 40)) / 2.0;
    let v0 = mesh.signed_volume();
    for depth in [0.05, -0.05] {
        let out = extrude(&im, &ExtrudeOptions { depth }).unwrap();
        assert_solid(&out);
        let dv = out.signed_volume() - v0;
        assert!(
            (dv - area * depth).abs() < 0.03 * area * depth.abs(),
            "{dv} vs {}",
            area * depth
        );
    }
}

#[test]
fn error_non_finite_depth() {
    let im = cube_top(&[unit(circle(DVec2::splat(0.5), 0.2, 12))]);
    let e = extrude(&im, &ExtrudeOptions { depth: f64::NAN }).unwrap_err();
    assert!(matches!(e, ExtrudeError::NonFiniteDepth { .. }));
}

#[test]
fn error_no_normal() {
    // A two-sided sheet: one triangle and its reverse, both in the region, so the normals at
    // every vertex cancel.
    let sheet = Mesh::new(
        vec![
            glam::DVec3::new(0.0, 0.0, 0.0),
            glam::DVec3::new(1.0, 0.0, 0.0),
            glam::DVec3::new(0.0, 1.0, 0.0),
        ],
        vec![[0, 1, 2], [0, 2, 1]],
    );
    let uv = [DVec2::ZERO, DVec2::X, DVec2::Y];
    let im = Imprint {
        mesh: sheet,
        inside: vec![true, false],
        level: vec![1, 0],
        in_region: vec![true, true],
        face_origin: vec![0, 1],
        face_uv: vec![Some(uv), Some(uv)],
        vertex_origin: (0..3).map(VertexOrigin::Vertex).collect(),
        boundary_loops: vec![vec![0, 1, 2]],
    };
    let e = extrude(&im, &ExtrudeOptions { depth: 0.1 }).unwrap_err();
    assert_eq!(e, ExtrudeError::NoNormal { vertex: 0 });
}
