//! How `tabby apply` scales: real-size and sliver-heavy meshes, generated in code.
//!
//! Four models, each written as binary STL with a hints file to a temporary folder:
//!
//! - a cylinder r 20, h 60, 1,024 sections, split 3 times (262,144 triangles, long slivers on
//!   its side and its caps), with a dome lattice from three units on its side (1,216 units);
//! - an icosphere r 30 of 1,310,720 triangles with a dome lattice within a 20 mm disc;
//! - a noisy closed scan-like surface (a cube pushed onto a sphere, every vertex jittered) of
//!   4.5 million triangles, with a dome lattice within a disc;
//! - a tube (r 20, wall 1.5, h 40) of 40,800 triangles with a lattice of about a hundred
//!   round holes through its wall.
//!
//! For each, up to four jobs run in a child process each (this program started again), so
//! that each job's peak memory (`VmHWM`) is its own: the I/O floor, `tabby convert` (read,
//! weld, write 3MF); `tabby check` (our validation with the self-intersection search, phase by
//! phase, with the search's counts); Manifold's import and its own check of the same mesh; and
//! `tabby apply` through [`tabby::pipeline::run`], phase by phase from the report's timings,
//! with its ratio to the floor and its peak memory per input triangle. The check also runs on
//! the cylinder split once more (4× the triangles), to show how it scales.
//!
//! Run with `cargo run --release --example scale`; `-- --quick` for models about 16 times
//! smaller; `-- --only NAME` for one model (`sliver-cylinder`, `icosphere`, `scan`, `tube`);
//! `-- --keep DIR` to write the models and hints into `DIR` and leave them there;
//! `-- --check-only` for the check alone (the self-intersection search's figures).

use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;
use tabby::io::{self, Model, Object, stl, threemf};
use tabby::mesh::validate::{ValidateOptions, validate};
use tabby::mesh::weld::{WeldOptions, weld};
use tabby::mesh::{Mesh, Vec3, primitives};
use tabby::pipeline::{self, RunOptions};
use tabby::verify::manifold_rust;

#[path = "support/lattice.rs"]
mod lattice;
use lattice::{lattice_hints, on_cylinder};

/// The peak resident memory of this process so far, in bytes, from `/proc/self/status`.
fn peak_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// A sphere of about `triangles` triangles made from a cube grid, every vertex moved along
/// its radius by a fixed pseudo-random amount of up to `noise` and by a gentle wave, as a
/// scanned surface is.
fn scan_like(radius: f64, triangles: usize, noise: f64) -> Mesh {
    let n = ((triangles as f64 / 12.0).sqrt().round() as u32).max(2);
    let cube = primitives::grid_box(n, Vec3::splat(2.0));
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let jitter: Vec<f64> = (0..cube.positions.len())
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect();
    let positions = cube
        .positions
        .iter()
        .zip(&jitter)
        .map(|(&p, &j)| {
            let d = (p - Vec3::ONE).normalize();
            let wave = 0.3 * (5.0 * d.x).sin() * (4.0 * d.y).cos();
            d * (radius + wave + noise * j)
        })
        .collect();
    Mesh::new(positions, cube.triangles)
}

fn dome(diameter: f64) -> Value {
    json!({
        "shape": { "circle": { "diameter": diameter } },
        "kind": "bump",
        "depth": 0.4 * diameter / 2.0,
        "profile": "dome"
    })
}

/// One generated model with its hints.
struct Case {
    name: &'static str,
    mesh: Mesh,
    hints: Value,
}

