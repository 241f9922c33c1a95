//! The imprint on closed meshes: watertight, exact areas on flat faces, exact positions outside,
//! merging, degenerate placements, region borders, annulus seams, random placements.

use crate::common;

use common::texture::{
    area2, assert_vertex_manifold_solid, circle, cylinder_side, plane_region, unit,
};
use glam::DVec2;
use proptest::prelude::*;
use std::f64::consts::TAU;
use tabby::mesh::validate::{ValidateOptions, validate};
use tabby::mesh::{Mesh, Vec3, primitives};
use tabby::texture::{Imprint, ImprintError, ImprintOptions, Placed, UvRegion, imprint};

/// A closed unit box whose six faces are `n × n` grids of squares, vertices shared.
fn grid_box(n: u32) -> Mesh {
    primitives::grid_box(n, Vec3::ONE)
}

fn inside_area(im: &Imprint) -> f64 {
    (0..im.mesh.triangles.len())
        .filter(|&f| im.inside[f])
        .map(|f| 0.5 * im.mesh.face_cross(f).length())
        .sum()
}

fn run(mesh: &Mesh, faces: &[u32], uvs: &[[DVec2; 3]], units: &[Placed]) -> Imprint {
    let region = UvRegion {
        faces,
        corner_uv: uvs,
    };
    imprint(mesh, &region, units, &ImprintOptions::DEFAULT).expect("imprint")
}

/// Faces outside the region are copied unless a cut edge forces a split, and all input
/// vertices keep their positions bit for bit.
fn assert_outside_exact(input: &Mesh, im: &Imprint) {
    assert_eq!(
        &im.mesh.positions[..input.positions.len()],
        &input.positions[..]
    );
    for (f, &o) in im.face_origin.iter().enumerate() {
        if !im.in_region[f] && im.mesh.triangles[f] == input.triangles[o as usize] {
            continue;
        }
        // A split face: its vertices lie on its input face's plane.
        let [a, b, c] = input.corners(o as usize);
        let n = (b - a).cross(c - a).normalize();
        for v in im.mesh.triangles[f] {
            let d = (im.mesh.positions[v as usize] - a).dot(n);
            assert!(d.abs() < 1e-12, "face {f} leaves its input plane by {d}");
        }
    }
}

#[test]
fn a_circle_on_a_cube_face_is_watertight_with_the_exact_area() {
    let cube = primitives::cube(1.0);
    let (faces, uvs) = plane_region(&cube, 1.0);
    let ring = circle(DVec2::new(0.45, 0.5), 0.3, 64);
    let im = run(&cube, &faces, &uvs, &[unit(ring.clone())]);
    assert_vertex_manifold_solid(&im.mesh);
    assert!((inside_area(&im) - area2(&ring) / 2.0).abs() < 1e-9);
    assert!((im.mesh.area() - 6.0).abs() < 1e-9);
    assert_outside_exact(&cube, &im);
    assert_eq!(im.boundary_loops.len(), 1);
    assert_eq!(
        im.boundary_loops[0].len(),
        64 + 2,
        "64 vertices plus 2 diagonal crossings"
    );
}

#[test]
fn a_circle_on_a_grid_face_is_watertight_with_the_exact_area() {
    let mesh = grid_box(8);
    let (faces, uvs) = plane_region(&mesh, 1.0);
    let ring = circle(DVec2::new(0.51, 0.47), 0.33, 100);
    let im = run(&mesh, &faces, &uvs, &[unit(ring.clone())]);
    assert_vertex_manifold_solid(&im.mesh);
    assert!((inside_area(&im) - area2(&ring) / 2.0).abs() < 1e-9);
    assert_outside_exact(&mesh, &im);
    // Wholly inside faces were found by the flood fill.
    let whole = (0..im.mesh.triangles.len())
        .filter(|&f| {
            im.inside[f] && im.mesh.triangles[f] == mesh.triangles[im.face_origin[f] as usize]
        })
        .count();
    assert!(whole > 10, "{whole} untouched faces inside");
}

