//! Charts of the shapes whose flattening is known: a plane, a cylinder, a cone, a frustum, a
//! cube, and a hemisphere (not developable: bounded distortion, no folds).

use crate::common;

use glam::DVec2;
use std::f64::consts::TAU;
use tabby::mesh::weld::{WeldOptions, weld};
use tabby::mesh::{Mesh, Vec3, primitives};
use tabby::param::{Chart, ChartOptions, StopReason, TopologyKind, arap, chart, cut, init, region};

/// A flat grid of `n` × `n` squares of side `h` in a tilted plane, with jittered vertices.
fn grid(n: u32, h: f64) -> Mesh {
    let (ex, ey) = (Vec3::new(1.0, 0.0, 1.0).normalize(), Vec3::Y);
    let tilted = |p: Vec3| {
        let (i, j) = (p.x as u32, p.y as u32);
        // A deterministic jitter that keeps every triangle well shaped.
        let (dx, dy) = if i == 0 || j == 0 || i == n || j == n {
            (0.0, 0.0)
        } else {
            (
                0.2 * ((i * 7 + j * 3) as f64).sin(),
                0.2 * ((i * 5 + j * 11) as f64).cos(),
            )
        };
        h * ((p.x + dx) * ex + (p.y + dy) * ey)
    };
    common::flat_grid(n, n, 1.0).transformed(tilted, false)
}

/// Options that let ARAP run to convergence, for regions whose exact flattening is known.
/// ARAP converges linearly, so from a Tutte start this takes more than the default 50 steps.
const EXACT: ChartOptions = ChartOptions {
    max_iterations: 2000,
    tolerance: 1e-13,
    ..ChartOptions::DEFAULT
};

fn all(mesh: &Mesh) -> Vec<u32> {
    (0..mesh.triangles.len() as u32).collect()
}

/// The side faces of a primitive cylinder: normal perpendicular to z.
fn side(mesh: &Mesh) -> Vec<u32> {
    (0..mesh.triangles.len() as u32)
        .filter(|&f| mesh.face_cross(f as usize).normalize().z.abs() < 1e-9)
        .collect()
}

/// Checks that no face folds, that corner UVs are finite, and that every uncut edge has the
/// same UV difference seen from both of its faces (exactly periodic across a seam).
fn check_chart(mesh: &Mesh, chart: &Chart) {
    assert_eq!(chart.report.flipped_faces, 0, "{:#?}", chart.report);
    for q in &chart.corner_uv {
        assert!(q.iter().all(|p| p.is_finite()));
        assert!((q[1] - q[0]).perp_dot(q[2] - q[0]) > 0.0);
    }
    let mut sides: std::collections::HashMap<[u32; 2], Vec<DVec2>> = Default::default();
    for (f, q) in chart.faces.iter().zip(&chart.corner_uv) {
        let t = mesh.triangles[*f as usize];
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let d = if a < b {
                q[(k + 1) % 3] - q[k]
            } else {
                q[k] - q[(k + 1) % 3]
            };
            sides.entry([a.min(b), a.max(b)]).or_default().push(d);
        }
    }
    // Edges cut open have two UV differences; all others, the seam included, have one.
    let seam: std::collections::HashSet<[u32; 2]> = chart.seam_edges.iter().copied().collect();
    let open: std::collections::HashSet<[u32; 2]> = chart
        .cut_edges
        .iter()
        .copied()
        .filter(|e| !seam.contains(e))
        .collect();
    let mut seam_checked = 0;
    for (e, d) in &sides {
        if d.len() == 2 && !open.contains(e) {
            assert!(
                (d[0] - d[1]).length() < 1e-9,
                "edge {e:?}: {} vs {}",
                d[0],
                d[1]
            );
            seam_checked += seam.contains(e) as usize;
        }
    }
    assert_eq!(seam_checked, seam.len());
}