fn cases(quick: bool) -> Vec<Case> {
    let cylinder = primitives::cylinder(20.0, 60.0, if quick { 256 } else { 1024 }, 1);
    let on_sphere = |x: f64, y: f64| Vec3::new(x, y, (900.0 - x * x - y * y).sqrt());
    let cap = [
        on_sphere(0.0, 0.0),
        on_sphere(3.0, 0.0),
        on_sphere(1.5, 2.6),
    ];
    let within = |centre: Vec3, radius: f64| json!({ "within": { "center": centre.to_array(), "radius": radius } });
    let smooth = json!({ "smooth": { "max_angle": 30 } });
    let hole = json!({ "shape": { "circle": { "diameter": 3.0 } }, "kind": "hole" });
    let (segments, stacks) = if quick { (100, 25) } else { (200, 50) };
    vec![
        Case {
            name: "sliver-cylinder",
            mesh: primitives::subdivide(&cylinder, if quick { 2 } else { 3 }),
            hints: lattice_hints(dome(2.0), on_cylinder(20.0, 30.0, 3.0, 2.6), smooth.clone()),
        },
        Case {
            name: "icosphere",
            mesh: primitives::icosphere(30.0, if quick { 6 } else { 8 }),
            hints: lattice_hints(dome(2.0), cap, within(cap[0], 20.0)),
        },
        Case {
            name: "scan",
            mesh: scan_like(30.0, if quick { 280_000 } else { 4_500_000 }, 0.01),
            hints: lattice_hints(
                dome(2.0),
                cap.map(|p| p * 30.0 / p.length()),
                within(cap[0], 20.0),
            ),
        },
        Case {
            name: "tube",
            mesh: primitives::tube(20.0, 1.5, 40.0, segments, stacks),
            hints: lattice_hints(hole, on_cylinder(20.0, 20.0, 6.6, 5.7), smooth),
        },
    ]
}

/// Runs this program again as `--child JOB ARGS…` and returns what the child printed.
fn child(args: &[&str]) -> Result<Value, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let out = Command::new(exe)
        .arg("--child")
        .args(args)
        .output()
        .map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned());
    }
    serde_json::from_slice(&out.stdout).map_err(|e| e.to_string())
}

/// The model at `path`, read and welded into one mesh, and the seconds that took.
fn read_welded(path: &Path) -> Result<(Mesh, f64), String> {
    let clock = Instant::now();
    let model = io::read_path(path).map_err(|e| e.to_string())?;
    let mesh = weld(&model.merged(), &WeldOptions::DEFAULT).mesh;
    Ok((mesh, clock.elapsed().as_secs_f64()))
}

/// `tabby check`'s validation, phase by phase, with what the self-intersection search did.
fn check_job(path: &Path) -> Result<Value, String> {
    let (mesh, read) = read_welded(path)?;
    let r = validate(&mesh, &ValidateOptions::DEFAULT);
    let t = &r.times;
    let c = &r.search;
    Ok(json!({
        "read": read,
        "validate": t.total().as_secs_f64(),
        "phases": {
            "adjacency": t.adjacency.as_secs_f64(),
            "components": t.components.as_secs_f64(),
            "faces": t.faces.as_secs_f64(),
            "side_pairs": t.side_pairs.as_secs_f64(),
            "patches": t.patches.as_secs_f64(),
            "bvh": t.bvh.as_secs_f64(),
            "search": t.self_intersections.as_secs_f64(),
        },
        "counts": {
            "pieces": c.pieces,
            "patches": c.patches,
            "patch_faces": c.patch_faces,
            "failed_patches": c.failed_patches,
            "side_pairs": c.side_pairs,
            "piece_pairs": c.spatial.piece_pairs,
            "kept": c.spatial.kept,
            "tested": c.spatial.tested,
        },
        "intersecting": r.self_intersections.map(|f| f.count),
        "triangles": r.triangles,
    }))
}

/// Manifold's import of the welded mesh, and its whole check (import, export, volume,
/// self-intersection test).
fn manifold_job(path: &Path) -> Result<Value, String> {
    let (mesh, read) = read_welded(path)?;
    let clock = Instant::now();
    let m = manifold_rust::to_manifold(&mesh);
    let import = clock.elapsed().as_secs_f64();
    let status = manifold_rust::status_name(m.status());
    drop(m);
    let report = manifold_rust::check(&mesh);
    Ok(json!({
        "read": read,
        "import": import,
        "status": status,
        "check": report.seconds,
        "failures": report.failures.len(),
    }))
}