#[test]
fn overlapping_units_merge_into_one_patch() {
    let mesh = grid_box(6);
    let (faces, uvs) = plane_region(&mesh, 1.0);
    let a = circle(DVec2::new(0.4, 0.5), 0.2, 48);
    let b = circle(DVec2::new(0.6, 0.5), 0.2, 48);
    let im = run(&mesh, &faces, &uvs, &[unit(a.clone()), unit(b.clone())]);
    assert_vertex_manifold_solid(&im.mesh);
    assert_eq!(im.boundary_loops.len(), 1);
    // Union area by inclusion–exclusion of the polygons, computed independently on a fine
    // raster of the two (exact) polygon membership tests.
    let single = area2(&a) / 2.0;
    let area = inside_area(&im);
    assert!(
        area > single * 1.2 && area < single * 2.0,
        "{area} vs {single}"
    );
    let lens = tabby_lens_area(&a, &b);
    assert!(
        (area - (2.0 * single - lens)).abs() < 2e-4,
        "{area} {single} {lens}"
    );
}

/// The overlap area of two polygons by sampling on a fine grid.
fn tabby_lens_area(a: &[DVec2], b: &[DVec2]) -> f64 {
    let inside = |ring: &[DVec2], p: DVec2| {
        let mut c = false;
        for i in 0..ring.len() {
            let (u, v) = (ring[i], ring[(i + 1) % ring.len()]);
            if (u.y > p.y) != (v.y > p.y) && p.x < u.x + (p.y - u.y) / (v.y - u.y) * (v.x - u.x) {
                c = !c;
            }
        }
        c
    };
    let n = 1000;
    let h = 1.0 / n as f64;
    let mut count = 0;
    for i in 0..n {
        for j in 0..n {
            let p = DVec2::new((i as f64 + 0.5) * h, (j as f64 + 0.5) * h);
            if inside(a, p) && inside(b, p) {
                count += 1;
            }
        }
    }
    count as f64 * h * h
}

#[test]
fn polygon_vertices_on_mesh_vertices_and_edges_stay_watertight() {
    let mesh = grid_box(8);
    let (faces, uvs) = plane_region(&mesh, 1.0);
    let g = |i: f64, j: f64| DVec2::new(i / 8.0, j / 8.0);
    // A square along grid lines (every edge on mesh edges, corners on vertices), a diamond with
    // corners on edge midpoints, and a triangle through a diagonal.
    let units = [
        unit(vec![g(1.0, 1.0), g(3.0, 1.0), g(3.0, 3.0), g(1.0, 3.0)]),
        unit(vec![g(6.0, 4.5), g(6.5, 5.0), g(6.0, 5.5), g(5.5, 5.0)]),
        unit(vec![g(1.0, 5.0), g(3.0, 7.0), g(1.0, 7.0)]),
        unit(vec![g(4.0, 0.5), g(5.0, 1.5), g(4.0, 2.0)]),
    ];
    let im = run(&mesh, &faces, &uvs, &units);
    assert_vertex_manifold_solid(&im.mesh);
    let expected: f64 = units.iter().map(|u| area2(&u.outer) / 2.0).sum();
    assert!(
        (inside_area(&im) - expected).abs() < 1e-9,
        "{} vs {expected}",
        inside_area(&im)
    );
    assert_eq!(im.boundary_loops.len(), 4);
    assert_outside_exact(&mesh, &im);
}

#[test]
fn a_vertex_a_hair_off_a_mesh_vertex_or_edge_snaps() {
    let mesh = grid_box(4);
    let (faces, uvs) = plane_region(&mesh, 1.0);
    let d = 1e-13;
    let ring = vec![
        DVec2::new(0.25 + d, 0.25 - d),
        DVec2::new(0.75, 0.25 + d),
        DVec2::new(0.5 - d, 0.75),
    ];
    let im = run(&mesh, &faces, &uvs, &[unit(ring.clone())]);
    assert_vertex_manifold_solid(&im.mesh);
    assert!((inside_area(&im) - area2(&ring) / 2.0).abs() < 1e-9);
}

#[test]
fn a_unit_with_a_hole_leaves_the_hole_outside() {
    let mesh = grid_box(5);
    let (faces, uvs) = plane_region(&mesh, 1.0);
    let outer = circle(DVec2::splat(0.5), 0.35, 60);
    let hole = circle(DVec2::splat(0.5), 0.15, 30);
    let p = Placed {
        unit: 0,
        outer: outer.clone(),
        holes: vec![hole.clone()],
    };
    let im = run(&mesh, &faces, &uvs, &[p]);
    assert_vertex_manifold_solid(&im.mesh);
    let expected = (area2(&outer) - area2(&hole)) / 2.0;
    assert!((inside_area(&im) - expected).abs() < 1e-9);
    assert_eq!(im.boundary_loops.len(), 2);
}

