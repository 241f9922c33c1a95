//! Holes through a wall: a thin-walled tube made by code and the paper's lamp, cut, welded and
//! checked by our validator and Manifold; each hole adds one to the genus and opens the outer
//! surface by the unit's area.

use crate::common;
use crate::common::tube;

use common::texture::{area2, circle};
use glam::DVec2;
use std::f64::consts::TAU;
use tabby::io::read_path;
use tabby::mesh::bvh::Bvh;
use tabby::mesh::validate::{ValidateOptions, validate};
use tabby::mesh::weld::{WeldOptions, weld};
use tabby::mesh::{Mesh, Vec3, primitives};
use tabby::param::{ChartOptions, chart};
use tabby::texture::hole::{HoleDirection, HoleError, HoleOptions, Holes, cut_holes};
use tabby::texture::{ImprintError, Placed, UvRegion};

fn placed(unit: u32, outer: Vec<DVec2>) -> Placed {
    Placed {
        unit,
        outer,
        holes: vec![],
    }
}

/// The area of the faces of `mesh` that lie on the tube's outer side: centroid at least
/// `r − w/2` from the axis and normal pointing away from it.
fn outer_area(mesh: &Mesh, r: f64, w: f64) -> f64 {
    (0..mesh.triangles.len())
        .filter_map(|f| {
            let c = mesh.corners(f);
            let centroid = (c[0] + c[1] + c[2]) / 3.0;
            let radial = Vec3::new(centroid.x, centroid.y, 0.0);
            let n = mesh.face_cross(f);
            (radial.length() > r - 0.5 * w && n.normalize().dot(radial.normalize()) > 0.9)
                .then(|| 0.5 * n.length())
        })
        .sum()
}

/// Checks the result by our validator (strictly clean, one component of the expected genus)
/// and by the report that `cut_holes` made (every checker passed).
fn assert_clean(holes: &Holes, genus: u32) {
    assert!(holes.report.is_ok(), "{:?}", holes.report.errors());
    assert!(holes.report.checkers.len() >= 2);
    let report = validate(&holes.mesh, &ValidateOptions::DEFAULT);
    assert!(
        report.is_strictly_clean(),
        "{:?} {:?}",
        report.errors(),
        report.warnings()
    );
    assert_eq!(report.component_count, 1);
    assert_eq!(report.components[0].genus, Some(genus));
}

#[test]
fn holes_through_a_thin_walled_tube_open_it_by_the_unit_area() {
    let (r, w, h, n, m) = (20.0, 2.0, 30.0, 128, 15);
    let mesh = tube::tube(r, w, h, n, m);
    let (faces, uvs) = tube::outer_side(&mesh, r, n, m);
    let region = UvRegion {
        faces: &faces,
        corner_uv: &uvs,
    };
    // Three circles of diameter 6 (one across the seam, with its shifted copy) and a square.
    let ring = |c: DVec2| circle(c, 3.0, 64);
    let period = TAU * r;
    let units = vec![
        placed(0, ring(DVec2::new(20.0, 15.0))),
        placed(1, ring(DVec2::new(60.0, 10.0))),
        placed(2, ring(DVec2::new(1.0, 20.0))),
        placed(2, ring(DVec2::new(1.0 + period, 20.0))),
        placed(
            3,
            vec![
                DVec2::new(90.0, 5.0),
                DVec2::new(96.0, 5.0),
                DVec2::new(96.0, 11.0),
                DVec2::new(90.0, 11.0),
            ],
        ),
    ];
    for direction in [HoleDirection::Straight, HoleDirection::Normals] {
        let options = HoleOptions {
            direction,
            ..HoleOptions::DEFAULT
        };
        let holes = cut_holes(&mesh, &region, &units, &options).expect("cut");
        check_tube_holes(&mesh, &holes, direction, (r, w));
    }
}

