//! `region: auto` against geometric ground truths: a unit demonstrated on a named surface gives
//! a region whose intersection over union with the truth, by area, is at least 0.95.
//!
//! Each case saves a PNG of the region (tinted) under the test's scratch folder, printed with
//! its figures; the turtle's shell and the knight's head are judged against hand-made truths.

use crate::common;

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::process::Command;
use tabby::mesh::adjacency::Adjacency;
use tabby::mesh::bvh::Bvh;
use tabby::mesh::weld::{WeldOptions, weld};
use tabby::mesh::{Mesh, Vec3};
use tabby::region::auto::{AutoRegion, auto};
use tabby::render::{View, render};

/// A welded model with its adjacency.
struct Model {
    mesh: Mesh,
    adjacency: Adjacency,
    bvh: Bvh,
}

impl Model {
    fn new(mesh: &Mesh) -> Model {
        let mesh = weld(mesh, &WeldOptions::DEFAULT).mesh;
        let adjacency = Adjacency::new(&mesh);
        let bvh = Bvh::new(&mesh);
        Model {
            mesh,
            adjacency,
            bvh,
        }
    }

    fn paper(name: &str) -> Model {
        let model = tabby::io::read_path(&common::paper(name)).expect("a paper model");
        Model::new(&model.objects[0].mesh)
    }

    fn normal(&self, f: usize) -> Vec3 {
        self.mesh.face_cross(f).normalize_or_zero()
    }

    fn centroid(&self, f: usize) -> Vec3 {
        self.mesh.corners(f).iter().sum::<Vec3>() / 3.0
    }

    fn area(&self, f: usize) -> f64 {
        self.mesh.face_cross(f).length() / 2.0
    }

    /// Runs `auto` from the surface point nearest `at`.
    fn auto(&self, at: Vec3, radius: f64) -> (AutoRegion, u32) {
        let hit = self.bvh.closest_point(&self.mesh, at).expect("faces");
        let found = auto(&self.mesh, &self.adjacency, hit.face, hit.point, radius).expect("auto");
        (found, hit.face)
    }

    /// The faces connected to `seed` through faces that satisfy `keep`.
    fn grown(&self, seed: u32, keep: impl Fn(usize) -> bool) -> HashSet<u32> {
        let mut out = HashSet::from([seed]);
        let mut stack = vec![seed];
        while let Some(f) = stack.pop() {
            for g in self.adjacency.neighbours(f) {
                if g != tabby::mesh::adjacency::NO_FACE && keep(g as usize) && out.insert(g) {
                    stack.push(g);
                }
            }
        }
        out
    }

    fn iou(&self, region: &[u32], truth: &HashSet<u32>) -> f64 {
        let region: HashSet<u32> = region.iter().copied().collect();
        let inter: f64 = region
            .intersection(truth)
            .map(|&f| self.area(f as usize))
            .sum();
        let union: f64 = region.union(truth).map(|&f| self.area(f as usize)).sum();
        inter / union
    }

    /// Saves the region, tinted, seen from `forward`; returns the file.
    fn picture(&self, name: &str, region: &[u32], truth: &HashSet<u32>, forward: Vec3) -> PathBuf {
        let inside: HashSet<u32> = region.iter().copied().collect();
        let colors: Vec<[u8; 3]> = (0..self.mesh.triangles.len() as u32)
            .map(|f| match (inside.contains(&f), truth.contains(&f)) {
                (true, true) => [230, 120, 40],
                (true, false) => [220, 40, 40],
                (false, true) => [240, 210, 60],
                (false, false) => [110, 150, 200],
            })
            .collect();
        let up = if forward.normalize().z.abs() > 0.9 {
            Vec3::Y
        } else {
            Vec3::Z
        };
        // The front and the back, side by side.
        let front = render(&self.mesh, &colors, &View { forward, up }, 480, 480);
        let back = render(
            &self.mesh,
            &colors,
            &View {
                forward: -forward,
                up,
            },
            480,
            480,
        );
        let mut image = front.clone();
        image.width = 960;
        image.pixels = (0..480)
            .flat_map(|y| {
                let row = y * 480;
                front.pixels[row..row + 480]
                    .iter()
                    .chain(&back.pixels[row..row + 480])
                    .copied()
                    .collect::<Vec<_>>()
            })
            .collect();
        let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("region_auto");
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(format!("{name}.png"));
        std::fs::write(&path, image.to_png()).unwrap();
        path
    }