#[test]
fn a_flat_grid_maps_isometrically() {
    let mesh = grid(20, 2.5);
    let c = chart(&mesh, &all(&mesh), &EXACT).expect("chart");
    check_chart(&mesh, &c);
    let r = &c.report;
    assert_eq!(r.topology, TopologyKind::Disk);
    assert!(r.area_error.max < 1e-8, "{r:#?}");
    assert!(r.angle_error_degrees.max < 1e-6, "{r:#?}");
    assert!((r.scale - 1.0).abs() < 1e-9);
    assert!(r.energy < 1e-14);
    assert!(
        r.initial_energy > 1e-4,
        "Tutte on a circle is not isometric"
    );
    assert_ne!(r.stop, StopReason::IterationLimit);
    // With the default options ARAP stops early, already close.
    let quick = chart(&mesh, &all(&mesh), &ChartOptions::DEFAULT).expect("chart");
    assert!(
        quick.report.angle_error_degrees.max < 1e-3,
        "{:#?}",
        quick.report
    );
    // Every pair of vertices is as far apart in UV as in 3D (the plane is flat).
    for a in (0..mesh.positions.len()).step_by(37) {
        for b in (0..mesh.positions.len()).step_by(29) {
            let d3 = mesh.positions[a].distance(mesh.positions[b]);
            let d2 = c.vertex_uv[a].distance(c.vertex_uv[b]);
            assert!(
                (d3 - d2).abs() < 1e-7 * d3.max(1.0),
                "{a}-{b}: {d3} vs {d2}"
            );
        }
    }
}

#[test]
fn a_hemisphere_flattens_with_bounded_distortion() {
    let mesh = primitives::uv_sphere(20.0, 24, 48);
    let region: Vec<u32> = (0..mesh.triangles.len() as u32)
        .filter(|&f| {
            let [a, b, c] = mesh.corners(f as usize);
            (a + b + c).z > 0.0
        })
        .collect();
    let c = chart(&mesh, &region, &ChartOptions::DEFAULT).expect("chart");
    check_chart(&mesh, &c);
    let r = &c.report;
    assert_eq!(r.topology, TopologyKind::Disk);
    assert!(r.energy < r.initial_energy);
    assert!(r.angle_error_degrees.p95 < 20.0, "{r:#?}");
    assert!(r.area_error.p95 < 0.35, "{r:#?}");
    assert!((r.scale - 1.0).abs() < 0.1, "{r:#?}");
    assert!(r.solver_residual < 1e-8, "{r:#?}");
}

/// Recomputes the ARAP energy two ways, and checks that iterations never raise it.
#[test]
fn arap_energy_two_ways_and_monotone() {
    let mesh = primitives::uv_sphere(10.0, 16, 32);
    let faces: Vec<u32> = (0..mesh.triangles.len() as u32)
        .filter(|&f| {
            let [a, b, c] = mesh.corners(f as usize);
            (a + b + c).z > -3.0
        })
        .collect();
    let local = region::Region::new(&mesh, &faces).expect("region");
    let plan = cut::plan(&local, &ChartOptions::DEFAULT).expect("plan");
    let start = init::initial_map(&local, &plan).expect("init");
    let data = arap::Faces::new(&local);
    let r = arap::local_step(&data, &plan.layout, &start.uv, DVec2::ZERO);
    let e1 = arap::energy(&data, &plan.layout, &start.uv, DVec2::ZERO, &r);
    let e2 = arap::energy_by_jacobians(&data, &plan.layout, &start.uv, DVec2::ZERO, &r);
    assert!(e1 > 0.0 && ((e1 - e2) / e1).abs() < 1e-9, "{e1} vs {e2}");
    // Any other rotation gives a higher energy: the local step is optimal.
    let turned: Vec<_> = r
        .iter()
        .map(|m| *m * glam::DMat2::from_angle(0.01))
        .collect();
    assert!(arap::energy(&data, &plan.layout, &start.uv, DVec2::ZERO, &turned) > e1);

    let mut previous = f64::INFINITY;
    for iterations in [0, 1, 2, 5, 10] {
        let options = ChartOptions {
            max_iterations: iterations,
            tolerance: 0.0,
            ..ChartOptions::DEFAULT
        };
        let c = chart(&mesh, &faces, &options).expect("chart");
        assert_eq!(c.report.iterations, iterations);
        assert!(
            c.report.energy <= previous * (1.0 + 1e-12),
            "{iterations}: {}",
            c.report.energy
        );
        previous = c.report.energy;
    }
}