#[test]
fn a_unit_crossing_the_region_border_is_cut_there() {
    let mesh = grid_box(4);
    let (faces, uvs) = plane_region(&mesh, 1.0);
    // Half of this square hangs over the edge x = 1 of the top face.
    let sq = vec![
        DVec2::new(0.8, 0.3),
        DVec2::new(1.2, 0.3),
        DVec2::new(1.2, 0.6),
        DVec2::new(0.8, 0.6),
    ];
    let im = run(&mesh, &faces, &uvs, &[unit(sq)]);
    assert_vertex_manifold_solid(&im.mesh);
    assert!((inside_area(&im) - 0.2 * 0.3).abs() < 1e-9);
    assert!((im.mesh.area() - 6.0).abs() < 1e-9);
    assert!(im.inside.iter().zip(&im.in_region).all(|(i, r)| !i || *r));
    assert_outside_exact(&mesh, &im);
    assert_eq!(im.boundary_loops.len(), 1);
}

#[test]
fn a_unit_larger_than_the_region_covers_it_all() {
    let cube = primitives::cube(1.0);
    let (faces, uvs) = plane_region(&cube, 1.0);
    let big = circle(DVec2::splat(0.5), 5.0, 16);
    let im = run(&cube, &faces, &uvs, &[unit(big)]);
    assert_vertex_manifold_solid(&im.mesh);
    assert!((inside_area(&im) - 1.0).abs() < 1e-12);
    assert_eq!(im.mesh, cube);
}

#[test]
fn a_unit_across_an_annulus_seam_agrees_from_both_sides() {
    let r = 1.0;
    let (mesh, faces, uvs) = cylinder_side(r, 48, 6);
    let period = TAU * r;
    // A circle centred on the seam, placed at u = 0 and at u = T.
    let ring = circle(DVec2::new(0.0, 0.5), 0.25, 40);
    let shifted: Vec<DVec2> = ring.iter().map(|p| *p + DVec2::new(period, 0.0)).collect();
    let im = run(&mesh, &faces, &uvs, &[unit(ring.clone()), unit(shifted)]);
    assert_vertex_manifold_solid(&im.mesh);
    assert_eq!(im.boundary_loops.len(), 1, "one loop across the seam");
    // The same unit away from the seam has the same area on the surface.
    let away: Vec<DVec2> = ring
        .iter()
        .map(|p| *p + DVec2::new(period / 2.0, 0.0))
        .collect();
    let im2 = run(&mesh, &faces, &uvs, &[unit(away)]);
    let (a1, a2) = (inside_area(&im), inside_area(&im2));
    assert!((a1 - a2).abs() < 1e-3 * a2, "{a1} vs {a2}");
    assert!((a2 - area2(&ring) / 2.0).abs() < 0.01 * a2);
}

#[test]
fn a_unit_across_a_seam_without_its_copy_is_an_error() {
    let (mesh, faces, uvs) = cylinder_side(1.0, 32, 4);
    let ring = circle(DVec2::new(0.0, 0.5), 0.2, 40);
    let region = UvRegion {
        faces: &faces,
        corner_uv: &uvs,
    };
    let e = imprint(&mesh, &region, &[unit(ring)], &ImprintOptions::DEFAULT).unwrap_err();
    assert!(matches!(e, ImprintError::SeamMismatch { .. }), "{e}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn random_placements_stay_watertight(
        units in prop::collection::vec(
            (0.0..1.0f64, 0.0..1.0f64, 0.02..0.3f64, 3usize..24, 0.0..1.0f64),
            1..8,
        ),
        n in 2u32..7,
    ) {
        let mesh = grid_box(n);
        let (faces, uvs) = plane_region(&mesh, 1.0);
        let placed: Vec<Placed> = units
            .iter()
            .map(|&(x, y, r, k, phase)| {
                // Snap some centres to the grid to hit vertices and edges.
                let snap = |v: f64| if phase < 0.3 { (v * n as f64).round() / n as f64 } else { v };
                let c = DVec2::new(snap(x), snap(y));
                unit((0..k).map(|i| c + r * DVec2::from_angle(TAU * (i as f64 + phase) / k as f64)).collect())
            })
            .collect();
        let im = run(&mesh, &faces, &uvs, &placed);
        let report = validate(&im.mesh, &ValidateOptions::DEFAULT);
        prop_assert!(report.is_printable(), "{:?}", report.errors());
        prop_assert_eq!(report.self_intersections.as_ref().map(|f| f.count), Some(0));
        prop_assert!((im.mesh.area() - 6.0).abs() < 1e-9);
        let a = inside_area(&im);
        prop_assert!(a > 0.0 && a <= 1.0 + 1e-9);
    }
}

