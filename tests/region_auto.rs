//! `region: auto` against geometric ground truths: a unit demonstrated on a named surface gives
//! a region whose intersection over union with the truth, by area, is at least 0.95.
//!
//! Each case saves a PNG of the region (tinted) under the test's scratch folder, printed with
//! its figures; the turtle's shell and the knight's head are judged against hand-made truths.

mod common;

use std::collections::HashSet;
use std::path::PathBuf;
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
        1.5,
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