#[test]
fn a_cylinder_side_is_a_seamless_isometric_annulus() {
    let (radius, height) = (15.0, 40.0);
    let mesh = primitives::cylinder(radius, height, 96, 24);
    let region = side(&mesh);
    let c = chart(&mesh, &region, &ChartOptions::DEFAULT).expect("chart");
    check_chart(&mesh, &c);
    let r = &c.report;
    assert_eq!(r.topology, TopologyKind::Annulus);
    let t = c.period.expect("a seamless annulus has a period");
    assert!(
        (t.length() - TAU * radius).abs() < 0.005 * TAU * radius,
        "{t}"
    );
    assert!(r.taper.expect("taper").abs() < 1e-9);
    assert!(r.area_error.max < 1e-6, "{r:#?}");
    assert!(r.angle_error_degrees.max < 1e-4, "{r:#?}");
    assert!(r.cut_edges == 24 && r.cones_cut == 0);
    assert_eq!(c.seam_edges.len(), 24);

    // Every corner of a vertex sits at its home UV plus a whole number of periods.
    for (f, q) in c.faces.iter().zip(&c.corner_uv) {
        for (k, &v) in mesh.triangles[*f as usize].iter().enumerate() {
            let d = q[k] - c.vertex_uv[v as usize];
            assert!(d.length() < 1e-9 || (d - t).length() < 1e-9 || (d + t).length() < 1e-9);
        }
    }

    // UV distances are geodesic distances on the cylinder (to 1%).
    let angle = |p: Vec3| p.y.atan2(p.x);
    let n = mesh.positions.len() - 2; // the two cap centres are not in the region
    for a in (0..n).step_by(41) {
        for b in (0..n).step_by(53) {
            let (p, q) = (mesh.positions[a], mesh.positions[b]);
            let mut dphi = (angle(p) - angle(q)).abs();
            dphi = dphi.min(TAU - dphi);
            let geodesic = ((radius * dphi).powi(2) + (p.z - q.z).powi(2)).sqrt();
            if geodesic < 1.0 {
                continue;
            }
            let d = c.vertex_uv[a] - c.vertex_uv[b];
            let uv = [-1.0, 0.0, 1.0]
                .map(|k| (d + k * t).length())
                .into_iter()
                .fold(f64::INFINITY, f64::min);
            assert!(
                (uv - geodesic).abs() < 0.01 * geodesic,
                "{a}-{b}: {uv} vs {geodesic}"
            );
        }
    }
}

/// A cone frustum around z: radius `r0` at z = 0, `r1` at z = `h`.
fn frustum(r0: f64, r1: f64, h: f64, segments: u32, stacks: u32) -> Mesh {
    let c = primitives::cylinder(1.0, h, segments, stacks);
    c.transformed(
        |p| {
            let r = r0 + (r1 - r0) * p.z / h;
            Vec3::new(p.x * r, p.y * r, p.z)
        },
        false,
    )
}