    /// Runs a case and reports it; returns the IoU.
    fn case(
        &self,
        name: &str,
        at: Vec3,
        radius: f64,
        truth: impl Fn(&Model, u32) -> HashSet<u32>,
        forward: Vec3,
    ) -> (f64, AutoRegion, HashSet<u32>) {
        let (found, seed) = self.auto(at, radius);
        let truth = truth(self, seed);
        let iou = self.iou(&found.faces, &truth);
        let png = self.picture(name, &found.faces, &truth, forward);
        let area: f64 = found.faces.iter().map(|&f| self.area(f as usize)).sum();
        println!(
            "{name}: IoU {iou:.4}, {} faces ({} in truth), area {area:.2} (truth {:.2}), {} — {}",
            found.faces.len(),
            truth.len(),
            truth.iter().map(|&f| self.area(f as usize)).sum::<f64>(),
            found.report.describe(),
            png.display()
        );
        let r = &found.report;
        println!(
            "  {} terminals, {} distortion candidates, level {:.2}, crease support {:.2}",
            r.terminals, r.distortion_candidates, r.level, r.crease_support
        );
        (iou, found, truth)
    }
}

fn capped_cylinder() -> Model {
    Model::new(&tabby::mesh::primitives::cylinder(15.0, 40.0, 64, 16))
}

#[test]
fn the_side_of_a_capped_cylinder_without_its_caps() {
    let m = capped_cylinder();
    let (iou, _, _) = m.case(
        "cylinder",
        Vec3::new(15.0, 0.0, 12.0),
        15.0,
        |m, _| {
            (0..m.mesh.triangles.len() as u32)
                .filter(|&f| m.normal(f as usize).z.abs() < 5f64.to_radians().sin())
                .collect()
        },
        Vec3::new(-1.0, -0.6, -0.5),
    );
    assert!(iou >= 0.95, "{iou}");
}

#[test]
fn the_outer_wall_of_the_cup() {
    let m = Model::paper("cup-1.stl");
    let (iou, _, _) = m.case(
        "cup",
        Vec3::new(2.834, 2.378, 5.0),
        3.0,
        |m, seed| {
            // Outward-facing faces on the seed's cylinder: normal radial within 10°, centroid
            // at the seed's radius within 2%.
            let axis = |p: Vec3| Vec3::new(p.x, p.y, 0.0);
            let r0 = axis(m.centroid(seed as usize)).length();
            m.grown(seed, |f| {
                let c = axis(m.centroid(f));
                let n = m.normal(f);
                n.dot(c.normalize()) > 10f64.to_radians().cos()
                    && (c.length() - r0).abs() < 0.02 * r0
            })
        },
        Vec3::new(-1.0, 0.6, -0.4),
    );
    assert!(iou >= 0.95, "{iou}");
}

#[test]
fn one_roof_plane_of_the_house() {
    let m = Model::paper("house.obj");
    let (iou, _, _) = m.case(
        "house",
        Vec3::new(0.0, 51.751, 118.005),
        40.0,
        |m, seed| {
            let n0 = m.normal(seed as usize);
            m.grown(seed, |f| m.normal(f).dot(n0) > 5f64.to_radians().cos())
        },
        Vec3::new(-0.5, -1.0, -0.8),
    );
    assert!(iou >= 0.95, "{iou}");
}

#[test]
fn the_flat_back_of_the_phone() {
    let m = Model::paper("iphone.obj");
    let (iou, _, _) = m.case(
        "iphone",
        Vec3::new(0.0, 0.0, 10.5),
        30.0,
        |m, seed| {
            let n0 = m.normal(seed as usize);
            m.grown(seed, |f| m.normal(f).dot(n0) > 2f64.to_radians().cos())
        },
        Vec3::new(-0.4, -0.5, -1.0),
    );
    assert!(iou >= 0.95, "{iou}");
}

/// The faces whose normal makes `angle` degrees with +z, within `tolerance` degrees.
fn tilted(m: &Model, angle: f64, tolerance: f64) -> HashSet<u32> {
    (0..m.mesh.triangles.len() as u32)
        .filter(|&f| {
            let a = m.normal(f as usize).z.clamp(-1.0, 1.0).acos().to_degrees();
            (a - angle).abs() <= tolerance
        })
        .collect()
}