fn check_tube_holes(mesh: &Mesh, holes: &Holes, direction: HoleDirection, (r, w): (f64, f64)) {
    let ring = |c: DVec2| circle(c, 3.0, 64);
    assert_clean(holes, 1 + 4);
    assert_eq!(holes.genus, [1, 5]);
    assert_eq!(holes.holes.len(), 4);
    let mut named: Vec<Vec<u32>> = holes.holes.iter().map(|h| h.units.clone()).collect();
    named.sort();
    assert_eq!(named, vec![vec![0], vec![1], vec![2], vec![3]]);

    let circle_area = area2(&ring(DVec2::ZERO)) / 2.0;
    let unit_area = 3.0 * circle_area + 36.0;
    for hole in &holes.holes {
        // Along the normals the wall is 2 thick (a little less at the facets' middles); a
        // straight cutter crosses it obliquely away from its axis, by up to 3 / 20 radians.
        let widest = match direction {
            HoleDirection::Normals => 1.001 * w,
            HoleDirection::Straight => 1.02 * w,
        };
        assert!(
            hole.wall_thickness < widest && hole.min_wall_thickness > 0.99 * w,
            "{direction:?}: {hole:?}"
        );
        assert!((hole.depth - hole.wall_thickness - 0.2).abs() < 1e-12);
        let expect = if hole.units == [3] { 36.0 } else { circle_area };
        assert!((hole.area - expect).abs() < 0.01 * expect, "{hole:?}");
    }
    let opened = outer_area(mesh, r, w) - outer_area(&holes.mesh, r, w);
    assert!(
        (opened - unit_area).abs() < 0.05 * unit_area,
        "opened {opened}, units {unit_area}"
    );
    // Nothing changed away from the holes: the volume drops by about area × wall.
    let lost = mesh.signed_volume() - holes.mesh.signed_volume();
    assert!((lost - unit_area * w).abs() < 0.1 * unit_area * w, "{lost}");
}

#[test]
fn overlapping_units_make_one_hole_named_by_both() {
    let (r, w, h, n, m) = (20.0, 2.0, 30.0, 96, 10);
    let mesh = tube::tube(r, w, h, n, m);
    let (faces, uvs) = tube::outer_side(&mesh, r, n, m);
    let region = UvRegion {
        faces: &faces,
        corner_uv: &uvs,
    };
    let units = vec![
        placed(4, circle(DVec2::new(30.0, 15.0), 3.0, 48)),
        placed(5, circle(DVec2::new(34.0, 15.0), 3.0, 48)),
    ];
    let holes = cut_holes(&mesh, &region, &units, &HoleOptions::DEFAULT).expect("cut");
    assert_clean(&holes, 2);
    assert_eq!(holes.holes.len(), 1);
    assert_eq!(holes.holes[0].units, vec![4, 5]);
}

#[test]
fn a_cutter_that_would_reach_the_far_side_is_an_error_naming_its_unit() {
    let (r, w, h, n, m) = (5.0, 1.0, 10.0, 64, 5);
    let mesh = tube::tube(r, w, h, n, m);
    let (faces, uvs) = tube::outer_side(&mesh, r, n, m);
    let region = UvRegion {
        faces: &faces,
        corner_uv: &uvs,
    };
    let units = vec![placed(7, circle(DVec2::new(10.0, 5.0), 1.0, 32))];
    // The far side is 2·4 + 1 = 9 behind the outer surface: a margin of 8.5 reaches it.
    let options = HoleOptions {
        margin: 8.5,
        ..HoleOptions::DEFAULT
    };
    match cut_holes(&mesh, &region, &units, &options) {
        Err(HoleError::FarSurface {
            units, distance, ..
        }) => {
            assert_eq!(units, vec![7]);
            // Straight rays off the axis meet the far side a little sooner.
            assert!(distance > 8.5 && distance < 9.05, "{distance}");
        }
        other => panic!("{other:?}"),
    }
    // With the default margin the same unit cuts cleanly.
    let holes = cut_holes(&mesh, &region, &units, &HoleOptions::DEFAULT).expect("cut");
    assert_clean(&holes, 2);
}

