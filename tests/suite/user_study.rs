//! The paper's user-study task, end to end through `tabby apply`: a 3×3 grid of small
//! cylinders, 0.8 mm high, demonstrated point by point on each of the study's six surfaces (a
//! flat plate, the side of `cylinder.obj`, `sphere.obj`, the side of `cone.obj`, the head of
//! `knight.stl`, the body of the bunny closed here), as bumps and as embosses; and three holes
//! through `lamp.obj`.
//!
//! Each result must pass our validator and, where installed (always in CI), lib3mf's strict
//! reader, `prusa-slicer --info` and trimesh. Fidelity is pinned per surface: every footprint's
//! area on the surface within ±2% of the unit's 2D area (each unit is laid by a map of its own
//! surroundings, not by the region's chart), neighbouring centres within ±5% of the
//! demonstrated spacing, walls normal to the surface within ±10°, and the volume change within
//! ±5% of Σ area × depth where the surface is gently curved.

use crate::common;

use glam::DVec3;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use tabby::io::{self, stl};
use tabby::mesh::Mesh;
use tabby::mesh::adjacency::Adjacency;
use tabby::mesh::bvh::Bvh;
use tabby::mesh::primitives;
use tabby::mesh::validate::{ValidateOptions, validate};
use tabby::mesh::weld::{WeldOptions, weld};

/// The unit's height.
const DEPTH: f64 = 0.8;

/// One study surface, scaled to a printable size.
struct Surface {
    name: &'static str,
    mesh: Mesh,
    /// A point near the middle of the grid; it is projected to the surface.
    near: DVec3,
    /// The grid's first axis, before projection onto the tangent plane.
    axis: DVec3,
    /// Centre-to-centre spacing and unit diameter, in mm.
    spacing: f64,
    diameter: f64,
    /// Whether the volume change is pinned (gently curved surfaces).
    pin_volume: bool,
}

fn paper_mesh(name: &str, scale: f64) -> Option<Mesh> {
    let path = common::paper(name);
    if !path.exists() {
        return common::missing(&path.display().to_string());
    }
    let model = io::read_path(&path).unwrap();
    let mesh = weld(&model.merged(), &WeldOptions::DEFAULT).mesh;
    Some(mesh.transformed(|p| p * scale, false))
}

/// Closes every boundary loop with a fan about its centroid (the bunny's open base is one
/// flat loop), wound against the loop so that the mesh stays consistently oriented.
fn close_holes(mesh: &Mesh) -> Mesh {
    let adjacency = Adjacency::new(mesh);
    // Boundary edges as their one face traverses them: next[a] = b.
    let mut next = std::collections::BTreeMap::new();
    for e in 0..adjacency.edge_count() as u32 {
        if let [side] = adjacency.edge_sides(e) {
            let [a, b] = adjacency.edge(e);
            let (from, to) = if side.is_forward() { (a, b) } else { (b, a) };
            next.insert(from, to);
        }
    }
    let mut out = mesh.clone();
    while let Some((&start, _)) = next.iter().next() {
        let mut ring = vec![start];
        let mut at = next.remove(&start).unwrap();
        while at != start {
            ring.push(at);
            at = next.remove(&at).expect("boundary loops close");
        }
        let centre = ring
            .iter()
            .map(|&v| mesh.positions[v as usize])
            .sum::<DVec3>()
            / ring.len() as f64;
        let c = out.positions.len() as u32;
        out.positions.push(centre);
        for k in 0..ring.len() {
            let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
            out.triangles.push([b, a, c]);
        }
    }
    out
}

fn plate() -> Mesh {
    primitives::cube(1.0).transformed(|p| p * DVec3::new(60.0, 60.0, 6.0), false)
}

