//! Pattern inference on a large chart: a grid of units filling the side of a cylinder with
//! 100 000 side faces. Prints the time of each stage and the figures of the result.
//!
//! Run with `cargo run --release --example pattern_bench [segments stacks]`.

use glam::DVec2;
use std::time::Instant;
use tabby::hints::{Edge, Pattern, Shape};
use tabby::mesh::primitives;
use tabby::param::{ChartOptions, chart};
use tabby::pattern::{self, Demonstrated, PatternInput, PatternOptions};

fn main() {
    let args: Vec<u32> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let (segments, stacks) = (
        args.first().copied().unwrap_or(500),
        args.get(1).copied().unwrap_or(100),
    );
    let (radius, height) = (30.0, 100.0);
    let mesh = primitives::cylinder(radius, height, segments, stacks);
    let side: Vec<u32> = (0..mesh.triangles.len() as u32)
        .filter(|&f| mesh.face_cross(f as usize).normalize().z.abs() < 1e-9)
        .collect();
    println!(
        "cylinder r = {radius}, h = {height}: {} side faces",
        side.len()
    );

    let t = Instant::now();
    let c = match chart(&mesh, &side, &ChartOptions::DEFAULT) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("chart failed: {e}");
            std::process::exit(1);
        }
    };
    println!("chart:            {:8.3} s", t.elapsed().as_secs_f64());

    // Three units near the middle of the side, 2.5 mm apart around and up, discs of 2 mm.
    let (lo, hi) = c.corner_uv.iter().flatten().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(l, h), p| (l.min(*p), h.max(*p)),
    );
    let m = (lo + hi) / 2.0;
    let demo: Vec<Demonstrated> = [m, m + DVec2::new(2.5, 0.0), m + DVec2::new(0.0, 2.5)]
        .map(|uv| Demonstrated {
            uv,
            rotation: 0.0,
            scale: 1.0,
        })
        .to_vec();
    let shape = match tabby::shape::polygons(
        &Shape::Circle { diameter: 2.0 },
        std::path::Path::new("."),
        tabby::shape::DEFAULT_TOLERANCE,
    ) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("shape failed: {e}");
            std::process::exit(1);
        }
    };
    let input = PatternInput {
        pattern: Pattern::Grid,
        count: None,
        edge: Edge::Whole,
        demonstrated: &demo,
        stroke: None,
        first_axis: DVec2::X,
        shape: &shape,
        mesh: &mesh,
        chart: &c,
        seed: 1,
        options: PatternOptions::DEFAULT,
    };
    let t = Instant::now();
    let domain = match pattern::domain::Domain::new(&mesh, &c) {
        Ok(d) => d,
        Err(face) => {
            eprintln!("chart face {face} is not in the mesh");
            std::process::exit(1);
        }
    };
    println!(
        "domain alone:     {:8.3} s ({} border edges)",
        t.elapsed().as_secs_f64(),
        domain.border_edges()
    );
    for (name, edge) in [("grid, whole", Edge::Whole), ("grid, clip", Edge::Clip)] {
        let t = Instant::now();
        let layout = match pattern::infer(&PatternInput { edge, ..input }) {
            Ok(l) => l,
            Err(e) => {
                eprintln!("infer failed: {e}");
                std::process::exit(1);
            }
        };
        let infer = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let placed = pattern::placed(&layout, &shape, &c);
        let r = &layout.report;
        println!(
            "{name}: infer {infer:8.3} s, placed {:8.3} s: {} units ({} around, {} dropped), {} polygons, {} vertices per unit",
            t.elapsed().as_secs_f64(),
            r.units,
            r.units_around.unwrap_or(0),
            r.dropped_outside,
            placed.len(),
            shape[0].outer.len()
        );
    }
    let t = Instant::now();
    let layout = pattern::infer(&PatternInput {
        pattern: Pattern::Scatter,
        ..input
    });
    match layout {
        Ok(l) => println!(
            "scatter: infer {:8.3} s: {} units",
            t.elapsed().as_secs_f64(),
            l.report.units
        ),
        Err(e) => eprintln!("scatter failed: {e}"),
    }
}
