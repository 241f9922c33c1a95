//! Validation of clean primitives and of meshes broken on purpose, one defect each.

use std::collections::HashMap;
use tabby::mesh::validate::changed::changed_faces;
use tabby::mesh::validate::{ValidateOptions, ValidationReport, validate, validate_changed};
use tabby::mesh::{Mesh, Vec3, primitives};

fn check(mesh: &Mesh) -> ValidationReport {
    mesh.sanity_check();
    validate(mesh, &ValidateOptions::DEFAULT)
}

/// Merges vertices at exactly the same position, as the welder would.
fn merge_exact(mesh: &Mesh) -> Mesh {
    let mut index: HashMap<[u64; 3], u32> = HashMap::new();
    let mut positions = Vec::new();
    let remap: Vec<u32> = mesh
        .positions
        .iter()
        .map(|p| {
            // Adding 0 turns -0 into +0, which compare equal but differ in bits.
            *index
                .entry(p.to_array().map(|x| (x + 0.0).to_bits()))
                .or_insert_with(|| {
                    positions.push(*p);
                    positions.len() as u32 - 1
                })
        })
        .collect();
    let triangles = mesh
        .triangles
        .iter()
        .map(|t| t.map(|v| remap[v as usize]))
        .collect();
    Mesh::new(positions, triangles)
}

/// Two unit cubes, the second moved by `offset`, welded where they touch.
fn two_cubes(offset: Vec3) -> Mesh {
    let mut mesh = primitives::cube(1.0);
    mesh.append(&primitives::cube(1.0).transformed(|p| p + offset, false));
    merge_exact(&mesh)
}