fn surface(name: &str) -> Option<Surface> {
    let s = |name, mesh, near, axis, spacing, diameter, pin_volume| {
        Some(Surface {
            name,
            mesh,
            near,
            axis,
            spacing,
            diameter,
            pin_volume,
        })
    };
    match name {
        "plate" => s(
            "plate",
            plate(),
            DVec3::new(30.0, 30.0, 6.0),
            DVec3::X,
            5.0,
            3.0,
            true,
        ),
        // r = 15, h = 30 about +y.
        "cylinder" => s(
            "cylinder",
            paper_mesh("cylinder.obj", 10.0)?,
            DVec3::new(15.0, 15.0, 0.0),
            DVec3::Y,
            5.0,
            3.0,
            true,
        ),
        // r = 25.
        "sphere" => s(
            "sphere",
            paper_mesh("sphere.obj", 10.0)?,
            DVec3::new(25.0, 3.0, 0.0),
            DVec3::Y,
            5.0,
            3.0,
            true,
        ),
        // Base radius 15, height 30, about +y.
        "cone" => s(
            "cone",
            paper_mesh("cone.obj", 12.0)?,
            DVec3::new(9.0, 12.0, 0.0),
            DVec3::Y,
            4.0,
            2.5,
            true,
        ),
        // 61 mm tall; the grid sits on the side of the head.
        "knight" => s(
            "knight",
            paper_mesh("knight.stl", 50.0)?,
            DVec3::new(-30.0, 24.0, 0.0),
            DVec3::Y,
            3.0,
            2.0,
            false,
        ),
        // 62 mm tall; the grid sits on the back.
        "bunny" => s(
            "bunny",
            close_holes(&paper_mesh("bunny.obj", 400.0)?),
            DVec3::new(-10.0, 45.0, 0.0),
            DVec3::Y,
            4.0,
            2.5,
            false,
        ),
        _ => unreachable!("no surface {name}"),
    }
}

/// The 9 demonstrated points: a square grid in the tangent plane at the surface point nearest
/// `near`, to be projected by tabby. Returns the centre too.
fn grid(surface: &Surface) -> (DVec3, Vec<DVec3>) {
    let bvh = Bvh::new(&surface.mesh);
    let c = bvh.closest_point(&surface.mesh, surface.near).unwrap();
    let n = surface.mesh.face_cross(c.face as usize).normalize();
    let t1 = (surface.axis - n * surface.axis.dot(n)).normalize();
    let t2 = n.cross(t1);
    let s = surface.spacing;
    let points = (0..3)
        .flat_map(|i| (0..3).map(move |j| (i, j)))
        .map(|(i, j)| c.point + t1 * (i as f64 - 1.0) * s + t2 * (j as f64 - 1.0) * s)
        .collect();
    (c.point, points)
}

struct Run {
    output: PathBuf,
    report: Value,
    /// The demonstrated points projected to the surface: the positions the user showed.
    shown: Vec<DVec3>,
}

fn run(dir: &Path, surface: &Surface, kind: &str) -> Run {
    let model = dir.join(format!("{}.stl", surface.name));
    std::fs::write(&model, stl::write_binary(&surface.mesh, surface.name)).unwrap();
    let (centre, points) = grid(surface);
    let radius = surface.spacing * 2f64.sqrt() + surface.diameter * 1.5;
    let hints = json!({
        "version": 1,
        "textures": [{
            "element": {
                "shape": { "circle": { "diameter": surface.diameter } },
                "kind": kind,
                "depth": DEPTH
            },
            "demonstration": points.iter().map(|p| json!({ "at": p.to_array() })).collect::<Vec<_>>(),
            "pattern": "single",
            "region": { "within": { "center": centre.to_array(), "radius": radius } }
        }]
    });
    let hints_path = dir.join(format!("{}-{kind}.tabby.json", surface.name));
    std::fs::write(&hints_path, serde_json::to_string_pretty(&hints).unwrap()).unwrap();
    let output = dir.join(format!("{}-{kind}.3mf", surface.name));
    let report_path = dir.join(format!("{}-{kind}.report.json", surface.name));
    let out = common::tabby()
        .arg("apply")
        .arg(&model)
        .arg("--hints")
        .arg(&hints_path)
        .arg("-o")
        .arg(&output)
        .arg("--report")
        .arg(&report_path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{} {kind}: {}",
        surface.name,
        String::from_utf8_lossy(&out.stderr)
    );
    let report = serde_json::from_slice(&std::fs::read(&report_path).unwrap()).unwrap();
    let bvh = Bvh::new(&surface.mesh);
    let shown = points
        .iter()
        .map(|p| bvh.closest_point(&surface.mesh, *p).unwrap().point)
        .collect();
    Run {
        output,
        report,
        shown,
    }
}

/// The area of the unit's polygon as tabby flattens it.
fn unit_area(diameter: f64) -> f64 {
    let shape = tabby::hints::Shape::Circle { diameter };
    tabby::shape::area(&tabby::shape::polygons(&shape, Path::new("."), 0.01).unwrap())
}