#[test]
fn a_hole_through_a_solid_rod_is_drilled_straight_and_folds_along_normals() {
    // Through a solid cylinder of radius 3 the wall is the whole diameter: pushed in by 6.2
    // along converging normals, the inner cap turns inside out; a straight cutter drills it.
    let rod = primitives::cylinder(3.0, 10.0, 64, 10);
    let (_, faces, uvs) = common::texture::cylinder_side(3.0, 64, 10);
    // `cylinder_side` charts a cylinder of height 1: scale its v to this one's.
    let uvs: Vec<[DVec2; 3]> = uvs
        .iter()
        .map(|q| q.map(|p| DVec2::new(p.x, p.y * 10.0)))
        .collect();
    let region = UvRegion {
        faces: &faces,
        corner_uv: &uvs,
    };
    let units = vec![placed(9, circle(DVec2::new(5.0, 5.0), 1.5, 32))];
    let along_normals = HoleOptions {
        direction: HoleDirection::Normals,
        ..HoleOptions::DEFAULT
    };
    match cut_holes(&rod, &region, &units, &along_normals) {
        Err(HoleError::BadCutter { units, reason }) => {
            assert_eq!(units, vec![9]);
            assert!(!reason.is_empty());
        }
        other => panic!("{other:?}"),
    }
    let holes = cut_holes(&rod, &region, &units, &HoleOptions::DEFAULT).expect("drill");
    assert_clean(&holes, 1);
    let hole = &holes.holes[0];
    assert!((hole.wall_thickness - 6.0).abs() < 0.05, "{hole:?}");
}

#[test]
fn bad_options_and_inputs_are_errors() {
    let mesh = tube::tube(10.0, 1.0, 10.0, 32, 2);
    let (faces, uvs) = tube::outer_side(&mesh, 10.0, 32, 2);
    let region = UvRegion {
        faces: &faces,
        corner_uv: &uvs,
    };
    let units = vec![placed(0, circle(DVec2::new(10.0, 5.0), 1.0, 16))];
    for (name, options) in [
        (
            "margin",
            HoleOptions {
                margin: 0.0,
                ..HoleOptions::DEFAULT
            },
        ),
        (
            "clearance",
            HoleOptions {
                clearance: f64::NAN,
                ..HoleOptions::DEFAULT
            },
        ),
    ] {
        match cut_holes(&mesh, &region, &units, &options) {
            Err(HoleError::BadOption { name: got, .. }) => assert_eq!(got, name),
            other => panic!("{other:?}"),
        }
    }
    let short = UvRegion {
        faces: &faces,
        corner_uv: &uvs[1..],
    };
    assert!(matches!(
        cut_holes(&mesh, &short, &units, &HoleOptions::DEFAULT),
        Err(HoleError::Imprint(ImprintError::RegionLength { .. }))
    ));
    let mut open = mesh.clone();
    open.triangles.pop();
    match cut_holes(&open, &region, &units, &HoleOptions::DEFAULT) {
        Err(HoleError::NotManifold { status }) => assert_eq!(status, "NotManifold"),
        other => panic!("{other:?}"),
    }
    // No units: the mesh comes back whole.
    let holes = cut_holes(&mesh, &region, &[], &HoleOptions::DEFAULT).expect("no units");
    assert!(holes.holes.is_empty());
    assert_eq!(holes.genus, [1, 1]);
    assert!((holes.mesh.signed_volume() - mesh.signed_volume()).abs() < 1e-9);
}

