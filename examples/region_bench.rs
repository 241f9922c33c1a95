//! `region: auto` on meshes of about 100 000 vertices: the side of a capped cylinder (bounded
//! by creases) and a sphere (no crease: the geodesic-disc fallback). Prints the best of three
//! runs of the selection, with the region it found.
//!
//! Run with `cargo run --release --example region_bench`.

use std::time::Instant;
use tabby::mesh::adjacency::Adjacency;
use tabby::mesh::bvh::Bvh;
use tabby::mesh::primitives;
use tabby::mesh::{Mesh, Vec3};
use tabby::region::auto::auto;

fn run(name: &str, mesh: &Mesh, at: Vec3, radius: f64) {
    let adjacency = Adjacency::new(mesh);
    let hit = Bvh::new(mesh)
        .closest_point(mesh, at)
        .expect("the mesh has faces");
    let mut best = f64::INFINITY;
    let mut found = None;
    for _ in 0..3 {
        let t = Instant::now();
        let region = auto(mesh, &adjacency, hit.face, hit.point, radius).expect("a region");
        best = best.min(t.elapsed().as_secs_f64());
        found = Some(region);
    }
    let found = found.expect("three runs");
    let area: f64 = found
        .faces
        .iter()
        .map(|&f| mesh.face_cross(f as usize).length() / 2.0)
        .sum();
    println!(
        "{name}: {} vertices, {} faces: {:.3} s (best of 3); region {} faces, area {area:.1} of {:.1}: {}",
        mesh.positions.len(),
        mesh.triangles.len(),
        best,
        found.faces.len(),
        mesh.area(),
        found.report.describe()
    );
}

fn main() {
    let cylinder = primitives::cylinder(30.0, 100.0, 500, 200);
    run(
        "capped cylinder",
        &cylinder,
        Vec3::new(30.0, 0.0, 40.0),
        15.0,
    );
    let sphere = primitives::uv_sphere(30.0, 250, 400);
    run("sphere", &sphere, Vec3::new(30.0, 0.0, 0.0), 15.0);
}