fn check_fidelity(surface: &Surface, kind: &str, run: &Run, input_volume: f64) {
    let label = format!("{} {kind}", surface.name);
    let texture = &run.report["textures"][0];
    let footprints = texture["footprints"].as_array().unwrap();
    assert_eq!(footprints.len(), 9, "{label}: nine separate footprints");
    let area = unit_area(surface.diameter);
    let centres: Vec<DVec3> = footprints
        .iter()
        .map(|f| {
            let c = f["center"].as_array().unwrap();
            DVec3::new(
                c[0].as_f64().unwrap(),
                c[1].as_f64().unwrap(),
                c[2].as_f64().unwrap(),
            )
        })
        .collect();
    let mut total_area = 0.0;
    for f in footprints {
        let a = f["area"].as_f64().unwrap();
        total_area += a;
        assert!(
            (a / area - 1.0).abs() < 0.02,
            "{label}: footprint area {a:.4} vs unit area {area:.4}"
        );
    }
    // Centres, matched to the grid by nearest demonstrated point, are as far apart as the
    // demonstrated points (on a curved surface the tangent-plane grid lands a little closer).
    let at = |i: usize| {
        let p = run.shown[i];
        *centres
            .iter()
            .min_by(|a, b| (**a - p).length().total_cmp(&(**b - p).length()))
            .unwrap()
    };
    for i in 0..3 {
        for j in 0..3 {
            for (di, dj) in [(1, 0), (0, 1)] {
                if i + di > 2 || j + dj > 2 {
                    continue;
                }
                let (p, q) = (i * 3 + j, (i + di) * 3 + j + dj);
                let d = (at(p) - at(q)).length();
                let given = (run.shown[p] - run.shown[q]).length();
                assert!(
                    (d / given - 1.0).abs() < 0.05,
                    "{label}: centres {d:.3} apart, demonstrated {given:.3}"
                );
            }
        }
    }
    // Walls: faces half-way up stand normal to the surface below them. The surface's normal is
    // that of the smooth surface the facets approximate: vertex normals blended across the
    // face, computed over the faces near the grid that face its way (not over a crease).
    let result = weld(
        &io::read_path(&run.output).unwrap().merged(),
        &WeldOptions::DEFAULT,
    )
    .mesh;
    let report = validate(&result, &ValidateOptions::DEFAULT);
    assert!(report.is_printable(), "{label}: {:?}", report.errors());
    let bvh = Bvh::new(&surface.mesh);
    let normals = surface_normals(surface, run.shown[4]);
    let mut walls = 0;
    let mut worst: f64 = 0.0;
    for t in 0..result.triangles.len() {
        let [a, b, c] = result.corners(t);
        let m = (a + b + c) / 3.0;
        let near = bvh.closest_point(&surface.mesh, m).unwrap();
        if !(0.3 * DEPTH..0.7 * DEPTH).contains(&near.distance) {
            continue;
        }
        if centres.iter().all(|c| (*c - m).length() > surface.diameter) {
            continue;
        }
        let [i, j, k] = surface.mesh.triangles[near.face as usize].map(|v| normals[v as usize]);
        let w = near.barycentric;
        let n = (i * w.x + j * w.y + k * w.z).normalize();
        let wall = result.face_cross(t).normalize();
        let tilt = wall.dot(n).abs().asin().to_degrees();
        worst = worst.max(tilt);
        walls += 1;
    }
    assert!(walls >= 9 * 8, "{label}: only {walls} wall faces found");
    assert!(
        worst < 10.0,
        "{label}: a wall leans {worst:.2}° from the surface normal"
    );
    if surface.pin_volume {
        let sign = if kind == "bump" { 1.0 } else { -1.0 };
        let change = report.volume - input_volume;
        let expected = sign * total_area * DEPTH;
        assert!(
            (change / expected - 1.0).abs() < 0.05,
            "{label}: volume change {change:.4}, Σ area × depth {expected:.4}"
        );
    }
    eprintln!(
        "{label}: footprints {:.4}..{:.4} (unit {area:.4}), walls within {worst:.2}° of normal, volume {:.2} → {:.2}",
        footprints
            .iter()
            .map(|f| f["area"].as_f64().unwrap())
            .fold(f64::INFINITY, f64::min),
        footprints
            .iter()
            .map(|f| f["area"].as_f64().unwrap())
            .fold(0.0, f64::max),
        input_volume,
        report.volume
    );
}