#[test]
fn a_frustum_is_a_tapered_annulus_unrolled_to_a_sector() {
    let (r0, r1, h) = (20.0, 12.0, 30.0);
    let mesh = frustum(r0, r1, h, 96, 16);
    let region: Vec<u32> = (0..mesh.triangles.len() as u32)
        .filter(|&f| mesh.face_cross(f as usize).normalize().z.abs() < 0.9)
        .collect();
    let c = chart(&mesh, &region, &EXACT).expect("chart");
    check_chart(&mesh, &c);
    let r = &c.report;
    assert_eq!(r.topology, TopologyKind::Annulus);
    assert!(c.period.is_none());
    let slant = (h * h + (r0 - r1).powi(2)).sqrt();
    let sector = TAU * (r0 - r1) / slant;
    let taper = r.taper.expect("taper").abs();
    assert!(
        (taper - sector).abs() < 0.02 * sector,
        "{taper} vs {sector}"
    );
    let rotation = r
        .seam_rotation_degrees
        .expect("rotation")
        .abs()
        .to_radians();
    assert!(
        (rotation - sector).abs() < 0.02 * sector,
        "{rotation} vs {sector}"
    );
    assert!(r.area_error.p95 < 1e-3, "{r:#?}");
    assert!(r.angle_error_degrees.p95 < 0.1, "{r:#?}");
}

#[test]
fn the_paper_cone_has_its_apex_cut() {
    let path = common::paper("cone.obj");
    let model = tabby::io::read_path(&path).expect("cone.obj reads");
    let mut mesh = Mesh::default();
    for o in &model.objects {
        mesh.append(&o.mesh);
    }
    let mesh = weld(&mesh, &WeldOptions::DEFAULT).mesh;
    // The side: every face that does not lie in the base plane.
    let bounds = mesh.bounds();
    let lowest = (0..mesh.triangles.len())
        .map(|f| mesh.face_cross(f).normalize())
        .fold(Vec3::ZERO, |a, n| if n.y < a.y { n } else { a });
    let region: Vec<u32> = (0..mesh.triangles.len() as u32)
        .filter(|&f| mesh.face_cross(f as usize).normalize().dot(lowest) < 0.99)
        .collect();
    assert!(
        !region.is_empty() && region.len() < mesh.triangles.len(),
        "{bounds:?}"
    );
    let c = chart(&mesh, &region, &ChartOptions::DEFAULT).expect("chart");
    check_chart(&mesh, &c);
    let r = &c.report;
    assert_eq!(r.cones_cut, 1, "{r:#?}");
    assert!(r.angle_error_degrees.p95 < 1.0, "{r:#?}");
    assert!(r.area_error.p95 < 0.02, "{r:#?}");
}

#[test]
fn a_cube_is_cut_through_its_corners_and_unfolds_exactly() {
    let mesh = primitives::cube(10.0);
    let c = chart(&mesh, &all(&mesh), &EXACT).expect("chart");
    check_chart(&mesh, &c);
    let r = &c.report;
    assert_eq!(r.topology, TopologyKind::Closed);
    assert_eq!(r.cones_cut, 8);
    assert!(r.angle_error_degrees.max < 1e-4, "{r:#?}");
    assert!(matches!(
        r.stop,
        StopReason::ZeroEnergy | StopReason::Converged
    ));
}

#[test]
fn a_whole_sphere_is_cut_open() {
    let mesh = primitives::uv_sphere(10.0, 12, 24);
    let c = chart(&mesh, &all(&mesh), &ChartOptions::DEFAULT).expect("chart");
    check_chart(&mesh, &c);
    assert_eq!(c.report.topology, TopologyKind::Closed);
    assert!(c.report.cut_edges > 0);
}

#[test]
fn a_plate_with_two_holes_is_cut_to_a_disk_and_stays_isometric() {
    let mesh = grid(16, 1.0);
    let hole = |f: u32, i0: u32, j0: u32| {
        let (i, j) = ((f / 2) % 16, (f / 2) / 16);
        (i0..i0 + 3).contains(&i) && (j0..j0 + 3).contains(&j)
    };
    let region: Vec<u32> = (0..mesh.triangles.len() as u32)
        .filter(|&f| !hole(f, 3, 3) && !hole(f, 9, 8))
        .collect();
    let c = chart(&mesh, &region, &EXACT).expect("chart");
    check_chart(&mesh, &c);
    assert_eq!(
        c.report.topology,
        TopologyKind::MultiplyConnected { loops: 3 }
    );
    assert!(c.report.angle_error_degrees.max < 1e-2, "{:#?}", c.report);
    assert!(c.report.area_error.max < 1e-4, "{:#?}", c.report);
    assert!(c.report.cut_edges > 0);
}