/// The paper's lamp, scaled by 3 (96 mm tall), with three round holes in a small charted patch
/// of its outer wall.
#[test]
fn holes_through_the_paper_lamp() {
    let path = common::paper("lamp.obj");
    if !path.exists() {
        return common::missing("the paper's lamp.obj").unwrap_or(());
    }
    let model = read_path(&path).expect("read lamp");
    let welded = weld(&model.objects[0].mesh, &WeldOptions::DEFAULT).mesh;
    let mesh = welded.transformed(|p| 3.0 * p, false);
    let before = validate(&mesh, &ValidateOptions::DEFAULT);
    assert!(before.is_printable(), "{:?}", before.errors());
    let genus = before.components[0].genus.expect("closed");

    // A point on the lamp's core (radius about 15.5 after scaling) facing +x, between its ribs
    // (which reach out to 21.2): the hole goes through the whole core to the opposite side.
    let b = mesh.bounds();
    let axis = 0.5 * (b.min + b.max);
    let bvh = Bvh::new(&mesh);
    let probe = Vec3::new(axis.x + 16.0, axis.y, b.min.z + 0.6 * (b.max.z - b.min.z));
    let hit = bvh.closest_point(&mesh, probe).expect("closest");
    // The region: the faces whose centroid is within 12 of it, connected to its face.
    let near: Vec<bool> = (0..mesh.triangles.len())
        .map(|f| {
            let c = mesh.corners(f);
            ((c[0] + c[1] + c[2]) / 3.0 - hit.point).length() < 12.0
        })
        .collect();
    let adj = tabby::mesh::adjacency::Adjacency::new(&mesh);
    let mut faces = vec![hit.face];
    let mut seen = vec![false; mesh.triangles.len()];
    seen[hit.face as usize] = true;
    let mut i = 0;
    while i < faces.len() {
        for g in adj.neighbours(faces[i]) {
            if g != u32::MAX && near[g as usize] && !seen[g as usize] {
                seen[g as usize] = true;
                faces.push(g);
            }
        }
        i += 1;
    }
    let c = chart(&mesh, &faces, &ChartOptions::DEFAULT).expect("chart");
    assert_eq!(c.report.flipped_faces, 0);
    // The UV of the probe point, and three circles of diameter 3 around it along the chart's
    // image of the lamp's axis (+z), where the wall's section does not change.
    let k = c.faces.iter().position(|&f| f == hit.face).unwrap();
    let q = c.corner_uv[k];
    let w = hit.barycentric;
    let uv0 = q[0] * w.x + q[1] * w.y + q[2] * w.z;
    // The largest face near the probe (the probe's own may be a sliver) gives the direction.
    let big = (0..c.faces.len())
        .filter(|&i| {
            let p = mesh.corners(c.faces[i] as usize);
            ((p[0] + p[1] + p[2]) / 3.0 - hit.point).length() < 8.0
        })
        .max_by(|&i, &j| {
            let area = |i: usize| mesh.face_cross(c.faces[i] as usize).length();
            area(i).total_cmp(&area(j))
        })
        .unwrap();
    let q = c.corner_uv[big];
    let [a, b3, c3] = mesh.corners(c.faces[big] as usize);
    let (e1, e2) = (b3 - a, c3 - a);
    let gram = [[e1.dot(e1), e1.dot(e2)], [e1.dot(e2), e2.dot(e2)]];
    let rhs = [e1.dot(Vec3::Z), e2.dot(Vec3::Z)];
    let det = gram[0][0] * gram[1][1] - gram[0][1] * gram[1][0];
    let alpha = (rhs[0] * gram[1][1] - rhs[1] * gram[0][1]) / det;
    let beta = (gram[0][0] * rhs[1] - gram[1][0] * rhs[0]) / det;
    let up = (alpha * (q[1] - q[0]) + beta * (q[2] - q[0])).normalize();
    let units: Vec<Placed> = (0..3)
        .map(|i| placed(i, circle(uv0 + 4.0 * (i as f64 - 1.0) * up, 1.5, 48)))
        .collect();
    let region = UvRegion {
        faces: &c.faces,
        corner_uv: &c.corner_uv,
    };
    let holes = cut_holes(&mesh, &region, &units, &HoleOptions::DEFAULT).expect("cut");
    assert_eq!(holes.holes.len(), 3, "{:#?}", holes.holes);
    // Each hole adds a handle; our genus and Manifold's agree.
    assert_eq!(holes.genus, [genus as i64, genus as i64 + 3]);
    assert_clean(&holes, genus + 3);
    let circle_area = area2(&circle(DVec2::ZERO, 1.5, 48)) / 2.0;
    for hole in &holes.holes {
        assert!(
            (hole.area - circle_area).abs() < 0.05 * circle_area,
            "{hole:?}"
        );
        // The lamp is solid far behind this part of its wall: the holes go through it all.
        assert!(hole.min_wall_thickness > 3.0, "{hole:?}");
        assert!((hole.depth - hole.wall_thickness - 0.2).abs() < 1e-12);
    }
    let lost = mesh.signed_volume() - holes.mesh.signed_volume();
    assert!(lost > 0.0);
}