/// The jobs a child runs; each prints one JSON object with its seconds and peak memory.
fn run_child(job: &str, args: &[String]) -> Result<Value, String> {
    let clock = Instant::now();
    let path = |i: usize| args.get(i).map(PathBuf::from).ok_or("missing argument");
    let mut out = match job {
        "convert" => {
            let model = io::read_path(&path(0)?).map_err(|e| e.to_string())?;
            let read = clock.elapsed().as_secs_f64();
            let welded = Model {
                objects: (model.objects.iter())
                    .map(|o| Object {
                        mesh: weld(&o.mesh, &WeldOptions::DEFAULT).mesh,
                        ..o.clone()
                    })
                    .collect(),
                ..model
            };
            let weld_done = clock.elapsed().as_secs_f64();
            let bytes = threemf::write_model(&welded, &threemf::WriteOptions::default())
                .map_err(|e| e.to_string())?;
            std::fs::write(path(1)?, bytes).map_err(|e| e.to_string())?;
            json!({ "read": read, "weld": weld_done - read })
        }
        "check" => check_job(&path(0)?)?,
        "manifold" => manifold_job(&path(0)?)?,
        "apply" => {
            let done = pipeline::run(&path(0)?, &path(1)?, &RunOptions::DEFAULT)
                .map_err(|e| e.to_string())?;
            std::fs::write(path(2)?, &done.model).map_err(|e| e.to_string())?;
            let r = &done.report;
            json!({
                "timings": r.timings,
                "units": r.textures.iter().map(|t| t.units.len()).sum::<usize>(),
                "verification": r.verification.iter().map(|v| &v.checkers).collect::<Vec<_>>(),
                "triangles_out": r.verification.iter().map(|v| v.triangles).sum::<usize>(),
            })
        }
        other => return Err(format!("unknown job {other}")),
    };
    out["seconds"] = json!(clock.elapsed().as_secs_f64());
    out["peak_bytes"] = json!(peak_bytes());
    Ok(out)
}

fn write_case(dir: &Path, case: &Case) -> Result<(PathBuf, PathBuf), String> {
    let model = dir.join(format!("{}.stl", case.name));
    let hints = dir.join(format!("{}.tabby.json", case.name));
    std::fs::write(&model, stl::write_binary(&case.mesh, case.name)).map_err(|e| e.to_string())?;
    let text = serde_json::to_string_pretty(&case.hints).map_err(|e| e.to_string())?;
    std::fs::write(&hints, text).map_err(|e| e.to_string())?;
    Ok((model, hints))
}

fn seconds(v: &Value) -> f64 {
    v["seconds"].as_f64().unwrap_or(f64::NAN)
}

fn megabytes(v: &Value) -> f64 {
    v["peak_bytes"].as_f64().unwrap_or(f64::NAN) / 1e6
}

/// `{"a": 0.123, …}` as `a 0.12 s, …`.
fn phases(v: &Value) -> String {
    v.as_object()
        .map(|o| {
            o.iter()
                .map(|(k, x)| format!("{k} {:.2}", x.as_f64().unwrap_or(f64::NAN)))
                .collect::<Vec<_>>()
                .join(", ")
        })
        .unwrap_or_default()
}

