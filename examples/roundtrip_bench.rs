//! The model round trip on a generated 1,000,000-triangle mesh: write it as a binary STL,
//! then read, weld, validate (self-intersections included) and write a 3MF, timing each
//! phase and printing its throughput.
//!
//! Run: `cargo run --release --example roundtrip_bench [TRIANGLES]`.

use std::time::Instant;
use tabby::io::{self, Model, Object, stl, threemf};
use tabby::mesh::primitives::uv_sphere;
use tabby::mesh::validate::{ValidateOptions, validate};
use tabby::mesh::weld::{WeldOptions, weld};
use tabby::mesh::{Mesh, Vec3};

/// A sphere of about `triangles` triangles with gentle bumps, so that no two faces are
/// parallel neighbours and the bounding-volume tree sees a realistic surface.
fn bumpy_sphere(triangles: usize) -> Mesh {
    let segments = ((triangles as f64).sqrt() as u32).max(8);
    let rings = (triangles as u32 / (2 * segments)) + 1;
    let mut m = uv_sphere(50.0, rings, segments);
    for p in &mut m.positions {
        let n = p.normalize();
        let bump = 1.0 + 0.02 * (7.0 * n.x).sin() * (5.0 * n.y).cos() * (3.0 * n.z + 1.0).sin();
        *p = *p * bump + Vec3::new(100.0, 100.0, 50.0);
    }
    m
}

fn report(phase: &str, start: Instant, triangles: usize) -> f64 {
    let s = start.elapsed().as_secs_f64();
    println!(
        "{phase:<22} {:>8.3} s  {:>7.2} M triangles/s",
        s,
        triangles as f64 / s / 1e6
    );
    s
}

fn main() {
    let triangles: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1_000_000);
    let mesh = bumpy_sphere(triangles);
    let n = mesh.triangles.len();
    println!("{n} triangles, {} vertices", mesh.positions.len());
    let dir = tempfile::tempdir().expect("temp dir");
    let stl_path = dir.path().join("bench.stl");
    std::fs::write(&stl_path, stl::write_binary(&mesh, "bench")).expect("write stl");

    let mut total = 0.0;
    let t = Instant::now();
    let model = io::read_path(&stl_path).expect("read");
    total += report("read STL", t, n);

    let t = Instant::now();
    let welded = weld(&model.objects[0].mesh, &WeldOptions::DEFAULT);
    total += report("weld", t, n);

    let t = Instant::now();
    let v = validate(&welded.mesh, &ValidateOptions::DEFAULT);
    total += report("validate", t, n);
    let times = v.times;
    for (name, d) in [
        ("  adjacency", times.adjacency),
        ("  components", times.components),
        ("  faces", times.faces),
        ("  bvh", times.bvh),
        ("  self-intersections", times.self_intersections),
    ] {
        println!("{name:<22} {:>8.3} s", d.as_secs_f64());
    }
    assert!(v.is_strictly_clean(), "{:?} {:?}", v.errors(), v.warnings());

    let t = Instant::now();
    let out = Model {
        objects: vec![Object {
            name: Some("bench".into()),
            id: None,
            mesh: welded.mesh,
        }],
        ..Model::default()
    };
    let bytes = threemf::write_model(&out, &threemf::WriteOptions::default()).expect("3mf");
    std::fs::write(dir.path().join("bench.3mf"), &bytes).expect("write 3mf");
    total += report("write 3MF", t, n);
    println!(
        "{:<22} {:>8.3} s  ({} MB of 3MF)",
        "round trip",
        total,
        bytes.len() / 1_000_000
    );
}