// --- one test per error variant ---

fn cube_region() -> (Mesh, Vec<u32>, Vec<[DVec2; 3]>) {
    let cube = primitives::cube(1.0);
    let (f, u) = plane_region(&cube, 1.0);
    (cube, f, u)
}

fn err(mesh: &Mesh, faces: &[u32], uvs: &[[DVec2; 3]], units: &[Placed]) -> ImprintError {
    let region = UvRegion {
        faces,
        corner_uv: uvs,
    };
    imprint(mesh, &region, units, &ImprintOptions::DEFAULT).unwrap_err()
}

fn small() -> Placed {
    unit(circle(DVec2::splat(0.5), 0.2, 8))
}

#[test]
fn error_region_length() {
    let (m, f, u) = cube_region();
    assert_eq!(
        err(&m, &f, &u[..1], &[]),
        ImprintError::RegionLength { faces: 2, uvs: 1 }
    );
}

#[test]
fn error_face_out_of_range() {
    let (m, _, u) = cube_region();
    let e = err(&m, &[2, 99], &u, &[]);
    assert_eq!(
        e,
        ImprintError::FaceOutOfRange {
            index: 1,
            face: 99,
            count: 12
        }
    );
}

#[test]
fn error_duplicate_face() {
    let (m, f, u) = cube_region();
    let e = err(&m, &[f[0], f[0]], &u, &[]);
    assert_eq!(
        e,
        ImprintError::DuplicateFace {
            face: f[0],
            first: 0,
            second: 1
        }
    );
}

#[test]
fn error_non_finite_uv() {
    let (m, f, mut u) = cube_region();
    u[1][2].y = f64::NAN;
    assert_eq!(
        err(&m, &f, &u, &[]),
        ImprintError::NonFiniteUv { face: f[1] }
    );
}

#[test]
fn error_inverted_uv() {
    let (m, f, mut u) = cube_region();
    for t in &mut u {
        for p in t.iter_mut() {
            p.x = -p.x;
        }
    }
    let p = unit(circle(DVec2::new(-0.5, 0.5), 0.2, 8));
    assert!(matches!(
        err(&m, &f, &u, &[p]),
        ImprintError::InvertedUv { .. }
    ));
}

#[test]
fn error_non_finite_polygon() {
    let (m, f, u) = cube_region();
    let mut p = small();
    p.outer[3].x = f64::INFINITY;
    let e = err(&m, &f, &u, &[small(), p]);
    assert_eq!(
        e,
        ImprintError::NonFinitePolygon {
            unit: 1,
            ring: 0,
            vertex: 3
        }
    );
}

#[test]
fn error_degenerate_polygon() {
    let (m, f, u) = cube_region();
    let mut p = small();
    p.holes.push(vec![DVec2::ZERO, DVec2::ONE, DVec2::ZERO]);
    assert_eq!(
        err(&m, &f, &u, &[p]),
        ImprintError::DegeneratePolygon { unit: 0, ring: 1 }
    );
}

#[test]
fn error_uv_out_of_range() {
    let (m, f, mut u) = cube_region();
    for t in &mut u {
        for p in t.iter_mut() {
            *p *= 1e200;
        }
    }
    let p = unit(circle(DVec2::splat(0.5e200), 0.2e200, 8));
    assert!(matches!(
        err(&m, &f, &u, &[p]),
        ImprintError::UvOutOfRange { .. }
    ));
}

#[test]
fn error_coincident_points() {
    // Two units that touch at one interior point, closer than the union can separate: the
    // union keeps both rings through the same point in one face.
    let (m, f, u) = cube_region();
    let a = vec![
        DVec2::new(0.2, 0.2),
        DVec2::new(0.3, 0.2),
        DVec2::new(0.3, 0.3),
    ];
    let b = vec![
        DVec2::new(0.3, 0.3),
        DVec2::new(0.4, 0.3),
        DVec2::new(0.4, 0.4),
    ];
    let region = UvRegion {
        faces: &f,
        corner_uv: &u,
    };
    // Touching units merge into one ring through a pinch point; the imprint either
    // triangulates it or reports the coincidence, never panics or cracks.
    match imprint(&m, &region, &[unit(a), unit(b)], &ImprintOptions::DEFAULT) {
        Ok(im) => assert_vertex_manifold_solid(&im.mesh),
        Err(e) => assert!(matches!(e, ImprintError::CoincidentPoints { .. }), "{e}"),
    }
}
