//! How long the editor takes from an edit to its suggestion, on a capped cylinder of about
//! 100 000 triangles: the server's side of the loop (`pipeline::session::Session::suggest`,
//! what `POST /suggest` runs), for a sequence of edits as a user makes them. Prints each
//! edit's time, the report's region and chart times, and whether the chart came from the
//! cache.
//!
//! Run with `cargo run --release --example edit_latency` (or without `--release` for the
//! development build's figures). Pass a segment count to change the size (default 400:
//! 400 × 125 × 2 side triangles).

use serde_json::json;
use std::time::Instant;
use tabby::mesh::primitives;
use tabby::pipeline::RunOptions;
use tabby::pipeline::session::{Detail, Session};

fn hints(points: &[[f64; 3]], depth: f64, region: serde_json::Value) -> String {
    let demonstration: Vec<_> = points.iter().map(|p| json!({ "at": p })).collect();
    json!({
        "version": 1,
        "textures": [{
            "element": { "shape": { "circle": { "diameter": 3 } }, "kind": "bump", "depth": depth },
            "demonstration": demonstration,
            "region": region,
        }]
    })
    .to_string()
}

fn main() {
    let segments: u32 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(400);
    let (radius, height) = (15.0, 40.0);
    let mesh = primitives::cylinder(radius, height, segments, segments * 5 / 16);
    let dir = tempfile::tempdir().expect("a temporary folder");
    let model = dir.path().join("cylinder.stl");
    std::fs::write(&model, tabby::io::stl::write_binary(&mesh, "cylinder")).expect("write");
    println!(
        "capped cylinder r {radius} h {height}: {} triangles",
        mesh.triangles.len()
    );
    let t = Instant::now();
    let mut session = Session::open(&model, &RunOptions::DEFAULT).expect("open");
    println!("open (read and weld): {:.3} s", t.elapsed().as_secs_f64());
    let around = |z: f64, angle: f64| [radius * angle.cos(), radius * angle.sin(), z];
    let smooth = json!({ "smooth": { "max_angle": 30 } });
    let edits: Vec<(&str, String)> = vec![
        (
            "first unit (validates, builds the BVH)",
            hints(&[around(12.0, 0.0)], 0.6, smooth.clone()),
        ),
        (
            "a copy above it",
            hints(&[around(12.0, 0.0), around(16.0, 0.0)], 0.6, smooth.clone()),
        ),
        (
            "a copy beside it: a lattice",
            hints(
                &[around(12.0, 0.0), around(16.0, 0.0), around(14.0, 0.27)],
                0.6,
                smooth.clone(),
            ),
        ),
        (
            "a deeper bump",
            hints(
                &[around(12.0, 0.0), around(16.0, 0.0), around(14.0, 0.27)],
                0.9,
                smooth.clone(),
            ),
        ),
        (
            "the third unit moved",
            hints(
                &[around(12.0, 0.0), around(16.0, 0.0), around(14.0, 0.3)],
                0.9,
                smooth.clone(),
            ),
        ),
        (
            "the first unit moved (a new chart)",
            hints(
                &[around(12.5, 0.0), around(16.0, 0.0), around(14.0, 0.3)],
                0.9,
                smooth,
            ),
        ),
        (
            "region auto",
            hints(
                &[around(12.5, 0.0), around(16.0, 0.0), around(14.0, 0.3)],
                0.9,
                json!("auto"),
            ),
        ),
    ];
    println!("each edit: the plan alone (what the page draws first), then with the geometry");
    for (what, text) in edits {
        for detail in [Detail::Plan, Detail::Geometry] {
            let (s, seconds, reused) = session_reused(&mut session, &text, detail);
            let t = &s.report.textures[0];
            println!(
                "{what:40} {detail:8?} {seconds:7.3} s  ({} units, {} dropped; region {:.3} s, chart {:.3} s, geometry {:.3} s{})",
                t.pattern.units,
                t.dropped.len(),
                s.report.timings.region,
                s.report.timings.chart,
                s.report.timings.texture,
                if reused { ", chart from the cache" } else { "" }
            );
        }
    }
}

/// One suggestion, its time, and whether it took its chart from the cache.
fn session_reused(
    session: &mut Session,
    text: &str,
    detail: Detail,
) -> (tabby::pipeline::session::LiveSuggestion, f64, bool) {
    let t = Instant::now();
    let s = session
        .suggest(text, detail, &RunOptions::DEFAULT)
        .expect("a suggestion");
    let seconds = t.elapsed().as_secs_f64();
    thread_local!(static HITS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) });
    let reused = HITS.with(|h| {
        let before = h.replace(s.charts_reused);
        s.charts_reused > before
    });
    (s, seconds, reused)
}