/// A torus around the z axis, wound outward.
fn torus(major: f64, minor: f64, around: u32, across: u32) -> Mesh {
    let mut positions = Vec::new();
    for i in 0..around {
        let u = std::f64::consts::TAU * i as f64 / around as f64;
        for j in 0..across {
            let v = std::f64::consts::TAU * j as f64 / across as f64;
            let r = major + minor * v.cos();
            positions.push(Vec3::new(r * u.cos(), r * u.sin(), minor * v.sin()));
        }
    }
    let at = |i: u32, j: u32| (i % around) * across + j % across;
    let mut triangles = Vec::new();
    for i in 0..around {
        for j in 0..across {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    Mesh::new(positions, triangles)
}

fn assert_clean(report: &ValidationReport) {
    assert!(report.is_printable(), "{:?}", report.errors());
    assert!(report.is_strictly_clean(), "{:?}", report.warnings());
    assert_eq!(report.self_intersections.as_ref().map(|f| f.count), Some(0));
}

#[test]
fn primitives_are_clean_genus_zero_solids() {
    for mesh in [
        primitives::cube(2.0),
        primitives::uv_sphere(1.0, 24, 48),
        primitives::cylinder(1.0, 2.0, 32, 3),
    ] {
        let report = check(&mesh);
        assert_clean(&report);
        assert_eq!(report.component_count, 1);
        let c = &report.components[0];
        assert_eq!(c.genus, Some(0));
        assert_eq!(c.euler_characteristic, 2);
        assert!(c.closed && c.manifold && c.oriented);
        assert!((report.volume - mesh.signed_volume()).abs() < 1e-9 * mesh.signed_volume());
        assert_eq!(2 * report.edges, 3 * report.triangles);
    }
}

#[test]
fn torus_has_genus_one() {
    let mesh = torus(3.0, 1.0, 40, 16);
    let report = check(&mesh);
    assert_clean(&report);
    assert_eq!(report.components[0].euler_characteristic, 0);
    assert_eq!(report.components[0].genus, Some(1));
    let exact = 2.0 * std::f64::consts::PI.powi(2) * 3.0;
    assert!((report.volume - exact).abs() / exact < 0.05);
}

#[test]
fn removing_a_triangle_opens_the_mesh() {
    let mut mesh = primitives::cube(1.0);
    let [a, b, c] = mesh.triangles.remove(5);
    let report = check(&mesh);
    assert!(!report.is_printable());
    assert_eq!(report.boundary_edges.count, 3);
    let mut want = vec![
        [a.min(b), a.max(b)],
        [b.min(c), b.max(c)],
        [a.min(c), a.max(c)],
    ];
    want.sort();
    assert_eq!(report.boundary_edges.first, want);
    assert!(!report.components[0].closed);
    assert_eq!(report.components[0].genus, None);
    assert!(report.non_manifold_edges.is_empty() && report.inconsistent_edges.is_empty());
}

#[test]
fn flipping_a_triangle_makes_its_edges_inconsistent() {
    let mut mesh = primitives::cube(1.0);
    mesh.triangles[7].swap(0, 1);
    let report = check(&mesh);
    assert!(!report.is_printable());
    assert_eq!(report.inconsistent_edges.count, 3);
    assert!(report.boundary_edges.is_empty());
    assert!(!report.components[0].oriented);
    assert_eq!(report.components[0].genus, None);
}

#[test]
fn an_inverted_mesh_has_negative_volume() {
    let mesh = primitives::uv_sphere(1.0, 8, 16).transformed(|p| p, true);
    let report = check(&mesh);
    assert!(!report.is_printable());
    assert!(report.volume < 0.0);
    assert_eq!(report.inverted_components.first, [0]);
    assert!(report.inconsistent_edges.is_empty() && report.boundary_edges.is_empty());
    assert_eq!(report.errors().len(), 1);
}

#[test]
fn two_cubes_sharing_an_edge_are_not_edge_manifold() {
    let mesh = two_cubes(Vec3::new(1.0, 1.0, 0.0));
    assert_eq!(mesh.positions.len(), 14);
    let report = check(&mesh);
    assert!(!report.is_printable());
    assert_eq!(report.non_manifold_edges.count, 1);
    let [lo, hi] = report.non_manifold_edges.first[0];
    let ends = [mesh.positions[lo as usize], mesh.positions[hi as usize]];
    assert!(ends.contains(&Vec3::new(1.0, 1.0, 0.0)) && ends.contains(&Vec3::new(1.0, 1.0, 1.0)));
    // The ends of the shared edge each have two fans.
    assert_eq!(report.non_manifold_vertices.first, [lo, hi]);
    assert_eq!(report.component_count, 1);
    assert!(!report.components[0].manifold);
    assert_eq!(report.components[0].genus, None);
    // Touching along an edge they share is not an intersection.
    assert_eq!(report.self_intersections.as_ref().map(|f| f.count), Some(0));
}

#[test]
fn two_cubes_sharing_a_vertex_are_printable_with_a_warning() {
    let mesh = two_cubes(Vec3::ONE);
    assert_eq!(mesh.positions.len(), 15);
    let report = check(&mesh);
    assert!(report.is_printable(), "{:?}", report.errors());
    assert!(!report.is_strictly_clean());
    assert_eq!(report.non_manifold_vertices.count, 1);
    let v = report.non_manifold_vertices.first[0];
    assert_eq!(mesh.positions[v as usize], Vec3::ONE);
    assert_eq!(report.component_count, 2);
    assert!(
        report
            .components
            .iter()
            .all(|c| c.genus == Some(0) && c.manifold)
    );
    assert!((report.volume - 2.0).abs() < 1e-12);
    assert_eq!(report.self_intersections.as_ref().map(|f| f.count), Some(0));
    assert_eq!(report.warnings().len(), 1);
}

#[test]
fn two_tetrahedra_sharing_a_vertex() {
    let tet = Mesh::new(
        vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z],
        vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    );
    let mut mesh = tet.clone();
    mesh.append(&tet.transformed(|p| -p, true));
    let mesh = merge_exact(&mesh);
    let report = check(&mesh);
    assert!(report.is_printable(), "{:?}", report.errors());
    assert_eq!(report.non_manifold_vertices.first, [0]);
    assert_eq!(report.component_count, 2);
    assert!((report.volume - 2.0 / 6.0).abs() < 1e-12);
}

#[test]
fn interpenetrating_cubes_intersect() {
    let mesh = two_cubes(Vec3::splat(0.5));
    let report = check(&mesh);
    assert!(
        report.is_printable(),
        "the rule counts intersections as warnings"
    );
    let found = report.self_intersections.as_ref().expect("searched");
    assert!(found.count > 0);
    // Every pair has one face from each cube.
    assert!(found.first.iter().all(|&[f, g]| f < 12 && g >= 12));
    assert_eq!(report.component_count, 2);
    let skipped = validate(
        &mesh,
        &ValidateOptions {
            self_intersections: false,
            ..ValidateOptions::DEFAULT
        },
    );
    assert!(skipped.self_intersections.is_none());
    assert!(skipped.is_strictly_clean());
}

#[test]
fn a_vertex_pushed_through_the_far_side_folds_its_fan_through_it() {
    let mut mesh = primitives::uv_sphere(1.0, 12, 24);
    // Vertex 0 is the north pole; push it out through the south side.
    mesh.positions[0] = Vec3::new(0.0, 0.0, -1.5);
    let report = check(&mesh);
    let found = report.self_intersections.as_ref().expect("searched");
    assert!(found.count > 0);
    let fan: Vec<u32> = (0..mesh.triangles.len() as u32)
        .filter(|&t| mesh.triangles[t as usize].contains(&0))
        .collect();
    assert!(
        found
            .first
            .iter()
            .all(|p| fan.contains(&p[0]) || fan.contains(&p[1]))
    );
}

#[test]
fn a_duplicate_triangle_is_found_and_breaks_manifoldness() {
    let mut mesh = primitives::cube(1.0);
    let [a, b, c] = mesh.triangles[4];
    mesh.triangles.push([b, a, c]);
    let report = check(&mesh);
    assert_eq!(report.duplicate_triangles.first, [[4, 12]]);
    assert_eq!(report.non_manifold_edges.count, 3);
    assert!(!report.is_printable());
    assert_eq!(report.self_intersections.as_ref().map(|f| f.count), Some(0));
}

#[test]
fn a_zero_area_triangle_closing_a_t_junction() {
    // Split the cube's edge 0-1 at its midpoint m on the bottom only, and close the slit with
    // the degenerate triangle (0, m, 1): still closed, manifold and oriented.
    let mut mesh = primitives::cube(1.0);
    assert_eq!(mesh.triangles[0], [0, 2, 1]);
    let m = mesh.positions.len() as u32;
    mesh.positions.push(Vec3::new(0.5, 0.0, 0.0));
    mesh.triangles[0] = [0, 2, m];
    mesh.triangles.push([m, 2, 1]);
    mesh.triangles.push([0, m, 1]);
    let report = check(&mesh);
    assert!(report.is_printable(), "{:?}", report.errors());
    assert_eq!(report.degenerate_triangles.first, [13]);
    assert_eq!(report.components[0].genus, Some(0));
    // m touches the front face [0, 1, 4] (face 4) in the middle of its side: the two bottom
    // triangles at m meet it beyond their shared vertex.
    let found = report.self_intersections.as_ref().expect("searched");
    assert_eq!(found.first, [[0, 4], [4, 12]]);
}

#[test]
fn listing_is_capped_and_the_report_serializes() {
    let mut mesh = primitives::uv_sphere(1.0, 8, 16);
    mesh.triangles.truncate(40);
    let options = ValidateOptions {
        max_listed: 2,
        ..ValidateOptions::DEFAULT
    };
    let report = validate(&mesh, &options);
    assert!(report.boundary_edges.count > 2);
    assert_eq!(report.boundary_edges.first.len(), 2);
    let json = serde_json::to_value(&report).expect("serializes");
    assert_eq!(json["boundary_edges"]["count"], report.boundary_edges.count);
    assert_eq!(json["components"][0]["closed"], false);
    assert!(json.get("times").is_none());
}

#[test]
fn an_empty_mesh_is_not_printable() {
    let report = check(&Mesh::default());
    assert!(!report.is_printable());
    assert_eq!(report.component_count, 0);
}

/// The faces of `output` that are not byte-identical to a face of `input`, and both verdicts
/// on it: the search restricted to those faces and the full one.
fn both_verdicts(input: &Mesh, output: &Mesh) -> (Vec<bool>, ValidationReport, ValidationReport) {
    output.sanity_check();
    let changed = changed_faces(input, output);
    let cheap = validate_changed(output, &changed, &ValidateOptions::DEFAULT);
    let full = validate(output, &ValidateOptions::DEFAULT);
    (changed, cheap, full)
}

/// A slab 20 × 20 × 2 mm with a fine top, as a textured plate would be.
fn slab() -> Mesh {
    primitives::grid_box(20, Vec3::new(20.0, 20.0, 2.0))
}

#[test]
fn the_changed_faces_search_sees_a_spike_through_the_far_side() {
    let input = slab();
    let mut output = input.clone();
    // A top vertex in the middle pushed down through the bottom: its faces (changed) cross the
    // bottom's (untouched, far from the change in the mesh).
    let top = (0..output.positions.len())
        .find(|&v| (output.positions[v] - Vec3::new(10.0, 10.0, 2.0)).length() < 1e-9)
        .expect("a top vertex at the centre");
    output.positions[top].z = -1.0;
    let (changed, cheap, full) = both_verdicts(&input, &output);
    let moved = changed.iter().filter(|&&c| c).count();
    assert_eq!(moved, 6);
    assert_eq!(cheap.faces_checked, moved);
    assert_eq!(full.faces_checked, output.triangles.len());
    let pairs = full.self_intersections.as_ref().expect("searched");
    assert!(pairs.count > 0);
    assert_eq!(cheap.self_intersections, full.self_intersections);
}

#[test]
fn the_changed_faces_search_sees_a_new_part_crossing_another_and_the_wall() {
    let input = slab();
    let mut output = input.clone();
    // Two new closed bumps: one crossing the other, and both crossing the slab's top.
    for at in [Vec3::new(5.0, 5.0, 1.5), Vec3::new(5.5, 5.5, 1.8)] {
        let bump = primitives::cube(1.0).transformed(|p| p + at, false);
        output.append(&bump);
    }
    let (changed, cheap, full) = both_verdicts(&input, &output);
    assert_eq!(changed.iter().filter(|&&c| c).count(), 24);
    assert!(full.self_intersections.as_ref().expect("searched").count > 0);
    assert_eq!(cheap.self_intersections, full.self_intersections);
    // Between the two bumps alone (both changed), too.
    let [a, b] = cheap.self_intersections.as_ref().expect("searched").first[0];
    assert!(changed[a as usize] || changed[b as usize]);
}

#[test]
fn the_changed_faces_verdict_refuses_an_inside_out_patch() {
    let input = slab();
    let mut output = input.clone();
    // The top's faces near one corner wound the other way round.
    for t in &mut output.triangles {
        let c = t.map(|v| input.positions[v as usize]);
        if c.iter().all(|p| p.z == 2.0 && p.x <= 4.0 && p.y <= 4.0) {
            *t = [t[0], t[2], t[1]];
        }
    }
    let (changed, cheap, full) = both_verdicts(&input, &output);
    assert_eq!(changed.iter().filter(|&&c| c).count(), 2 * 4 * 4);
    assert!(!full.is_printable());
    assert!(!cheap.is_printable());
    assert_eq!(cheap.errors(), full.errors());
}

#[test]
fn an_untouched_mesh_has_no_changed_face_and_keeps_its_own_crossings_out() {
    let input = two_cubes(Vec3::splat(0.5));
    let (changed, cheap, full) = both_verdicts(&input, &input);
    assert!(changed.iter().all(|&c| !c));
    assert_eq!(cheap.faces_checked, 0);
    assert_eq!(cheap.self_intersections.as_ref().map(|f| f.count), Some(0));
    assert!(full.self_intersections.as_ref().expect("searched").count > 0);
}