/// Vertex normals of `surface` over its faces within three spacings of `centre` whose normal is
/// within 60° of the face at `centre`.
fn surface_normals(surface: &Surface, centre: DVec3) -> Vec<DVec3> {
    let mesh = &surface.mesh;
    let bvh = Bvh::new(mesh);
    let here = bvh.closest_point(mesh, centre).unwrap();
    let n0 = mesh.face_cross(here.face as usize).normalize();
    let r = 3.0 * surface.spacing;
    let near: Vec<[u32; 3]> = (0..mesh.triangles.len())
        .filter(|&f| {
            let [a, b, c] = mesh.corners(f);
            let (q, _) = tabby::mesh::bvh::closest_point_on_triangle(centre, a, b, c);
            (q - centre).length() <= r && mesh.face_cross(f).normalize().dot(n0) > 0.5
        })
        .map(|f| mesh.triangles[f])
        .collect();
    tabby::mesh::normals::vertex_normals(&Mesh::new(mesh.positions.clone(), near))
}

fn study(name: &str) {
    let Some(surface) = surface(name) else {
        return;
    };
    let input = validate(&surface.mesh, &ValidateOptions::DEFAULT);
    assert!(input.is_printable(), "{name}: {:?}", input.errors());
    let dir = tempfile::tempdir().unwrap();
    let mut outputs = Vec::new();
    for kind in ["bump", "emboss"] {
        let run = run(dir.path(), &surface, kind);
        check_fidelity(&surface, kind, &run, input.volume);
        outputs.push(run.output);
    }
    common::assert_valid_3mf(&outputs);
}

#[test]
fn grid_of_nine_on_a_flat_plate() {
    study("plate");
}

#[test]
fn grid_of_nine_on_the_side_of_a_cylinder() {
    study("cylinder");
}

#[test]
fn grid_of_nine_on_a_sphere() {
    study("sphere");
}

#[test]
fn grid_of_nine_on_the_side_of_a_cone() {
    study("cone");
}

#[test]
fn grid_of_nine_on_the_head_of_the_knight() {
    study("knight");
}

#[test]
fn grid_of_nine_on_the_body_of_the_closed_bunny() {
    study("bunny");
}

/// The study's hole task: three round holes through `lamp.obj` (scaled to 96 mm tall) between
/// its ribs, through `tabby apply`: the result is a clean solid with three more handles.
#[test]
fn holes_through_the_lamp() {
    let Some(mesh) = paper_mesh("lamp.obj", 3.0) else {
        return;
    };
    let input = validate(&mesh, &ValidateOptions::DEFAULT);
    let b = mesh.bounds();
    let axis = (b.min + b.max) / 2.0;
    let z = b.min.z + 0.6 * (b.max.z - b.min.z);
    let centre = DVec3::new(axis.x + 16.0, axis.y, z);
    let points: Vec<Value> = [-4.0, 0.0, 4.0]
        .iter()
        .map(|dz| json!({ "at": (centre + DVec3::Z * *dz).to_array() }))
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("lamp.stl");
    std::fs::write(&model, stl::write_binary(&mesh, "lamp")).unwrap();
    let hints = json!({
        "version": 1,
        "textures": [{
            "element": { "shape": { "circle": { "diameter": 3 } }, "kind": "hole" },
            "demonstration": points,
            "pattern": "single",
            "region": { "within": { "center": centre.to_array(), "radius": 8 } }
        }]
    });
    std::fs::write(tabby::hints::sidecar_path(&model), hints.to_string()).unwrap();
    let output = dir.path().join("lamp.3mf");
    let out = common::tabby()
        .arg("apply")
        .arg(&model)
        .arg("-o")
        .arg(&output)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("lamp.report.json")).unwrap())
            .unwrap();
    let holes = report["textures"][0]["holes"].as_array().unwrap();
    assert_eq!(holes.len(), 3, "{holes:?}");
    let area = unit_area(3.0);
    for f in report["textures"][0]["footprints"].as_array().unwrap() {
        let a = f["area"].as_f64().unwrap();
        assert!((a / area - 1.0).abs() < 0.02, "hole area {a} vs {area}");
    }
    let result = weld(
        &io::read_path(&output).unwrap().merged(),
        &WeldOptions::DEFAULT,
    )
    .mesh;
    let after = validate(&result, &ValidateOptions::DEFAULT);
    assert!(after.is_printable(), "{:?}", after.errors());
    assert_eq!(
        after.components[0].genus,
        input.components[0].genus.map(|g| g + 3),
        "three holes, three more handles"
    );
    common::assert_valid_3mf(&[output]);
}