#[test]
fn a_torus_with_three_holes_is_cut_to_one_disk() {
    // Three boundary loops and a handle (χ = −3): cut along what a spanning tree of its faces
    // leaves, the loops joined and the handle opened.
    let (n, m) = (48, 24);
    let mesh = common::torus(30.0, 10.0, n, m);
    let hole = |f: u32| {
        let (i, j) = (f / 2 / m, f / 2 % m);
        [0, 16, 32].iter().any(|&h| (h..h + 2).contains(&i)) && (3..5).contains(&j)
    };
    let region: Vec<u32> = (0..mesh.triangles.len() as u32)
        .filter(|&f| !hole(f))
        .collect();
    let c = chart(&mesh, &region, &ChartOptions::DEFAULT).expect("chart");
    check_chart(&mesh, &c);
    assert_eq!(
        c.report.topology,
        TopologyKind::Handles { loops: 3, genus: 1 }
    );
    assert!(c.report.cut_edges > 0);
    assert!(c.report.area_error.median < 0.2, "{:#?}", c.report);
}

#[test]
fn a_whole_torus_is_cut_to_one_disk() {
    let mesh = common::torus(3.0, 1.0, 24, 12);
    let c = chart(&mesh, &all(&mesh), &ChartOptions::DEFAULT).expect("chart");
    check_chart(&mesh, &c);
    assert_eq!(
        c.report.topology,
        TopologyKind::Handles { loops: 0, genus: 1 }
    );
}

#[test]
fn a_grid_with_a_zero_area_sliver_still_charts() {
    let mut mesh = grid(6, 1.0);
    // A degenerate triangle along the bottom border: vertices 0, 1 and 2 are collinear. It
    // shares the edges 0-1 and 1-2 with the grid, so vertex 1 becomes interior.
    mesh.triangles.push([1, 0, 2]);
    let c = chart(&mesh, &all(&mesh), &ChartOptions::DEFAULT).expect("chart");
    assert_eq!(c.report.slivers, 1, "{:#?}", c.report);
    assert_eq!(c.report.flipped_faces, 0);
    assert!(c.corner_uv.iter().flatten().all(|p| p.is_finite()));
    assert!(c.report.angle_error_degrees.max < 1e-4, "{:#?}", c.report);
}

#[test]
fn a_vertex_where_two_fans_meet_is_opened_there() {
    // Two squares that meet only at vertex 0, joined far from it by a bridge of three
    // triangles, so that the region is edge-connected but vertex 0 has two fans.
    let mesh = Mesh::new(
        vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(-1.0, 0.0, 0.0),
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(0.0, -1.0, 0.0),
            Vec3::new(2.0, -1.0, 1.0),
        ],
        vec![
            [0, 1, 2],
            [0, 2, 3],
            [0, 4, 5],
            [0, 5, 6],
            [2, 1, 7],
            [7, 1, 6],
            [6, 5, 7],
        ],
    );
    let faces: Vec<u32> = (0..mesh.triangles.len() as u32).collect();
    let chart = chart(&mesh, &faces, &ChartOptions::DEFAULT).expect("the region is charted");
    assert_eq!(chart.faces.len(), faces.len());
    // Vertex 0 has one place in the chart per fan: faces 0 and 2 lie in different fans.
    let uv_of_vertex_0 = |f: usize| {
        let k = mesh.triangles[f].iter().position(|&v| v == 0).unwrap();
        chart.corner_uv[f][k]
    };
    assert!(
        uv_of_vertex_0(0).distance(uv_of_vertex_0(2)) > 0.1,
        "{} vs {}",
        uv_of_vertex_0(0),
        uv_of_vertex_0(2)
    );
    assert_eq!(uv_of_vertex_0(0), uv_of_vertex_0(1));
    assert!(chart.corner_uv.iter().flatten().all(|q| q.is_finite()));
}