#[test]
fn a_stepped_vase_splits_at_its_shallow_crease() {
    // A cylinder (r 10, 0 ≤ z ≤ 20) under a frustum narrowing to r 5 at z 35, in 6 and 8
    // bands: the crease between them turns by only atan(5 / 15) = 18.4°, under the dihedral
    // angle any coarse surface has, so the curvature term must find it.
    let mut profile = vec![(0.0, 0.0)];
    profile.extend((0..=6).map(|k| (10.0, 20.0 * k as f64 / 6.0)));
    profile.extend((1..=8).map(|k| (10.0 - 5.0 * k as f64 / 8.0, 20.0 + 15.0 * k as f64 / 8.0)));
    profile.push((0.0, 35.0));
    let m = Model::new(&common::revolve(&profile, 96));
    let view = Vec3::new(-1.0, -0.5, -0.4);
    let (iou, _, _) = m.case(
        "vase-side",
        Vec3::new(10.0, 0.0, 8.0),
        9.0,
        |m, _| tilted(m, 90.0, 1.0),
        view,
    );
    assert!(iou >= 0.95, "{iou}");
    let slope = 90.0 - (5.0f64 / 15.0).atan().to_degrees();
    let (iou, _, _) = m.case(
        "vase-frustum",
        Vec3::new(7.5, 0.0, 27.5),
        6.0,
        |m, _| tilted(m, slope, 1.0),
        view,
    );
    assert!(iou >= 0.95, "{iou}");
}

#[test]
fn a_filleted_puck_keeps_its_flat_top_and_its_side_apart() {
    // A puck (r 20, height 11) whose top edge is rounded with a radius of 3 in 6 steps: no
    // edge turns by more than 15°, and the flat top has no Gaussian curvature to tell it from
    // the fillet.
    let mut profile = vec![(0.0, 0.0), (20.0, 0.0), (20.0, 4.0)];
    profile.extend((0..=6).map(|k| {
        let a = std::f64::consts::FRAC_PI_2 * k as f64 / 6.0;
        (17.0 + 3.0 * a.cos(), 8.0 + 3.0 * a.sin())
    }));
    profile.extend([(8.0, 11.0), (0.0, 11.0)]);
    let m = Model::new(&common::revolve(&profile, 128));
    let view = Vec3::new(-0.6, -0.5, -1.0);
    let (iou, _, _) = m.case(
        "puck-top",
        Vec3::new(4.0, 3.0, 11.0),
        12.0,
        |m, _| tilted(m, 0.0, 0.5),
        view,
    );
    assert!(iou >= 0.95, "{iou}");
    // From the side, the fillet's first band turns by only half a step (7.5°) from the wall;
    // its principal curvatures tell it from the wall.
    let (iou, _, _) = m.case(
        "puck-side",
        Vec3::new(20.0, 0.0, 2.0),
        6.0,
        |m, _| tilted(m, 90.0, 0.5),
        view,
    );
    assert!(iou >= 0.97, "{iou}");
}

/// A cylinder r 10, h 30 whose rims are rounded with 2 mm fillets, as OpenSCAD makes one: the
/// hull of two tori. Its side is exactly vertical between z 2 and 28, in long slivers.
const FILLETED_CYLINDER_SCAD: &str = "hull() for (z = [2, 28]) translate([0, 0, z])
    rotate_extrude($fn = 64) translate([8, 0]) circle(r = 2, $fn = 24);\n";

