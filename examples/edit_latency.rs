//! How long the editor takes from an edit to its suggestion, on a capped cylinder of about
//! 100 000 triangles: the server's side of the loop (`pipeline::session::Session::suggest`,
//! what `POST /suggest` runs, and the binary answer `?wire` encodes), for a sequence of edits
//! as a user makes them. Prints each edit's time, stage by stage (parsing, projection and
//! region, chart, pattern, true-size maps, geometry, lifting to the surface, encoding), the
//! answer's size in the binary form (with the region sent, and without it as when the page
//! holds it) and as JSON, whether the region and the chart came from the caches, and how many
//! units were laid at their true size afresh and how many were kept from an earlier edit.
//!
//! Run with `cargo run --release --example edit_latency` (or without `--release` for the
//! development build's figures). Pass a segment count to change the size (default 400:
//! 400 × 125 × 2 side triangles).

use serde_json::json;
use std::time::Instant;
use tabby::edit::wire::suggestion;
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
        (
            "region auto, a deeper bump",
            hints(
                &[around(12.5, 0.0), around(16.0, 0.0), around(14.0, 0.3)],
                1.0,
                json!("auto"),
            ),
        ),
        (
            "region auto, radius 12 (a new region)",
            hints(
                &[around(12.5, 0.0), around(16.0, 0.0), around(14.0, 0.3)],
                1.0,
                json!({ "auto": { "radius": 12 } }),
            ),
        ),
    ];
    println!(
        "each edit: the plan alone (what the page draws first), then with the geometry; times in ms"
    );
    println!(
        "{:40} {:8} {:>7} | {:>6} {:>6} {:>7} {:>7} {:>6} {:>7} {:>5} {:>6} | answer",
        "edit",
        "detail",
        "total",
        "parse",
        "region",
        "chart",
        "pattern",
        "true",
        "geometry",
        "lift",
        "encode"
    );
    let mut previous = (0, 0);
    for (what, text) in edits {
        for detail in [Detail::Plan, Detail::Geometry] {
            let t = Instant::now();
            let s = (session.suggest(&text, detail, &RunOptions::DEFAULT)).expect("a suggestion");
            let seconds = t.elapsed().as_secs_f64();
            let t = Instant::now();
            let binary = suggestion::encode(&s, &[]).expect("a suggestion fits the binary form");
            let encode = t.elapsed().as_secs_f64();
            let held: Vec<String> = (s.textures.iter())
                .filter_map(|t| t.region_faces.as_deref().map(suggestion::digest))
                .collect();
            let held: Vec<&str> = held.iter().map(String::as_str).collect();
            let without_region = (suggestion::encode(&s, &held))
                .expect("a suggestion fits the binary form")
                .len();
            let json = serde_json::to_vec(&s).expect("JSON").len();
            let reused = (s.regions_reused > previous.0, s.charts_reused > previous.1);
            previous = (s.regions_reused, s.charts_reused);
            let (st, t) = (&s.stages, &s.report.textures[0]);
            let ms = |x: f64| 1e3 * x;
            println!(
                "{what:40} {:8} {:7.1} | {:6.1} {:6.1} {:7.1} {:7.1} {:6.1} {:8.1} {:5.1} {:6.1} | {} units ({} laid, {} kept), {} dropped; {} kB binary ({} kB without the region), {} kB JSON{}{}",
                format!("{detail:?}"),
                ms(seconds),
                ms(st.parse),
                ms(st.region),
                ms(st.chart),
                ms(st.pattern),
                ms(st.true_size),
                ms(st.geometry),
                ms(st.lift),
                ms(encode),
                t.pattern.units,
                s.units_laid,
                s.units_kept,
                t.dropped.len(),
                binary.len() / 1000,
                without_region / 1000,
                json / 1000,
                if reused.0 { "; region kept" } else { "" },
                if reused.1 { "; chart kept" } else { "" },
            );
        }
    }
}
