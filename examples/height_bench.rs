//! Measures an image-unit texture on a coarse cylinder end to end (`pipeline::run`, as
//! `tabby apply` runs it): a closed cylinder r = 15 mm, h = 40 mm of 384 triangles (48 slices,
//! 3 bands and the caps), its side tiled by a lattice of `dots.png` tiles
//! (`tabby::shape::heightmaps::dots`, 128 × 128 pixels, 4 × 4 dots) 10 around and 4 high,
//! 0.6 mm deep, at the default tolerance of 0.02 mm (or the one given).
//!
//! Prints the wall time, the processor time and the peak resident memory of this process
//! (`getrusage`), the triangle counts in and out, the units made and the per-stage timings of
//! the report; `--refine-only` leaves out the simplification (`RunOptions::height_simplify`),
//! to measure what it saves.
//!
//! ```sh
//! cargo run --release --features manifold-cpp --example height_bench [-- TOLERANCE_MM] [--refine-only]
//! ```

use std::f64::consts::TAU;
use std::time::Instant;

#[path = "support/peak.rs"]
mod peak;
use tabby::mesh::primitives;
use tabby::pipeline::{self, RunOptions};
use tabby::shape::heightmaps;

const RADIUS: f64 = 15.0;
const HEIGHT: f64 = 40.0;
const AROUND: u32 = 10;
const UP: u32 = 4;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let simplify = !args.iter().any(|a| a == "--refine-only");
    let tolerance: f64 = match args
        .iter()
        .find(|a| !a.starts_with("--"))
        .map(|t| t.parse())
    {
        None => RunOptions::DEFAULT.height_tolerance_mm,
        Some(Ok(t)) if t > 0.0 => t,
        Some(_) => {
            eprintln!("height_bench: the tolerance must be a positive number of millimetres");
            std::process::exit(2);
        }
    };
    let dir = tempfile::tempdir().expect("a temporary folder");
    let mesh = primitives::cylinder(RADIUS, HEIGHT, 48, 3);
    let model = dir.path().join("cylinder.stl");
    std::fs::write(&model, tabby::io::stl::write_binary(&mesh, "cylinder")).expect("write STL");
    std::fs::write(
        dir.path().join("dots.png"),
        heightmaps::dots(128, 4).encode(),
    )
    .expect("write PNG");
    let tile_width = TAU * RADIUS / f64::from(AROUND);
    let tile_height = HEIGHT / f64::from(UP);
    let at = |k: f64, row: f64| {
        let a = TAU * k / f64::from(AROUND);
        [
            RADIUS * a.cos(),
            RADIUS * a.sin(),
            tile_height * (row + 0.5),
        ]
    };
    let hints = serde_json::json!({
        "version": 1,
        "textures": [{
            "element": {
                "shape": { "image": { "file": "dots.png", "width": tile_width, "height": tile_height } },
                "kind": "bump",
                "depth": 0.6
            },
            "demonstration": [{ "at": at(0.0, 1.0) }, { "at": at(1.0, 1.0) }, { "at": at(0.0, 2.0) }],
            "region": { "smooth": { "max_angle": 30 } }
        }]
    });
    let hints_path = dir.path().join("cylinder.tabby.json");
    std::fs::write(&hints_path, hints.to_string()).expect("write hints");
    let options = RunOptions {
        height_tolerance_mm: tolerance,
        height_simplify: simplify,
        ..RunOptions::DEFAULT
    };
    let (start, cpu_start) = (Instant::now(), peak::cpu_seconds());
    let outcome = match pipeline::run(&model, &hints_path, &options) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("height_bench: {e}");
            std::process::exit(1);
        }
    };
    let seconds = start.elapsed().as_secs_f64();
    let cpu_seconds = peak::cpu_seconds() - cpu_start;
    let report = &outcome.report;
    let units = report.textures[0].pattern.units;
    let dropped = report.textures[0].dropped.len();
    let triangles: usize = report.verification.iter().map(|v| v.triangles).sum();
    let t = &report.timings;
    println!(
        "image-unit texture on a {}-triangle cylinder (r {RADIUS} mm, h {HEIGHT} mm)",
        mesh.triangles.len()
    );
    println!(
        "  image       dots.png 128 × 128, tiles {tile_width:.3} × {tile_height:.3} mm, depth 0.6 mm"
    );
    println!(
        "  tolerance   {tolerance} mm, {}",
        if simplify {
            "refined and simplified"
        } else {
            "refined only"
        }
    );
    println!("  units       {units} ({dropped} dropped)");
    println!(
        "  time        {seconds:.3} s (region {:.3}, chart {:.3}, texture {:.3}, verify {:.3}, write {:.3})",
        t.region, t.chart, t.texture, t.verify, t.write
    );
    println!("  processor   {cpu_seconds:.3} s (user and system, all threads)");
    println!(
        "  peak memory {:.1} MiB (resident, whole process)",
        peak::peak_resident_mib()
    );
    println!("  triangles   {} in, {triangles} out", mesh.triangles.len());
    println!("  verified    {}", report.verification.iter().all(|v| v.ok));
}
