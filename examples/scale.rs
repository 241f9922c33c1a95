//! How `tabby apply` scales: real-size and sliver-heavy meshes, generated in code.
//!
//! Three models, each written as binary STL with a hints file to a temporary folder:
//!
//! - a cylinder r 20, h 60, 1,024 sections, split 3 times (262,144 triangles, long slivers on
//!   its side and its caps), with a dome lattice from three units on its side;
//! - an icosphere r 30 of 1,310,720 triangles with a dome lattice within a 20 mm disc;
//! - a noisy closed scan-like surface (a cube pushed onto a sphere, every vertex jittered) of
//!   4.5 million triangles, with a dome lattice within a disc.
//!
//! For each, three jobs run in a child process each (this program started again), so that
//! each job's peak memory (`VmHWM`) is its own: the I/O floor, `tabby convert` (read, weld,
//! write 3MF); `tabby apply` through [`tabby::pipeline::run`], phase by phase; and `tabby
//! check` (validation with the self-intersection search). The check also runs on the cylinder
//! split 4 times (4× the triangles).
//!
//! Run with `cargo run --release --example scale`; `-- --quick` for models about 16 times
//! smaller.

use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;
use tabby::io::{self, Model, Object, stl, threemf};
use tabby::mesh::validate::{ValidateOptions, validate};
use tabby::mesh::weld::{WeldOptions, weld};
use tabby::mesh::{Mesh, Vec3, primitives};
use tabby::pipeline::{self, RunOptions};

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

/// A dome lattice from three demonstrated units.
fn dome_hints(diameter: f64, points: [Vec3; 3], region: serde_json::Value) -> serde_json::Value {
    json!({
        "version": 1,
        "units": "mm",
        "textures": [{
            "element": {
                "shape": { "circle": { "diameter": diameter } },
                "kind": "bump",
                "depth": 0.4 * diameter / 2.0,
                "profile": "dome"
            },
            "demonstration": points.iter().map(|p| json!({ "at": p.to_array() })).collect::<Vec<_>>(),
            "region": region
        }]
    })
}

/// One generated model with its hints.
struct Case {
    name: &'static str,
    mesh: Mesh,
    hints: serde_json::Value,
}

fn cases(quick: bool) -> Vec<Case> {
    let cylinder = primitives::cylinder(20.0, 60.0, if quick { 256 } else { 1024 }, 1);
    let (r, a): (f64, f64) = (20.0, 2.6 / 20.0);
    let side = [
        Vec3::new(r, 0.0, 30.0),
        Vec3::new(r, 0.0, 33.0),
        Vec3::new(r * a.cos(), r * a.sin(), 31.5),
    ];
    let on_sphere = |x: f64, y: f64| Vec3::new(x, y, (900.0 - x * x - y * y).sqrt());
    let cap = [
        on_sphere(0.0, 0.0),
        on_sphere(3.0, 0.0),
        on_sphere(1.5, 2.6),
    ];
    let within = |centre: Vec3, radius: f64| json!({ "within": { "center": centre.to_array(), "radius": radius } });
    vec![
        Case {
            name: "sliver-cylinder",
            mesh: primitives::subdivide(&cylinder, if quick { 2 } else { 3 }),
            hints: dome_hints(2.0, side, json!({ "smooth": { "max_angle": 30 } })),
        },
        Case {
            name: "icosphere",
            mesh: primitives::icosphere(30.0, if quick { 6 } else { 8 }),
            hints: dome_hints(2.0, cap, within(cap[0], 20.0)),
        },
        Case {
            name: "scan",
            mesh: scan_like(30.0, if quick { 280_000 } else { 4_500_000 }, 0.01),
            hints: dome_hints(
                2.0,
                cap.map(|p| p * 30.0 / p.length()),
                within(cap[0], 20.0),
            ),
        },
    ]
}

/// Runs this program again as `--child JOB ARGS…` and returns what the child printed.
fn child(args: &[&str]) -> Result<serde_json::Value, String> {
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

/// The jobs a child runs; each prints one JSON object with its seconds and peak memory.
fn run_child(job: &str, args: &[String]) -> Result<serde_json::Value, String> {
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
        "check" => {
            let model = io::read_path(&path(0)?).map_err(|e| e.to_string())?;
            let mesh = weld(&model.merged(), &WeldOptions::DEFAULT).mesh;
            let read = clock.elapsed().as_secs_f64();
            let r = validate(&mesh, &ValidateOptions::DEFAULT);
            json!({
                "read": read,
                "validate": r.times.total().as_secs_f64(),
                "bvh": r.times.bvh.as_secs_f64(),
                "search": r.times.self_intersections.as_secs_f64(),
                "pairs": r.self_intersections.map(|f| f.count),
                "triangles": r.triangles,
            })
        }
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

fn seconds(v: &serde_json::Value) -> f64 {
    v["seconds"].as_f64().unwrap_or(f64::NAN)
}

fn megabytes(v: &serde_json::Value) -> f64 {
    v["peak_bytes"].as_f64().unwrap_or(f64::NAN) / 1e6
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
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("load average at start: {}", load.trim());
    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    for case in cases(quick) {
        let triangles = case.mesh.triangles.len();
        let (model, hints) = write_case(dir.path(), &case)?;
        drop(case.mesh);
        let s = |p: &Path| p.to_string_lossy().into_owned();
        let floor = child(&["convert", &s(&model), &s(&dir.path().join("floor.3mf"))])?;
        let check = child(&["check", &s(&model)])?;
        let apply = child(&[
            "apply",
            &s(&model),
            &s(&hints),
            &s(&dir.path().join("out.3mf")),
        ]);
        println!("\n{} ({triangles} triangles)", case.name);
        println!(
            "  convert (I/O floor): {:.2} s, peak {:.0} MB; {floor}",
            seconds(&floor),
            megabytes(&floor)
        );
        println!(
            "  check: {:.2} s, peak {:.0} MB; {check}",
            seconds(&check),
            megabytes(&check)
        );
        match apply {
            Ok(apply) => println!(
                "  apply: {:.2} s = {:.1}× the floor, peak {:.0} MB = {:.0} bytes per input triangle; {apply}",
                seconds(&apply),
                seconds(&apply) / seconds(&floor),
                megabytes(&apply),
                apply["peak_bytes"].as_f64().unwrap_or(f64::NAN) / triangles as f64
            ),
            Err(e) => println!("  apply failed: {e}"),
        }
    }
    // The check at 4× the triangles of the sliver cylinder.
    let big = primitives::subdivide(
        &primitives::cylinder(20.0, 60.0, 1024, 1),
        if quick { 3 } else { 4 },
    );
    let big_path = dir.path().join("sliver-cylinder-4x.stl");
    std::fs::write(&big_path, stl::write_binary(&big, "4x")).map_err(|e| e.to_string())?;
    let triangles = big.triangles.len();
    drop(big);
    let check = child(&["check", &big_path.to_string_lossy()])?;
    println!(
        "\nsliver-cylinder 4× ({triangles} triangles): check {:.2} s, peak {:.0} MB; {check}",
        seconds(&check),
        megabytes(&check)
    );
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("load average at end: {}", load.trim());
    Ok(())
}
