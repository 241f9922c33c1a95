//! Times mesh validation, self-intersection search included, on bumpy spheres of about 250
//! thousand and 1 million triangles, phase by phase.
//!
//! Run with `cargo run --release --example validate_bench`; pass sizes in thousands of
//! triangles to choose others (`... -- 100 400 1600`).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};
use tabby::mesh::bvh::Bvh;
use tabby::mesh::validate::{PhaseTimes, ValidateOptions, validate};
use tabby::mesh::{Mesh, primitives};

/// A latitude–longitude sphere of about `triangles` triangles with bumps of 5% of its radius,
/// so that boxes overlap as on a real scanned surface rather than a perfectly smooth one.
fn bumpy_sphere(triangles: usize) -> Mesh {
    // 2 · segments · (rings − 1) triangles with segments = 2 · rings.
    let rings = ((triangles as f64 / 4.0).sqrt().round() as u32).max(3);
    let sphere = primitives::uv_sphere(10.0, rings, 2 * rings);
    sphere.transformed(
        |p| {
            let n = p.normalize();
            let bump = 1.0 + 0.05 * (17.0 * n.x).sin() * (13.0 * n.y).sin() * (11.0 * n.z).cos();
            p * bump
        },
        false,
    )
}

/// The CPU time of this process, all threads, where Linux tells it: with other programs on
/// the machine, it says what the wall clock cannot.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let fields: Vec<&str> = stat.rsplit(')').next()?.split_whitespace().collect();
    let ticks: f64 = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn median(mut xs: Vec<PhaseTimes>) -> PhaseTimes {
    xs.sort_by_key(|t| t.total());
    xs[xs.len() / 2]
}

fn main() {
    let sizes: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse::<usize>().ok())
        .map(|k| 1000 * k)
        .collect();
    let sizes = if sizes.is_empty() {
        vec![250_000, 1_000_000]
    } else {
        sizes
    };
    println!("threads: {}", rayon::current_num_threads());
    let mut totals = Vec::new();
    for size in sizes {
        let mesh = bumpy_sphere(size);
        let n = mesh.triangles.len();
        let mut runs = Vec::new();
        let mut report = None;
        let cpu_before = cpu_seconds();
        for _ in 0..5 {
            let clock = Instant::now();
            let r = validate(&mesh, &ValidateOptions::DEFAULT);
            let wall = clock.elapsed();
            let mut t = r.times;
            // Anything validate spends outside the timed phases lands in the last one.
            t.self_intersections += wall.saturating_sub(t.total());
            runs.push(t);
            report = Some(r);
        }
        let cpu = cpu_before.zip(cpu_seconds()).map(|(a, b)| (b - a) / 5.0);
        let Some(report) = report else { continue };
        let t = median(runs);
        let candidates = AtomicUsize::new(0);
        let bvh = Bvh::new(&mesh);
        bvh.overlapping_pairs_where(|_, _| {
            candidates.fetch_add(1, Ordering::Relaxed);
            false
        });
        println!(
            "\n{n} triangles, {} vertices: printable {}, {} self-intersections, genus {:?}, {} box pairs",
            mesh.positions.len(),
            report.is_printable(),
            report.self_intersections.as_ref().map_or(0, |f| f.count),
            report.components.first().and_then(|c| c.genus),
            candidates.into_inner(),
        );
        let rate = |d: Duration| n as f64 / d.as_secs_f64() / 1e6;
        for (name, d) in [
            ("adjacency + edge checks", t.adjacency),
            ("fans + components", t.components),
            ("degenerate + duplicates", t.faces),
            ("patches (certified)", t.patches),
            ("bvh build", t.bvh),
            ("self-intersection search", t.self_intersections),
            ("total", t.total()),
        ] {
            println!("  {name:<26} {:>8.1} ms  {:>7.2} Mtri/s", ms(d), rate(d));
        }
        if let Some(cpu) = cpu {
            println!(
                "  CPU time per validation, all threads: {:.1} ms",
                cpu * 1e3
            );
        }
        totals.push((n, t.total()));
    }
    for w in totals.windows(2) {
        let (size, time) = (
            w[1].0 as f64 / w[0].0 as f64,
            w[1].1.as_secs_f64() / w[0].1.as_secs_f64(),
        );
        println!("\n{size:.2}x the triangles took {time:.2}x the time");
    }
}