/// The filleted cylinder from OpenSCAD, as STL in `dir`.
fn filleted_cylinder(dir: &Path) -> Option<PathBuf> {
    let openscad = common::program("openscad")?;
    let stl = dir.join("filleted.stl");
    let scad = dir.join("filleted.scad");
    std::fs::write(&scad, FILLETED_CYLINDER_SCAD).unwrap();
    let out = Command::new(openscad)
        .arg("-o")
        .arg(&stl)
        .arg(&scad)
        .output()
        .unwrap();
    assert!(
        out.status.success() && stl.is_file(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    Some(stl)
}

#[test]
fn a_filleted_cylinder_from_openscad_keeps_its_straight_side() {
    // The fillets are tangent to the side: only their curvature tells them apart.
    let dir = tempfile::tempdir().unwrap();
    let Some(stl) = filleted_cylinder(dir.path()) else {
        return;
    };
    let model = tabby::io::read_path(&stl).unwrap();
    let m = Model::new(&model.objects[0].mesh);
    let (iou, found, _) = m.case(
        "filleted-side",
        Vec3::new(10.0, 0.0, 15.0),
        9.0,
        |m, _| tilted(m, 90.0, 0.5),
        Vec3::new(-1.0, -0.4, -0.5),
    );
    assert!(iou >= 0.97, "{iou}");
    let on_fillet = found
        .faces
        .iter()
        .filter(|&&f| m.normal(f as usize).z.abs() > 0.01)
        .count();
    assert_eq!(on_fillet, 0, "faces of a fillet in the region");
}

#[test]
fn units_on_a_filleted_cylinder_stay_off_its_fillets_all_the_way_round() {
    let dir = tempfile::tempdir().unwrap();
    let Some(stl) = filleted_cylinder(dir.path()) else {
        return;
    };
    let hints = dir.path().join("filleted.tabby.json");
    let turn = 12f64.to_radians();
    std::fs::write(
        &hints,
        serde_json::json!({"version": 1, "textures": [{
            "element": {"shape": {"circle": {"diameter": 2}}, "kind": "bump", "depth": 0.4},
            "demonstration": [
                {"at": [10, 0, 15]},
                {"at": [10.0 * turn.cos(), 10.0 * turn.sin(), 15]},
                {"at": [10, 0, 18]}
            ]
        }]})
        .to_string(),
    )
    .unwrap();
    let report = common::apply_report(&stl, &dir.path().join("filleted.3mf"));
    let footprints = report["textures"][0]["footprints"].as_array().unwrap();
    // 30 units round (12° apart), in rows 3 mm apart between the fillets.
    assert!(footprints.len() >= 30 * 6, "{}", footprints.len());
    let mut angles = Vec::new();
    for f in footprints {
        let c: Vec<f64> = f["center"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let r = c[0].hypot(c[1]);
        assert!(
            (r - 10.0).abs() < 0.05,
            "a unit off the straight side: {c:?}"
        );
        assert!(
            (2.999..=27.001).contains(&c[2]),
            "a unit on a fillet: {c:?}"
        );
        if (c[2] - 15.0).abs() < 0.5 {
            angles.push(c[1].atan2(c[0]).to_degrees());
        }
    }
    // The row through the first unit closes round without a seam: 30 units 12° apart.
    angles.sort_by(f64::total_cmp);
    assert_eq!(angles.len(), 30, "{angles:?}");
    for w in angles.windows(2) {
        assert!((w[1] - w[0] - 12.0).abs() < 0.5, "{angles:?}");
    }
}

/// Asserts that a region is a connected proper part of the mesh holding the seed: at least
/// `min` and at most `max` of the surface area.
fn assert_proper(m: &Model, found: &AutoRegion, seed_at: Vec3, min: f64, max: f64) {
    let hit = m.bvh.closest_point(&m.mesh, seed_at).unwrap();
    assert!(
        found.faces.binary_search(&hit.face).is_ok(),
        "the seed is in the region"
    );
    let area: f64 = found.faces.iter().map(|&f| m.area(f as usize)).sum();
    let share = area / m.mesh.area();
    assert!((min..=max).contains(&share), "{share}");
    let inside: HashSet<u32> = found.faces.iter().copied().collect();
    let reached = m.grown(hit.face, |f| inside.contains(&(f as u32)));
    assert_eq!(reached.len(), inside.len(), "one connected piece");
}

#[test]
fn smooth_organic_shapes_fall_back_to_a_geodesic_disc() {
    for (name, file, at, radius, view) in [
        (
            "egg",
            "egg.obj",
            Vec3::new(29.5, -3.5, 47.0),
            15.0,
            Vec3::new(-1.0, -0.3, -0.3),
        ),
        (
            "bunny-back",
            "bunny.obj",
            Vec3::new(0.0036, 0.135, 0.0072),
            0.06,
            Vec3::new(-0.2, -1.0, -0.4),
        ),
    ] {
        let m = Model::paper(file);
        let (_, found, _) = m.case(name, at, radius, |_, s| HashSet::from([s]), view);
        assert_proper(&m, &found, at, 0.02, 0.6);
        if name == "egg" {
            assert_eq!(found.report.method, "geodesic disc");
            let r = found
                .report
                .disc_radius
                .expect("the disc's radius is reported");
            assert!(r >= radius, "{r}");
        }
    }
}

#[test]
fn the_turtle_shell_and_the_knight_head_are_proper_parts() {
    // Hand-made truths: the turtle's shell is the faces above z = 12 facing up (normal within
    // 70° of +z); the knight's head, the faces above y = 0.45.
    let turtle = Model::paper("turtle.obj");
    let at = Vec3::new(0.0, 0.5, 30.0);
    let (iou, found, _) = turtle.case(
        "turtle-shell",
        at,
        20.0,
        |m, _| {
            (0..m.mesh.triangles.len() as u32)
                .filter(|&f| {
                    m.centroid(f as usize).z > 12.0
                        && m.normal(f as usize).z > 70f64.to_radians().cos()
                })
                .collect()
        },
        Vec3::new(-0.3, -0.5, -1.0),
    );
    assert_proper(&turtle, &found, at, 0.05, 0.6);
    println!("turtle shell IoU against the hand-made truth: {iou:.3}");
    let knight = Model::paper("knight.stl");
    let at = Vec3::new(0.3, 0.6, 0.0);
    let (iou, found, _) = knight.case(
        "knight-head",
        at,
        0.3,
        |m, _| {
            (0..m.mesh.triangles.len() as u32)
                .filter(|&f| m.centroid(f as usize).y > 0.45)
                .collect()
        },
        Vec3::new(-1.0, -0.3, -0.2),
    );
    assert_proper(&knight, &found, at, 0.005, 0.6);
    println!("knight head IoU against the hand-made truth: {iou:.3}");
}

#[test]
fn apply_and_suggest_use_the_automatic_region_end_to_end() {
    // The stepped vase as STL, two units demonstrated up its frustum: the line of units stays
    // on the frustum, the report says how the region was found, and the preview tints it.
    let mut profile = vec![(0.0, 0.0)];
    profile.extend((0..=6).map(|k| (10.0, 20.0 * k as f64 / 6.0)));
    profile.extend((1..=8).map(|k| (10.0 - 5.0 * k as f64 / 8.0, 20.0 + 15.0 * k as f64 / 8.0)));
    profile.push((0.0, 35.0));
    let mesh = common::revolve(&profile, 96);
    let dir = tempfile::tempdir().unwrap();
    let stl = dir.path().join("vase.stl");
    std::fs::write(&stl, tabby::io::stl::write_binary(&mesh, "vase")).unwrap();
    let hints = dir.path().join("vase.tabby.json");
    std::fs::write(
        &hints,
        r#"{"version": 1, "textures": [{
            "element": {"shape": {"circle": {"diameter": 1.5}}, "kind": "bump", "depth": 0.4},
            "demonstration": [{"at": [0, 7.5, 27.5]}, {"at": [0, 7.2, 28.5]}]
        }]}"#,
    )
    .unwrap();
    let png = dir.path().join("vase.png");
    let run = common::tabby()
        .args([
            "suggest",
            stl.to_str().unwrap(),
            "--png",
            png.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    println!("{}", String::from_utf8_lossy(&run.stdout));
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    let out = dir.path().join("vase.3mf");
    let report = common::apply_report(&stl, &out);
    let region = &report["textures"][0]["region"];
    assert!(
        region["method"]
            .as_str()
            .unwrap()
            .starts_with("auto: harmonic field"),
        "{region}"
    );
    assert_eq!(region["auto"]["method"], "harmonic field");
    // The frustum alone: 96 × 8 × 2 faces, its area that of the cone's side.
    assert_eq!(region["faces"], 1536);
    let side = std::f64::consts::PI * (10.0 + 5.0) * (5.0f64.powi(2) + 15.0f64.powi(2)).sqrt();
    let area = region["area"].as_f64().unwrap();
    assert!((area - side).abs() < 0.01 * side, "{area} vs {side}");
    assert!(region["border_length"].as_f64().unwrap() > 0.0);
    common::assert_valid_3mf(&[out]);
}