/// Runs the jobs on one written case and prints what they measured; with `check_only`, only
/// the check.
fn measure(
    name: &str,
    triangles: usize,
    (model, hints): (&Path, &Path),
    dir: &Path,
    check_only: bool,
) -> Result<(), String> {
    let s = |p: &Path| p.to_string_lossy().into_owned();
    if check_only {
        println!("\n{name} ({triangles} triangles)");
        print_check(&child(&["check", &s(model)])?);
        return Ok(());
    }
    let floor = child(&["convert", &s(model), &s(&dir.join("floor.3mf"))])?;
    println!("\n{name} ({triangles} triangles)");
    println!(
        "  convert (I/O floor): {:.2} s, peak {:.0} MB (read {:.2} s, weld {:.2} s)",
        seconds(&floor),
        megabytes(&floor),
        floor["read"].as_f64().unwrap_or(f64::NAN),
        floor["weld"].as_f64().unwrap_or(f64::NAN),
    );
    print_check(&child(&["check", &s(model)])?);
    let m = child(&["manifold", &s(model)])?;
    println!(
        "  manifold-rust: import {:.2} s, whole check {:.2} s, peak {:.0} MB ({})",
        m["import"].as_f64().unwrap_or(f64::NAN),
        m["check"].as_f64().unwrap_or(f64::NAN),
        megabytes(&m),
        m["status"],
    );
    match child(&["apply", &s(model), &s(hints), &s(&dir.join("out.3mf"))]) {
        Ok(apply) => {
            println!(
                "  apply: {:.2} s = {:.1}× the floor, peak {:.0} MB = {:.0} bytes per input triangle, {} units, {} triangles out",
                seconds(&apply),
                seconds(&apply) / seconds(&floor),
                megabytes(&apply),
                apply["peak_bytes"].as_f64().unwrap_or(f64::NAN) / triangles as f64,
                apply["units"],
                apply["triangles_out"],
            );
            println!("    phases (s): {}", phases(&apply["timings"]));
            println!("    checkers: {}", apply["verification"]);
        }
        Err(e) => println!("  apply failed: {}", e.trim()),
    }
    Ok(())
}

fn print_check(check: &Value) {
    println!(
        "  check: {:.2} s, peak {:.0} MB (read+weld {:.2} s, validate {:.2} s), {} intersecting pairs",
        seconds(check),
        megabytes(check),
        check["read"].as_f64().unwrap_or(f64::NAN),
        check["validate"].as_f64().unwrap_or(f64::NAN),
        check["intersecting"],
    );
    println!("    phases (s): {}", phases(&check["phases"]));
    println!("    search: {}", check["counts"]);
}

/// The check on the sliver cylinder split once more: 4× the triangles.
fn scaling(quick: bool, dir: &Path) -> Result<(), String> {
    let big = primitives::subdivide(
        &primitives::cylinder(20.0, 60.0, if quick { 256 } else { 1024 }, 1),
        if quick { 3 } else { 4 },
    );
    let path = dir.join("sliver-cylinder-4x.stl");
    std::fs::write(&path, stl::write_binary(&big, "4x")).map_err(|e| e.to_string())?;
    println!("\nsliver-cylinder 4× ({} triangles)", big.triangles.len());
    drop(big);
    print_check(&child(&["check", &path.to_string_lossy()])?);
    Ok(())
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--child") {
        let job = args.get(1).ok_or("--child needs a job")?;
        let out = run_child(job, &args[2..])?;
        println!("{out}");
        return Ok(());
    }
    let quick = args.iter().any(|a| a == "--quick");
    let check_only = args.iter().any(|a| a == "--check-only");
    let only = args
        .iter()
        .position(|a| a == "--only")
        .and_then(|i| args.get(i + 1));
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("load average at start: {}", load.trim());
    let temporary = tempfile::tempdir().map_err(|e| e.to_string())?;
    // `--keep DIR`: the models and hints are written there and left, to run `tabby` on them.
    let kept = args
        .iter()
        .position(|a| a == "--keep")
        .and_then(|i| args.get(i + 1))
        .map(PathBuf::from);
    if let Some(k) = &kept {
        std::fs::create_dir_all(k).map_err(|e| e.to_string())?;
    }
    let dir = kept.as_deref().unwrap_or(temporary.path());
    for case in cases(quick) {
        if only.is_some_and(|o| o != case.name) {
            continue;
        }
        let triangles = case.mesh.triangles.len();
        let (model, hints) = write_case(dir, &case)?;
        drop(case.mesh);
        measure(case.name, triangles, (&model, &hints), dir, check_only)?;
    }
    if only.is_none_or(|o| o == "sliver-cylinder") {
        scaling(quick, dir)?;
    }
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("load average at end: {}", load.trim());
    Ok(())
}
